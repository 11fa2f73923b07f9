// The step loop: stage functions for kicks, drift, neighbour rebuild and contact forces.
// Forces are computed once per contact into per-contact arrays, then summed per particle in a
// fixed order, so results do not depend on the number of OpenMP threads.
#include "intrude/sim/world.hpp"

#include "intrude/contact/hertz_batch.hpp"
#include "intrude/core/binary_io.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <istream>
#include <limits>
#include <ostream>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace intrude {

namespace {

using Clock = std::chrono::steady_clock;

// Below this many items a loop runs on one thread: fork/join would cost more than the work
// (single-collision scenes). Results do not depend on it: every loop is order-independent.
constexpr std::size_t kParallelMin = 512;
// The periodic spatial sort orders the particles in columns of kSortTile x kSortTile cells
// (CellGrid::tiled_order). With the plain cell order a grain's partners one layer up are a whole
// layer of the container ahead in memory, and that window outgrows the caches as the container
// widens; measured (6 mm grains, 1 thread, medians of 3): 33 k grains 109 -> 104 ns per
// particle-step, 133 k 129 -> 117, 530 k 127 -> 102; 8 and 16 cells gave about the same.
constexpr int kSortTile = 16;

// Particles per block of the contact loop: a function of n only, so that results do not depend
// on the number of threads. Large blocks keep most pairs inside one block (a pair's partner is
// up to about one layer of cells ahead); n/16 leaves enough blocks to share among threads.
std::size_t particle_block(std::size_t n) { return std::clamp<std::size_t>(n / 16, 512, 16384); }
std::size_t block_count(std::size_t n) { return n ? (n + particle_block(n) - 1) / particle_block(n) : 0; }
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

void World::setup() {
  finish_step();
  if (settings.skin <= 0.0) {
    double dmin = std::numeric_limits<double>::max();
    for (double r : particles.radius) dmin = std::min(dmin, 2.0 * r);
    settings.skin = particles.size() ? 0.25 * dmin : 1e-3;
  }
  rebuild();
  compute_forces(0.0, 0.0);
  ready_ = true;
}

void World::add_body(Body body) {
  finish_step();
  bodies.push_back(std::move(body));
  if (ready_) rebuild();
}

void World::step(bool finish) {
  if (!ready_) setup();
  const double dt = settings.timestep;
  auto t0 = Clock::now();
  max_displacement2_ = kick_drift_pack(0.5 * dt, dt);
  kick_pending_ = false;
  double max_body_move = 0.0;
  for (Body& b : bodies) {
    if (b.velocity == Vec3{}) continue;
    const Vec3 dx = dt * b.velocity;
    translate(b.shape, dx);
    b.reference += dx;
    b.moved_since_build += norm(dx);
    max_body_move = std::max(max_body_move, b.moved_since_build);
  }
  time_ += dt;
  ++steps_;
  times_.integrate += seconds_since(t0);

  const double half_skin = 0.5 * settings.skin;
  if (max_displacement2_ > half_skin * half_skin || max_body_move > half_skin) rebuild();
  if (finish) {
    compute_forces(dt, 0.5 * dt);  // ends with the second half kick
  } else {
    compute_forces(dt, 0.0, true);
    kick_pending_ = true;
    pending_half_dt_ = 0.5 * dt;
  }
}

void World::thread_blocks(std::size_t nblocks, int t, int nt, std::size_t& first,
                          std::size_t& last) const {
  if (block_split_.size() == static_cast<std::size_t>(nt) + 1 && block_split_.back() == nblocks) {
    first = block_split_[static_cast<std::size_t>(t)];
    last = block_split_[static_cast<std::size_t>(t) + 1];
  } else {  // even split, as OpenMP's static schedule
    first = nblocks * static_cast<std::size_t>(t) / static_cast<std::size_t>(nt);
    last = nblocks * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(nt);
  }
}

// Every kRebalanceSteps steps: a block moves from the slowest thread to its neighbour when that
// evens out their contact-loop times (each thread must keep a block).
void World::rebalance_blocks(std::size_t nblocks, int nt) {
  constexpr std::uint64_t kRebalanceSteps = 20;
  const auto unt = static_cast<std::size_t>(nt);
  if (block_split_.size() != unt + 1 || block_split_.back() != nblocks) {
    block_split_.resize(unt + 1);
    for (std::size_t t = 0; t <= unt; ++t) block_split_[t] = nblocks * t / unt;
    thread_busy_.assign(unt, 0.0);
    busy_steps_ = 0;
    return;
  }
  if (++busy_steps_ < kRebalanceSteps) return;
  for (std::size_t t = 0; t + 1 < unt; ++t) {
    const std::size_t na = block_split_[t + 1] - block_split_[t];
    const std::size_t nb = block_split_[t + 2] - block_split_[t + 1];
    const double a = thread_busy_[t], b = thread_busy_[t + 1];
    // Moving one block from the slower to the faster side, at their measured times per block.
    if (a > b && na > 1) {
      const double per = a / static_cast<double>(na);
      if (a - per > b + b / static_cast<double>(nb)) --block_split_[t + 1];
    } else if (b > a && nb > 1) {
      const double per = b / static_cast<double>(nb);
      if (b - per > a + a / static_cast<double>(na)) ++block_split_[t + 1];
    }
  }
  thread_busy_.assign(unt, 0.0);
  busy_steps_ = 0;
}

[[gnu::always_inline]] inline bool World::add_outside_block(std::size_t i,
                                                          std::uint32_t own_block_pairs, Vec3& f,
                                                          Vec3& t) const {
  const std::uint32_t r0 = pairs_.reverse_offset[i], r1 = pairs_.reverse_offset[i + 1];
  const std::uint32_t e0 = boundary_offset_[i], e1 = boundary_offset_[i + 1];
  const bool cross = r0 != r1 && pairs_.reverse_pair[r0] < own_block_pairs;
  if (!cross && e0 == e1) return false;
  if (cross)
    for (std::uint32_t r = r0; r < r1 && pairs_.reverse_pair[r] < own_block_pairs; ++r) {
      f -= cross_force_[r];
      t += cross_torque_j_[r];
    }
  for (std::uint32_t e = e0; e < e1; ++e) {
    f += boundary_force_[e];
    t += boundary_torque_[e];
  }
  return true;
}

// The second half kick left by an unfinished step, alone (the next step would do it with its
// first half kick).
void World::finish_step() {
  if (!kick_pending_) return;
  const auto t0 = Clock::now();
  Particles& p = particles;
  const std::size_t n = p.size();
  const double h = pending_half_dt_;
  const std::size_t block = particle_block(n), nblocks = block_count(n);
#pragma omp parallel if (n >= kParallelMin)
  {
    std::size_t first, last;
    thread_blocks(nblocks, omp_get_thread_num(), omp_get_num_threads(), first, last);
    for (std::size_t blk = first; blk < last; ++blk) {
      const std::size_t b1 = std::min(n, (blk + 1) * block);
      if (additions_pending_) {
        const std::uint32_t own_block_pairs = pairs_.offset[blk * block];
        for (std::size_t i = blk * block; i < b1; ++i) {
          Vec3 f = p.force[i], t = p.torque[i];
          if (add_outside_block(i, own_block_pairs, f, t)) p.force[i] = f, p.torque[i] = t;
        }
      }
      for (std::size_t i = blk * block; i < b1; ++i) {
        p.velocity[i] += (h * p.inv_mass[i]) * p.force[i];
        p.angular_velocity[i] += (h * p.inv_inertia[i]) * p.torque[i];
      }
    }
  }
  kick_pending_ = false;
  additions_pending_ = false;
  packed_ = false;
  times_.integrate += seconds_since(t0);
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
  if (kick_pending_)
    throw std::logic_error(std::string("World::") + what +
                           ": the last step is unfinished (call finish_step() first)");
}

// What the kernel reads of partner j, packed into one 32-byte and one 64-byte record per grain:
// j is read once or twice per contact, and the records cost one or two cache lines where the
// separate arrays cost six. The kick and drift pass the values they hold already (no re-read
// of the arrays).
[[gnu::always_inline]] inline void World::pack(std::size_t i, const Vec3& x, const Vec3& v,
                                               const Vec3& w) {
  shape_[i] = {x.x, x.y, x.z, particles.radius[i]};
  motion_[i] = {v, w, particles.mass[i], particles.material[i]};
}

void World::pack(std::size_t i) {
  pack(i, particles.position[i], particles.velocity[i], particles.angular_velocity[i]);
}

void World::size_records() {
  shape_.resize(particles.size() + images_.size());
  motion_.resize(particles.size() + images_.size());
}

void World::pack_images() {
  const std::size_t n = particles.size();
  for (std::size_t g = 0; g < images_.size(); ++g) {
    const std::uint32_t o = images_.owner[g];
    const Vec3 x = particles.position[o] + images_.shift[g];
    shape_[n + g] = {x.x, x.y, x.z, shape_[o].r};
    motion_[n + g] = motion_[o];
  }
}

// The first half kick and the drift in one pass, which also packs the partner records for the
// coming force pass (the same operations as separate passes: identical results, less traffic).
// Returns the largest squared displacement since the last rebuild.
double World::kick_drift_pack(double half_dt, double dt) {
  Particles& p = particles;
  const std::size_t n = p.size();
  size_records();
  const std::vector<Vec3>& at_build = position_at_build_;
  double max2 = 0.0;
  // The last step's second half kick, if it was left pending, then this step's first: the
  // same two additions as in two passes.
  const double h0 = kick_pending_ ? pending_half_dt_ : 0.0;
  const auto pass = [&](auto pending, auto additions) {
    double m2 = 0.0;
    // Over the blocks of the contact loop, so that each thread finds its particles in its cache.
    const std::size_t block = particle_block(n), nblocks = block_count(n);
#pragma omp parallel reduction(max : m2) if (n >= kParallelMin)
    {
    std::size_t first, last;
    thread_blocks(nblocks, omp_get_thread_num(), omp_get_num_threads(), first, last);
    for (std::size_t blk = first; blk < last; ++blk) {
      const std::size_t b1 = std::min(n, (blk + 1) * block);
      [[maybe_unused]] const std::uint32_t own_block_pairs =
          decltype(additions)::value ? pairs_.offset[blk * block] : 0;
      for (std::size_t i = blk * block; i < b1; ++i) {
        Vec3 f = p.force[i], t = p.torque[i];
        // The last step's final-pass additions, deferred to here (see compute_forces).
        if constexpr (decltype(additions)::value)
          if (add_outside_block(i, own_block_pairs, f, t)) p.force[i] = f, p.torque[i] = t;
        Vec3 v0 = p.velocity[i], w0 = p.angular_velocity[i];
        if constexpr (decltype(pending)::value) {
          v0 += (h0 * p.inv_mass[i]) * f;
          w0 += (h0 * p.inv_inertia[i]) * t;
        }
        const Vec3 v = v0 + (half_dt * p.inv_mass[i]) * f;
        const Vec3 w = w0 + (half_dt * p.inv_inertia[i]) * t;
        const Vec3 x = p.position[i] + dt * v;
        p.velocity[i] = v, p.angular_velocity[i] = w, p.position[i] = x;
        m2 = std::max(m2, norm2(x - at_build[i]));
        pack(i, x, v, w);
      }
    }
    }
    return m2;
  };
  if (additions_pending_)  // only with a pending kick
    max2 = pass(std::true_type{}, std::true_type{});
  else
    max2 = kick_pending_ ? pass(std::true_type{}, std::false_type{})
                         : pass(std::false_type{}, std::false_type{});
  additions_pending_ = false;
  pack_images();
  packed_ = true;
  return max2;
}

void World::rebuild() {
  const auto t0 = Clock::now();
  packed_ = false;  // slots may be permuted
  double rmax = 0.0;
  for (double r : particles.radius) rmax = std::max(rmax, r);
  const double cell = 2.0 * rmax + settings.skin;
  const bool periodic = is_periodic(settings.period);
  if (periodic) {
    const double per[3] = {settings.period.x, settings.period.y, settings.period.z};
    for (int a = 0; a < 3; ++a)
      if (per[a] > 0.0 && per[a] <= 2.0 * cell)
        throw std::invalid_argument(
            "world period along " + std::string(1, "xyz"[a]) + " = " + std::to_string(per[a]) +
            " m: must exceed twice the interaction range 2 r_max + skin = " +
            std::to_string(cell) + " m");
    wrap_positions(particles.position, settings.period);
  }
  grid_.build(particles.position, cell);

  std::vector<std::uint32_t> old_of_new;
  const bool sort_now = settings.sort_every_rebuilds > 0 &&
                        rebuilds_ % static_cast<std::uint64_t>(settings.sort_every_rebuilds) == 0;
  if (sort_now) {
    old_of_new = grid_.tiled_order(kSortTile);  // neighbours close in memory
    particles.permute(old_of_new);
    grid_.build(particles.position, cell);
  }

  // Into the buffers of the list before last (kept with 25 % slack by build_pair_list): a fresh
  // page costs 10-20 us on this VM, and glibc serves arrays above 32 MB with new pages every
  // time. Measured at 959 k grains (2 threads): the zeroing of the springs alone took 0.3-0.6 s
  // per rebuild in new vectors, 8-19 ms in reused ones; the neighbour stage went from 18 to
  // 8 % of the time. (Session 4 measured reuse 30 % slower at 107 k grains, where glibc still
  // recycles freed arrays; it was not slower there this time.) The spare doubles the list's
  // memory between rebuilds, not its peak: old and new list coexist during every rebuild.
  PairList fresh = std::move(spare_pairs_);
  if (periodic) {
    // The grains, then their images near the faces: one grid and one list over both.
    PeriodicImages fresh_images;
    build_periodic_pair_list(particles.position, particles.radius, settings.period, cell,
                             settings.skin, grid_, fresh_images, position_images_,
                             radius_images_, fresh, pair_scratch_);
    transfer_springs(pairs_, old_of_new, fresh, &images_, &fresh_images);
    images_ = std::move(fresh_images);
  } else {
    build_pair_list(grid_, particles.position, particles.radius, settings.skin, fresh,
                    pair_scratch_);
    transfer_springs(pairs_, old_of_new, fresh);
  }
  spare_pairs_ = std::move(pairs_);
  pairs_ = std::move(fresh);

  BoundaryList fresh_boundary;
  build_boundary_list(fresh_boundary);
  for (std::size_t e = 0; e < fresh_boundary.size(); ++e) {
    const std::uint32_t p = fresh_boundary.particle[e];
    const std::uint32_t op = old_of_new.empty() ? p : old_of_new[p];
    const long k = boundary_.find(op, fresh_boundary.body[e]);
    if (k >= 0) fresh_boundary.spring[e] = boundary_.spring[static_cast<std::size_t>(k)];
  }
  boundary_ = std::move(fresh_boundary);
  index_lists();

  position_at_build_ = particles.position;
  for (Body& b : bodies) b.moved_since_build = 0.0;
  // Not cleared: with every pair marked as touched, the next pass writes or clears the entry of
  // every pair that pass 2 reads, and a recording pass writes or clears every per-pair force.
  // Grown with 25 % slack: reallocating them at every rebuild (fresh pages from the system)
  // was about half of the rebuild time from 0.4 M grains on.
  const auto size_to = [](std::vector<Vec3>& a, std::size_t size) {
    if (size > a.capacity()) a.reserve(size + size / 4);
    a.resize(size);
  };
  size_to(contact_force_, pairs_.pairs());
  size_to(cross_force_, pairs_.pairs());
  size_to(cross_torque_j_, pairs_.pairs());
  touched_.assign(pairs_.pairs(), 1);  // the first pass clears the springs of pairs now apart
  boundary_force_.assign(boundary_.size(), Vec3{});
  boundary_torque_.assign(boundary_.size(), Vec3{});
  boundary_body_torque_.assign(boundary_.size(), Vec3{});
  ++rebuilds_;
  times_.neighbor += seconds_since(t0);
}

void World::index_lists() {
  const std::size_t n = particles.size();
  boundary_offset_.assign(n + 1, 0);
  for (std::uint32_t p : boundary_.particle) ++boundary_offset_[p + 1];
  for (std::size_t i = 0; i < n; ++i) boundary_offset_[i + 1] += boundary_offset_[i];
  pair_owner_.resize(pairs_.pairs());
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i)
    std::fill(pair_owner_.begin() + pairs_.offset[i], pair_owner_.begin() + pairs_.offset[i + 1],
              static_cast<std::uint32_t>(i));
  const auto& mat = particles.material;
  single_material_ =
      std::all_of(mat.begin(), mat.end(), [&](std::uint32_t m) { return m == mat.front(); });
}

void World::build_boundary_list(BoundaryList& out) const {
  const std::size_t n = particles.size();
  const std::size_t nb = bodies.size();
  // Per particle, the bodies within reach; particles ascend, so the list is sorted.
  std::vector<std::uint8_t>& flags = boundary_flags_;
  flags.resize(n * nb);
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i) {
    const double reach = particles.radius[i] + settings.skin;
    for (std::size_t b = 0; b < nb; ++b)
      flags[i * nb + b] = closest_point(bodies[b].shape, particles.position[i]).distance < reach;
  }
  out = {};
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t b = 0; b < nb; ++b)
      if (flags[i * nb + b]) {
        out.particle.push_back(static_cast<std::uint32_t>(i));
        out.body.push_back(static_cast<std::uint32_t>(b));
      }
  out.spring.assign(out.particle.size(), Vec3{});
}

void World::compute_forces(double spring_dt, double kick_half_dt, bool defer_additions) {
  auto t0 = Clock::now();
  const double dt = spring_dt;
  const std::size_t n = particles.size();
  const auto& x = particles.position;
  const auto& mass = particles.mass;
  const auto& mat = particles.material;

  // Pass 1 runs over fixed blocks of consecutive particles (their size depends on n only, not on
  // the thread count). Per particle i, over its half list: the force on i is summed (gravity
  // first, then the touching pairs in list order). What partner j receives is added to j at
  // once when j is in the same block (blocks own disjoint particles, so no two threads write
  // the same particle); when j is in a later block it goes to the pair's entry in j's reverse
  // list and pass 2 adds it. Each particle's sum therefore has one fixed order: gravity, the
  // contributions from its own block in list order, then those from earlier blocks in the order
  // of the reverse list, whatever the number of threads.
  //
  // The candidates are first split, without branches, into touching and not touching: whether a
  // pair touches is close to random, and a branch on it per pair costs a misprediction about
  // every other pair. The touching contacts are gathered into a batch (structure of arrays),
  // computed in SIMD lanes, and scattered back in gathering order.
  const Vec3 gravity = settings.gravity;
  const auto& slot = pairs_.reverse_slot;
  const std::size_t block = particle_block(n), nblocks = block_count(n);
  const int max_threads = omp_get_max_threads();
  if (batches_.size() < static_cast<std::size_t>(max_threads)) batches_.resize(max_threads);
  auto& force = particles.force;
  auto& torque = particles.torque;
  const bool record = record_pair_forces;
  // One PairParams for every particle pair (a single particle material): the batch lanes hold
  // it already and the gather skips the per-contact lookup.
  const PairParams* uniform = single_material_ && n ? &materials.pair(mat[0], mat[0]) : nullptr;
  const bool vector_gather = uniform && settings.vector_gather && batch_gather8_available();
  const auto flush = [&](HertzBatch& b, std::size_t block_end) {
    hertz_history_batch(b, dt);
    // The contacts of one owner are consecutive: its sum is carried in registers (the same
    // additions in the same order as adding to force[i] each time).
    std::uint32_t owner = b.size ? b.owner[0] : 0;
    Vec3 fo = b.size ? force[owner] : Vec3{}, to = b.size ? torque[owner] : Vec3{};
    for (std::size_t q = 0; q < b.size; ++q) {
      const std::uint32_t i = b.owner[q], k = b.pair[q], j = b.partner[q];
      if (i != owner) {
        force[owner] = fo, torque[owner] = to;
        owner = i, fo = force[i], to = torque[i];
      }
      const Vec3 fi{b.fx[q], b.fy[q], b.fz[q]};
      const Vec3 tj{b.tjx[q], b.tjy[q], b.tjz[q]};
      fo += fi;
      to += Vec3{b.tix[q], b.tiy[q], b.tiz[q]};
      pairs_.spring[k] = {b.sx[q], b.sy[q], b.sz[q]};
      if (record) contact_force_[k] = fi;
      if (j < block_end) {
        force[j] -= fi;
        torque[j] += tj;
      } else {
        cross_force_[slot[k]] = fi;
        cross_torque_j_[slot[k]] = tj;
      }
    }
    if (b.size) force[owner] = fo, torque[owner] = to;
    b.size = 0;
  };
  // The partner records (normally written by the step's kick and drift).
  if (!packed_) {
    size_records();
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
    for (std::size_t i = 0; i < n; ++i) pack(i);
    pack_images();
  }
  packed_ = false;  // consumed: anything may change the particles before the next step
  const auto team = static_cast<std::size_t>(n >= kParallelMin ? max_threads : 1);
  if (thread_busy_.size() != team) thread_busy_.assign(team, 0.0);
  const auto loop_start = Clock::now();
#pragma omp parallel if (n >= kParallelMin)
  {
    HertzBatch& batch = batches_[static_cast<std::size_t>(omp_get_thread_num())];
    batch.size = 0;
    if (uniform)
      for (std::size_t q = 0; q < HertzBatch::kCapacity; ++q) {
        batch.youngs[q] = uniform->effective_youngs, batch.shear[q] = uniform->effective_shear;
        batch.beta[q] = uniform->beta, batch.friction[q] = uniform->friction;
      }
    // Static, like the particle loops of the kicks and the drift: each thread then works on
    // the same particles in every stage and finds them in its own cache. (Dynamic scheduling
    // gives the same results but moved the blocks between the cores: on quick, 2 threads, the
    // kicks and drift took 3.5x as long.)
    const int tid = omp_get_thread_num();
    std::size_t first, last;
    thread_blocks(nblocks, tid, omp_get_num_threads(), first, last);
    for (std::size_t blk = first; blk < last; ++blk) {
      const std::size_t b0 = blk * block, b1 = std::min(n, b0 + block);
      for (std::size_t i = b0; i < b1; ++i) {
        force[i] = mass[i] * gravity;
        torque[i] = {};
      }
      // One flat loop over the block's pairs in list order (owners ascend), not a loop per
      // particle: a particle has only a few candidates, and the exits of four short loops per
      // particle were mispredicted branches. The owner's data come from the packed records.
      const std::uint32_t* const owner = pair_owner_.data();
      const std::uint32_t* const partner = pairs_.partner.data();
      const GrainShape* const shape = shape_.data();
      const GrainMotion* const motion = motion_.data();
      const Vec3* const spring = pairs_.spring.data();
      const std::uint32_t k_begin = pairs_.offset[b0], k_end = pairs_.offset[b1];
      constexpr std::uint32_t kChunk = 64;
      // With the vector gather, touching pairs are taken eight at a time; fewer than eight left
      // at the end of a chunk wait at the front of `touching` for the next one (the contacts
      // keep their list order, so the results do not change).
      std::uint32_t touching[kChunk + 16], apart[kChunk + 8], separated[kChunk + 8];
      std::uint32_t pending = 0;
      std::uint8_t* const touched = touched_.data();
      const auto gather_one = [&](std::uint32_t k) {
        if (batch.size == HertzBatch::kCapacity) flush(batch, b1);
        const std::size_t s = batch.size++;
        batch_gather1(batch, s, k, owner, partner, shape, motion, spring);
        if (!uniform) {
          const PairParams& pp =
              materials.pair(motion[owner[k]].material, motion[partner[k]].material);
          batch.youngs[s] = pp.effective_youngs, batch.shear[s] = pp.effective_shear;
          batch.beta[s] = pp.beta, batch.friction[s] = pp.friction;
        }
      };
      for (std::uint32_t kb = k_begin; kb < k_end; kb += kChunk) {
        const std::uint32_t ke = std::min(kb + kChunk, k_end);
        std::uint32_t nt = pending, na = 0, ns = 0;
        split_candidates(settings.vector_gather, kb, ke, kChunk, k_end - 1, owner, partner,
                         shape, motion, spring, touched, touching, nt, apart, na, separated, ns);
        // A pair apart now and at the last pass has a zero spring and zero entries already:
        // only pairs that have just separated are cleared (writing zeros over zeros into the
        // scattered reverse entries cost a quarter of the stage; testing each pair apart for
        // it, 3 % of the run, before the split did it eight pairs at a time).
        if (record)  // may be stale from passes that did not record
          for (std::uint32_t q = 0; q < na; ++q) contact_force_[apart[q]] = {};
        for (std::uint32_t q = 0; q < ns; ++q) {
          const std::uint32_t k = separated[q];
          pairs_.spring[k] = {};
          if (partner[k] >= b1) cross_force_[slot[k]] = cross_torque_j_[slot[k]] = {};
        }
        if (vector_gather) {
          std::uint32_t q = 0;
          for (; q + 8 <= nt; q += 8) {
            if (batch.size + 8 > HertzBatch::kCapacity) flush(batch, b1);
            batch_gather8(batch, batch.size, touching + q, owner, partner, shape, motion, spring);
            batch.size += 8;
          }
          pending = nt - q;
          for (std::uint32_t u = 0; u < pending; ++u) touching[u] = touching[q + u];
        } else {
          for (std::uint32_t q = 0; q < nt; ++q) gather_one(touching[q]);
        }
      }
      for (std::uint32_t u = 0; u < pending; ++u) gather_one(touching[u]);
      flush(batch, b1);
    }
    if (static_cast<std::size_t>(tid) < thread_busy_.size())
      thread_busy_[static_cast<std::size_t>(tid)] += seconds_since(loop_start);
  }
  rebalance_blocks(nblocks, n >= kParallelMin ? omp_get_max_threads() : 1);

  times_.pair += seconds_since(t0);

  // Wall and rod contacts, one per boundary candidate (they only read the particles): the
  // closest point per candidate, then the touching ones in SIMD batches like the pairs.
  t0 = Clock::now();
  const std::size_t ne = boundary_.size();
  if (wall_batches_.size() < static_cast<std::size_t>(max_threads))
    wall_batches_.resize(max_threads);
  const auto flush_walls = [&](WallBatch& b) {
    hertz_wall_batch(b, dt);
    for (std::size_t q = 0; q < b.size; ++q) {
      const std::uint32_t e = b.entry[q], p = boundary_.particle[e];
      const Body& body = bodies[boundary_.body[e]];
      const Vec3 f{b.fx[q], b.fy[q], b.fz[q]};
      const Vec3 normal{b.nx[q], b.ny[q], b.nz[q]};
      const double overlap = b.radius[q] - b.distance[q];
      const double lever_i = b.radius[q] - 0.5 * overlap;  // as in the kernel
      boundary_.spring[e] = {b.sx[q], b.sy[q], b.sz[q]};
      boundary_force_[e] = f;
      boundary_torque_[e] = {b.tx[q], b.ty[q], b.tz[q]};
      const Vec3 contact_point = x[p] - lever_i * normal;
      boundary_body_torque_[e] = cross(contact_point - body.reference, -f);
    }
    b.size = 0;
  };
#pragma omp parallel if (ne >= kParallelMin)
  {
    WallBatch& batch = wall_batches_[static_cast<std::size_t>(omp_get_thread_num())];
    batch.size = 0;
    // The grain's values from its packed records (the same values as the particle arrays in
    // this pass): two cache lines per candidate instead of one per array (five), for grains
    // spread thinly along the walls.
    const GrainShape* const shape = shape_.data();
    const GrainMotion* const motion = motion_.data();
#pragma omp for schedule(static) nowait
    for (std::size_t e = 0; e < ne; ++e) {
      const std::uint32_t p = boundary_.particle[e];
      const std::uint32_t p_ahead = boundary_.particle[std::min(e + 8, ne - 1)];
      __builtin_prefetch(&shape[p_ahead]);
      __builtin_prefetch(&motion[p_ahead]);
      const Body& body = bodies[boundary_.body[e]];
      const GrainShape& gs = shape[p];
      const GrainMotion& gm = motion[p];
      const SurfacePoint sp = closest_point(body.shape, Vec3{gs.x, gs.y, gs.z});
      if (gs.r - sp.distance <= 0.0) {
        boundary_.spring[e] = {};
        boundary_force_[e] = boundary_torque_[e] = boundary_body_torque_[e] = {};
        continue;
      }
      const std::size_t q = batch.size++;
      batch.nx[q] = sp.normal.x, batch.ny[q] = sp.normal.y, batch.nz[q] = sp.normal.z;
      batch.radius[q] = gs.r, batch.distance[q] = sp.distance, batch.mass[q] = gm.mass;
      const Vec3 rv = gm.velocity - body.velocity;
      batch.rvx[q] = rv.x, batch.rvy[q] = rv.y, batch.rvz[q] = rv.z;
      const Vec3& wp = gm.angular_velocity;
      batch.wx[q] = wp.x, batch.wy[q] = wp.y, batch.wz[q] = wp.z;
      const PairParams& pp = materials.pair(gm.material, body.material);
      batch.youngs[q] = pp.effective_youngs, batch.shear[q] = pp.effective_shear;
      batch.beta[q] = pp.beta, batch.friction[q] = pp.friction;
      const Vec3& s0 = boundary_.spring[e];
      batch.sx[q] = s0.x, batch.sy[q] = s0.y, batch.sz[q] = s0.z;
      batch.entry[q] = static_cast<std::uint32_t>(e);
      if (batch.size == WallBatch::kCapacity) flush_walls(batch);
    }
    flush_walls(batch);
  }
  for (Body& b : bodies) b.force = b.torque = {};
  for (std::size_t e = 0; e < ne; ++e) {
    Body& b = bodies[boundary_.body[e]];
    b.force -= boundary_force_[e];
    b.torque += boundary_body_torque_[e];
  }
  times_.boundary += seconds_since(t0);

  // Final pass, per particle: what it receives from earlier blocks, in the fixed order of the
  // reverse index (a particle's reverse list ascends by pair, and the pairs of earlier blocks
  // are the entries below the first pair of its own block), then its wall and rod contacts in
  // list order; then, in a step, the second half kick (one pass instead of three).
  t0 = Clock::now();
  const auto& inv_mass = particles.inv_mass;
  const auto& inv_inertia = particles.inv_inertia;
  auto& vel = particles.velocity;
  auto& ang = particles.angular_velocity;
  // Over the blocks of the contact loop (the same particles per thread as there), in two
  // loops: the additions, then the kick, branch-free over the whole block. Periodic worlds get
  // their own instantiation, so that the image loop costs the plain one nothing.
  const auto final_pass = [&](auto with_images) {
    constexpr bool kImages = decltype(with_images)::value;
#pragma omp parallel if (n >= kParallelMin)
    {
    std::size_t first, last;
    thread_blocks(nblocks, omp_get_thread_num(), omp_get_num_threads(), first, last);
    for (std::size_t blk = first; blk < last; ++blk) {
      const std::size_t b0 = blk * block, b1 = std::min(n, b0 + block);
      const std::uint32_t own_block_pairs = pairs_.offset[b0];
      for (std::size_t i = b0; i < b1; ++i) {
        if constexpr (!kImages) {
          Vec3 f = force[i], t = torque[i];
          if (add_outside_block(i, own_block_pairs, f, t)) force[i] = f, torque[i] = t;
        } else {
          // Periodic worlds: between the earlier blocks' entries and the walls, the pairs whose
          // partner is one of i's images (always kept apart in pass 1), image after image in
          // the order of their reverse lists.
          const std::uint32_t r0 = pairs_.reverse_offset[i], r1 = pairs_.reverse_offset[i + 1];
          const std::uint32_t e0 = boundary_offset_[i], e1 = boundary_offset_[i + 1];
          const std::uint32_t g0 = images_.offset[i], g1 = images_.offset[i + 1];
          const bool cross = r0 != r1 && pairs_.reverse_pair[r0] < own_block_pairs;
          if (cross || e0 != e1 || g0 != g1) {
            Vec3 f = force[i];
            Vec3 t = torque[i];
            if (cross)
              for (std::uint32_t r = r0; r < r1 && pairs_.reverse_pair[r] < own_block_pairs; ++r) {
                f -= cross_force_[r];
                t += cross_torque_j_[r];
              }
            for (std::uint32_t g = g0; g < g1; ++g)
              for (std::uint32_t r = pairs_.reverse_offset[n + g];
                   r < pairs_.reverse_offset[n + g + 1]; ++r) {
                f -= cross_force_[r];
                t += cross_torque_j_[r];
              }
            for (std::uint32_t e = e0; e < e1; ++e) {
              f += boundary_force_[e];
              t += boundary_torque_[e];
            }
            force[i] = f;
            torque[i] = t;
          }
        }
      }
      if (kick_half_dt != 0.0)
        for (std::size_t i = b0; i < b1; ++i) {
          vel[i] += (kick_half_dt * inv_mass[i]) * force[i];
          ang[i] += (kick_half_dt * inv_inertia[i]) * torque[i];
        }
    }
    }
  };
  if (defer_additions && kick_half_dt == 0.0 && images_.owner.empty())
    additions_pending_ = true;  // done by the next kick
  else if (images_.owner.empty())
    final_pass(std::false_type{});
  else
    final_pass(std::true_type{});
  times_.integrate += seconds_since(t0);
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
  b += bytes_of(position_at_build_) + bytes_of(contact_force_) + bytes_of(cross_force_) + bytes_of(cross_torque_j_) +
       bytes_of(touched_) + bytes_of(boundary_force_) + bytes_of(boundary_torque_) +
       bytes_of(boundary_body_torque_);
  b += bytes_of(grid_.cell_start()) + bytes_of(grid_.cell_particles()) + bytes_of(grid_.particle_cell());
  b += bytes_of(batches_) + bytes_of(wall_batches_) + bytes_of(shape_) + bytes_of(motion_);
  b += bytes_of(images_.owner) + bytes_of(images_.shift) + bytes_of(images_.offset) +
       bytes_of(position_images_) + bytes_of(radius_images_);
  return b;
}

namespace {

struct Fnv {
  std::uint64_t h = 1469598103934665603ull;
  void bytes(const void* data, std::size_t len) {
    const auto* c = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < len; ++i) {
      h ^= c[i];
      h *= 1099511628211ull;
    }
  }
  template <class T>
  void vec(const std::vector<T>& a) {
    bytes(a.data(), a.size() * sizeof(T));
  }
};

using binary::get;
using binary::get_vec;
using binary::put;
using binary::put_vec;

constexpr std::uint64_t kCheckpointMagic = 0x33304b4350524e49ull;  // "INRPCK03"

}  // namespace

std::uint64_t World::state_checksum() const {
  require_finished("state_checksum");
  Fnv f;
  f.vec(particles.position);
  f.vec(particles.velocity);
  f.vec(particles.angular_velocity);
  f.vec(particles.force);
  f.vec(particles.torque);
  f.vec(particles.id);
  f.vec(pairs_.partner);
  f.vec(pairs_.spring);
  f.vec(boundary_.spring);
  for (const Body& b : bodies) {
    f.bytes(&b.force, sizeof(Vec3));
    f.bytes(&b.reference, sizeof(Vec3));
  }
  f.bytes(&time_, sizeof(time_));
  return f.h;
}

void World::save(std::ostream& out) const {
  require_finished("save");
  if (is_periodic(settings.period))
    throw std::logic_error("World::save: periodic worlds are not checkpointed");
  put(out, kCheckpointMagic);
  put(out, time_);
  put(out, steps_);
  put(out, rebuilds_);
  put(out, settings.timestep);
  put(out, settings.gravity);
  put(out, settings.skin);
  put(out, settings.sort_every_rebuilds);
  const Particles& p = particles;
  put_vec(out, p.position);
  put_vec(out, p.velocity);
  put_vec(out, p.angular_velocity);
  put_vec(out, p.force);
  put_vec(out, p.torque);
  put_vec(out, p.radius);
  put_vec(out, p.mass);
  put_vec(out, p.inv_mass);
  put_vec(out, p.inv_inertia);
  put_vec(out, p.material);
  put_vec(out, p.id);
  put_vec(out, pairs_.offset);
  put_vec(out, pairs_.partner);
  put_vec(out, pairs_.spring);
  put_vec(out, pairs_.reverse_offset);
  put_vec(out, pairs_.reverse_pair);
  put_vec(out, boundary_.particle);
  put_vec(out, boundary_.body);
  put_vec(out, boundary_.spring);
  put_vec(out, position_at_build_);
  put(out, times_);
  // The last force pass per contact (snapshots and statistics read them right after a load).
  // Per pair k in list order (kept in reverse-list order in memory).
  // The torques on j are those of the cross-block pairs (the others are not kept).
  put_vec(out, contact_force_);
  put_vec(out, std::vector<Vec3>{});  // was the torque on i per contact (format 03 keeps the slot)
  std::vector<Vec3> by_pair(cross_torque_j_.size());
  for (std::size_t k = 0; k < by_pair.size(); ++k) by_pair[k] = cross_torque_j_[pairs_.reverse_slot[k]];
  put_vec(out, by_pair);
  put_vec(out, boundary_force_);
  put_vec(out, boundary_torque_);
  put_vec(out, boundary_body_torque_);
  const std::uint64_t nb = bodies.size();
  put(out, nb);
  for (const Body& b : bodies) {
    put(out, b.reference);
    put(out, b.velocity);
    put(out, b.force);
    put(out, b.torque);
    put(out, b.moved_since_build);
  }
}

void World::load(std::istream& in) {
  if (is_periodic(settings.period))
    throw std::logic_error("World::load: periodic worlds are not checkpointed");
  kick_pending_ = false;  // the loaded state is a finished step
  additions_pending_ = false;
  std::uint64_t magic = 0;
  get(in, magic);
  if (magic != kCheckpointMagic) throw std::runtime_error("not an intrude checkpoint");
  get(in, time_);
  get(in, steps_);
  get(in, rebuilds_);
  get(in, settings.timestep);
  get(in, settings.gravity);
  get(in, settings.skin);
  get(in, settings.sort_every_rebuilds);
  Particles& p = particles;
  get_vec(in, p.position);
  get_vec(in, p.velocity);
  get_vec(in, p.angular_velocity);
  get_vec(in, p.force);
  get_vec(in, p.torque);
  get_vec(in, p.radius);
  get_vec(in, p.mass);
  get_vec(in, p.inv_mass);
  get_vec(in, p.inv_inertia);
  get_vec(in, p.material);
  get_vec(in, p.id);
  get_vec(in, pairs_.offset);
  get_vec(in, pairs_.partner);
  get_vec(in, pairs_.spring);
  get_vec(in, pairs_.reverse_offset);
  get_vec(in, pairs_.reverse_pair);
  get_vec(in, boundary_.particle);
  get_vec(in, boundary_.body);
  get_vec(in, boundary_.spring);
  get_vec(in, position_at_build_);
  get(in, times_);
  fill_reverse_slots(pairs_);
  get_vec(in, contact_force_);
  if (contact_force_.size() != pairs_.pairs())
    throw std::runtime_error("checkpoint is corrupt (pair forces)");
  std::vector<Vec3> by_pair;  // files written before the slot was emptied hold the torques on i
  get_vec(in, by_pair);
  get_vec(in, by_pair);
  if (by_pair.size() != pairs_.pairs()) throw std::runtime_error("checkpoint is corrupt (pair torques)");
  // Pass 2 reads only entries that pass 1 of the same force pass writes (or clears: every pair
  // counts as touching before the first pass), so the reverse-list buffers need no restoring
  // beyond their size; the forces are restored for the cross pairs all the same.
  cross_force_.resize(by_pair.size());
  cross_torque_j_.resize(by_pair.size());
  for (std::size_t k = 0; k < by_pair.size(); ++k) {
    cross_force_[pairs_.reverse_slot[k]] = contact_force_[k];
    cross_torque_j_[pairs_.reverse_slot[k]] = by_pair[k];
  }
  touched_.assign(pairs_.pairs(), 1);
  index_lists();
  get_vec(in, boundary_force_);
  get_vec(in, boundary_torque_);
  get_vec(in, boundary_body_torque_);
  std::uint64_t nb = 0;
  get(in, nb);
  if (nb != bodies.size())
    throw std::runtime_error("checkpoint has " + std::to_string(nb) + " bodies, the scene has " +
                             std::to_string(bodies.size()));
  for (Body& b : bodies) {
    Vec3 reference;
    get(in, reference);
    place(b.shape, reference);
    b.reference = reference;
    get(in, b.velocity);
    get(in, b.force);
    get(in, b.torque);
    get(in, b.moved_since_build);
  }
  if (contact_force_.size() != pairs_.pairs() || boundary_force_.size() != boundary_.size())
    throw std::runtime_error("checkpoint is corrupt (contact arrays)");
  ready_ = true;
}

}  // namespace intrude
