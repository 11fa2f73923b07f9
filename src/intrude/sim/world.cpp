// The step as a sequence of stages (world.hpp lists them), and the World's bookkeeping.
// Forces are computed once per contact into per-contact arrays, then summed per particle in a
// fixed order, so results do not depend on the number of OpenMP threads.
#include "intrude/sim/world.hpp"

#include <omp.h>

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

#include "intrude/sim/stage_clock.hpp"

namespace intrude {

void World::setup() {
  finish_step();
  if (settings.skin <= 0.0) {
    double dmin = std::numeric_limits<double>::max();
    for (double r : particles.radius) dmin = std::min(dmin, 2.0 * r);
    settings.skin = particles.size() ? 0.25 * dmin : 1e-3;
  }
  for (Body& b : bodies) start_body(b);
  rebuild();
  force_pass(0.0, 0.0);  // springs do not advance in the setup pass (as LIGGGHTS)
  ready_ = true;
}

void World::add_body(Body body) {
  finish_step();
  if (body.extent == 0.0) body.extent = extent_about(body.shape, body.reference);
  if (ready_) start_body(body);
  bodies.push_back(std::move(body));
  if (ready_) rebuild();
}

void World::start_body(Body& b) const {
  b.start(settings.timestep, settings.skin);
  double rmax = 0.0;
  for (double r : particles.radius) rmax = std::max(rmax, r);
  // A mesh answers exactly within this reach of its surface: every candidate (distance below
  // r + skin) and every contact.
  prepare_shape(b.shape, rmax + settings.skin);
}

void World::step(bool finish) {
  if (!ready_) setup();
  const double dt = settings.timestep;
  const auto t0 = Clock::now();
  // The step's team size, restored afterwards (also when the step throws) so that code between
  // steps and other worlds see the configured count.
  const int configured = omp_get_max_threads();
  const int team =
      governor_.begin_step(configured, settings.adapt_threads && particles.size() >= kParallelMin);
  struct Restore {
    int configured;
    bool changed;
    ~Restore() {
      if (changed) omp_set_num_threads(configured);
    }
  } const restore{configured, team != configured};
  if (restore.changed) omp_set_num_threads(team);
  const double max_displacement2 = kick_drift(0.5 * dt, dt);
  const double max_body_move = move_bodies(dt);
  time_ += dt;
  ++steps_;
  times_.integrate += seconds_since(t0);

  const double half_skin = 0.5 * settings.skin;
  if (max_displacement2 > half_skin * half_skin || max_body_move > half_skin) rebuild();
  if (finish) {
    force_pass(dt, 0.5 * dt);
  } else {
    force_pass(dt, 0.0, true);
    pending_.kick = true;
    pending_.half_dt = 0.5 * dt;
  }
  governor_.end_step(seconds_since(t0));
}

double World::move_bodies(double dt) {
  double max_move = 0.0;
  for (Body& b : bodies) {
    b.kick(0.5 * dt, settings.gravity);  // free bodies: the first half kick
    b.advance(dt, time_);
    max_move = std::max(max_move, b.moved_since_build);
  }
  return max_move;
}

// Contacts (and free bodies' second half kick), then the reduction and (kick_half_dt != 0)
// the grains' second half kick. With
// defer_reduction in a world without images, the reduction is left to the next kick, which
// adds what each particle receives from outside its block just before it kicks: the same
// additions in the same order, one pass over the particles less.
void World::force_pass(double spring_dt, double kick_half_dt, bool defer_reduction) {
  pair_stage(spring_dt);
  boundary_stage(spring_dt);
  // Free bodies: the second half kick with the force just summed, in every pass that ends a
  // step (spring_dt = dt), also when the grains' kick is deferred; not in the setup pass.
  if (spring_dt != 0.0)
    for (Body& b : bodies) b.kick(0.5 * spring_dt, settings.gravity);
  if (defer_reduction && kick_half_dt == 0.0 && images_.owner.empty())
    pending_.additions = true;
  else
    reduce_kick(true, kick_half_dt);
}

// The work an unfinished step left, alone (the next step would do it with its first half kick).
void World::finish_step() {
  if (!pending_.kick) return;
  reduce_kick(pending_.additions, pending_.half_dt);
  pending_ = {};
  records_current_ = false;
}

bool World::set_spring(std::uint32_t i, std::uint32_t j, const Vec3& spring) {
  if (i == j) return false;
  const std::uint32_t a = std::min(i, j), b = std::max(i, j);
  const std::size_t n = particles.size();
  if (b >= n || a + 1 >= pairs_.offset.size()) return false;
  for (std::uint32_t k = pairs_.offset[a]; k < pairs_.offset[a + 1]; ++k) {
    const std::uint32_t p = pairs_.partner[k];
    if (images_.grain_of(p, n) != b) continue;
    pairs_.spring[k] = i < j ? spring : -spring;
    return true;
  }
  return false;
}

bool World::set_boundary_spring(std::uint32_t p, std::uint32_t b, const Vec3& spring) {
  const long e = boundary_.find(p, b);
  if (e < 0) return false;
  boundary_.spring[static_cast<std::size_t>(e)] = spring;
  return true;
}

void World::require_finished(const char* what) const {
  if (pending_.kick)
    throw std::logic_error(std::string("World::") + what +
                           ": the last step is unfinished (call finish_step() first)");
}

double World::kinetic_energy() const {
  require_finished("kinetic_energy");
  double e = 0.0;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    e += 0.5 * particles.mass[i] * norm2(particles.velocity[i]);
    e += 0.5 / particles.inv_inertia[i] * norm2(particles.angular_velocity[i]);
  }
  return e;
}

namespace {

template <class T>
std::size_t bytes_of(const std::vector<T>& a) {
  return a.capacity() * sizeof(T);
}

}  // namespace

std::size_t World::memory_bytes() const {
  const Particles& p = particles;
  std::size_t b = bytes_of(p.position) + bytes_of(p.velocity) + bytes_of(p.angular_velocity) +
                  bytes_of(p.force) + bytes_of(p.torque) + bytes_of(p.radius) + bytes_of(p.mass) +
                  bytes_of(p.inv_mass) + bytes_of(p.inv_inertia) + bytes_of(p.material) +
                  bytes_of(p.id);
  for (const PairList* l : {&pairs_, &spare_pairs_})
    b += bytes_of(l->offset) + bytes_of(l->partner) + bytes_of(l->spring) +
         bytes_of(l->reverse_offset) + bytes_of(l->reverse_pair) + bytes_of(l->reverse_slot);
  for (const auto& c : pair_scratch_.chunk_partner) b += bytes_of(c);
  b += bytes_of(pair_scratch_.count) + bytes_of(pair_scratch_.sort.count);
  b += bytes_of(pair_scratch_.cell_x) + bytes_of(pair_scratch_.cell_y) +
       bytes_of(pair_scratch_.cell_z) + bytes_of(pair_scratch_.cell_r);
  b += bytes_of(boundary_.particle) + bytes_of(boundary_.body) + bytes_of(boundary_.spring) +
       bytes_of(boundary_offset_) + bytes_of(pair_owner_);
  b += bytes_of(position_at_build_) + bytes_of(contact_force_) + bytes_of(cross_force_) +
       bytes_of(cross_torque_j_) + bytes_of(touched_) + bytes_of(boundary_force_) +
       bytes_of(boundary_torque_) + bytes_of(boundary_body_torque_);
  b += bytes_of(grid_.cell_start()) + bytes_of(grid_.cell_particles()) +
       bytes_of(grid_.particle_cell());
  b += bytes_of(batches_) + bytes_of(wall_batches_) + bytes_of(shape_) + bytes_of(motion_);
  b += bytes_of(images_.owner) + bytes_of(images_.shift) + bytes_of(images_.offset) +
       bytes_of(position_images_) + bytes_of(radius_images_);
  return b;
}

}  // namespace intrude
