// Stages 1 and 6 of the step: the first half kick and the drift (which also pack the partner
// records the contact kernels read), and the reduction that completes each particle's force
// before the second half kick. Velocity Verlet as LIGGGHTS `fix nve/sphere`:
//   v += (h / m) F,  w += (h / I) T  (h = dt/2),  x += dt v.
#include <omp.h>

#include <algorithm>
#include <type_traits>

#include "intrude/sim/stage_clock.hpp"
#include "intrude/sim/world.hpp"

namespace intrude {

namespace {

// The half kick, the only place it is written.
[[gnu::always_inline]] inline void kick(Vec3& v, Vec3& w, double h, double inv_mass,
                                        double inv_inertia, const Vec3& f, const Vec3& t) {
  v += (h * inv_mass) * f;
  w += (h * inv_inertia) * t;
}

}  // namespace

// What the kernel reads of partner j, packed into one 32-byte and one 64-byte record per grain:
// j is read once or twice per contact, and the records cost one or two cache lines where the
// separate arrays cost six. The kick and drift pass the values they hold already.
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

void World::ensure_records() {
  if (!records_current_) {
    const std::size_t n = particles.size();
    size_records();
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
    for (std::size_t i = 0; i < n; ++i) pack(i);
    pack_images();
  }
  records_current_ = false;  // consumed: anything may change the particles before the next step
}

template <bool kImages>
[[gnu::always_inline]] inline bool World::add_outside_block(std::size_t i,
                                                            std::uint32_t own_block_pairs, Vec3& f,
                                                            Vec3& t) const {
  const std::uint32_t r0 = pairs_.reverse_offset[i], r1 = pairs_.reverse_offset[i + 1];
  const std::uint32_t e0 = boundary_offset_[i], e1 = boundary_offset_[i + 1];
  // A particle's reverse list ascends by pair, and the pairs of earlier blocks are the entries
  // below the first pair of its own block.
  const bool cross = r0 != r1 && pairs_.reverse_pair[r0] < own_block_pairs;
  [[maybe_unused]] std::uint32_t g0 = 0, g1 = 0;
  if constexpr (kImages) g0 = images_.offset[i], g1 = images_.offset[i + 1];
  if (!cross && e0 == e1 && g0 == g1) return false;
  if (cross)
    for (std::uint32_t r = r0; r < r1 && pairs_.reverse_pair[r] < own_block_pairs; ++r) {
      f -= cross_force_[r];
      t += cross_torque_j_[r];
    }
  if constexpr (kImages) {
    // The pairs whose partner is one of i's images (always kept apart in the contact loop),
    // image after image in the order of their reverse lists.
    const std::size_t n = particles.size();
    for (std::uint32_t g = g0; g < g1; ++g)
      for (std::uint32_t r = pairs_.reverse_offset[n + g]; r < pairs_.reverse_offset[n + g + 1];
           ++r) {
        f -= cross_force_[r];
        t += cross_torque_j_[r];
      }
  }
  for (std::uint32_t e = e0; e < e1; ++e) {
    f += boundary_force_[e];
    t += boundary_torque_[e];
  }
  return true;
}

// The first half kick and the drift in one pass, which also packs the partner records for the
// coming force pass; work an unfinished step left (its reduction's additions, its second half
// kick) is done first in the same pass. The same operations in the same order as separate
// passes: identical results, less memory traffic. Returns the largest squared displacement
// since the last rebuild.
double World::kick_drift(double half_dt, double dt) {
  Particles& p = particles;
  const std::size_t n = p.size();
  size_records();
  const std::vector<Vec3>& at_build = position_at_build_;
  const double h0 = pending_.kick ? pending_.half_dt : 0.0;
  const auto pass = [&](auto pending_kick, auto additions) {
    double m2 = 0.0;
    const std::size_t block = BlockSchedule::block_size(n);
    const std::size_t nblocks = BlockSchedule::block_count(n);
#pragma omp parallel reduction(max : m2) if (n >= kParallelMin)
    {
      std::size_t first, last;
      schedule_.range(nblocks, omp_get_thread_num(), omp_get_num_threads(), first, last);
      for (std::size_t blk = first; blk < last; ++blk) {
        const std::size_t b1 = std::min(n, (blk + 1) * block);
        [[maybe_unused]] const std::uint32_t own_block_pairs =
            decltype(additions)::value ? pairs_.offset[blk * block] : 0;
        for (std::size_t i = blk * block; i < b1; ++i) {
          Vec3 f = p.force[i], t = p.torque[i];
          if constexpr (decltype(additions)::value)
            if (add_outside_block<false>(i, own_block_pairs, f, t)) p.force[i] = f, p.torque[i] = t;
          Vec3 v = p.velocity[i], w = p.angular_velocity[i];
          if constexpr (decltype(pending_kick)::value)
            kick(v, w, h0, p.inv_mass[i], p.inv_inertia[i], f, t);
          kick(v, w, half_dt, p.inv_mass[i], p.inv_inertia[i], f, t);
          const Vec3 x = p.position[i] + dt * v;
          p.velocity[i] = v, p.angular_velocity[i] = w, p.position[i] = x;
          m2 = std::max(m2, norm2(x - at_build[i]));
          pack(i, x, v, w);
        }
      }
    }
    return m2;
  };
  double max2;
  if (pending_.additions)  // only with a pending kick
    max2 = pass(std::true_type{}, std::true_type{});
  else if (pending_.kick)
    max2 = pass(std::true_type{}, std::false_type{});
  else
    max2 = pass(std::false_type{}, std::false_type{});
  pending_ = {};
  pack_images();
  records_current_ = true;
  return max2;
}

void World::reduce_kick(bool additions, double half_dt) {
  const auto t0 = Clock::now();
  if (images_.owner.empty())
    reduce_kick_pass<false>(additions, half_dt);
  else
    reduce_kick_pass<true>(additions, half_dt);
  times_.integrate += seconds_since(t0);
}

// Over the blocks of the contact loop (the same particles per thread as there), in two loops:
// the additions, then the kick, branch-free over the whole block. Periodic worlds get their own
// instantiation, so that the image loop costs the plain one nothing.
template <bool kImages>
void World::reduce_kick_pass(bool additions, double half_dt) {
  Particles& p = particles;
  const std::size_t n = p.size();
  const std::size_t block = BlockSchedule::block_size(n);
  const std::size_t nblocks = BlockSchedule::block_count(n);
#pragma omp parallel if (n >= kParallelMin)
  {
    std::size_t first, last;
    schedule_.range(nblocks, omp_get_thread_num(), omp_get_num_threads(), first, last);
    for (std::size_t blk = first; blk < last; ++blk) {
      const std::size_t b0 = blk * block, b1 = std::min(n, b0 + block);
      if (additions) {
        const std::uint32_t own_block_pairs = pairs_.offset[b0];
        for (std::size_t i = b0; i < b1; ++i) {
          Vec3 f = p.force[i], t = p.torque[i];
          if (add_outside_block<kImages>(i, own_block_pairs, f, t)) p.force[i] = f, p.torque[i] = t;
        }
      }
      if (half_dt != 0.0)
        for (std::size_t i = b0; i < b1; ++i)
          kick(p.velocity[i], p.angular_velocity[i], half_dt, p.inv_mass[i], p.inv_inertia[i],
               p.force[i], p.torque[i]);
    }
  }
}

}  // namespace intrude
