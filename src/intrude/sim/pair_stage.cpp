// Stage 4 of the step: particle-particle contacts. Per touching pair, the Hertz–Mindlin law
// with tangential history (contact/) in SIMD batches; each particle's force summed in a fixed
// order within its block, what crosses into a later block kept per pair for the reduction.
#include <omp.h>

#include <algorithm>

#include "intrude/sim/stage_clock.hpp"
#include "intrude/sim/world.hpp"

namespace intrude {

void World::pair_stage(double spring_dt) {
  const auto t0 = Clock::now();
  const double dt = spring_dt;
  const std::size_t n = particles.size();
  const auto& mass = particles.mass;
  const auto& mat = particles.material;

  // The contact loop runs over fixed blocks of consecutive particles (their size depends on n only,
  // not on the thread count). Per particle i, over its half list: the force on i is summed (gravity
  // first, then the touching pairs in list order). What partner j receives is added to j at
  // once when j is in the same block (blocks own disjoint particles, so no two threads write
  // the same particle); when j is in a later block it goes to the pair's entry in j's reverse
  // list and the reduction adds it. Each particle's sum therefore has one fixed order: gravity, the
  // contributions from its own block in list order, then those from earlier blocks in the order
  // of the reverse list, whatever the number of threads.
  //
  // The candidates are first split, without branches, into touching and not touching: whether a
  // pair touches is close to random, and a branch on it per pair costs a misprediction about
  // every other pair. The touching contacts are gathered into a batch (structure of arrays),
  // computed in SIMD lanes, and scattered back in gathering order.
  const Vec3 gravity = settings.gravity;
  const auto& slot = pairs_.reverse_slot;
  const std::size_t block = BlockSchedule::block_size(n);
  const std::size_t nblocks = BlockSchedule::block_count(n);
  const int max_threads = omp_get_max_threads();
  if (batches_.size() < static_cast<std::size_t>(max_threads)) batches_.resize(max_threads);
  auto& force = particles.force;
  auto& torque = particles.torque;
  const bool record = record_pair_forces;
  // One PairParams for every particle pair (a single particle material): the batch lanes hold
  // it already and the gather skips the per-contact lookup.
  const PairParams* uniform = single_material_ && n ? &materials.pair(mat[0], mat[0]) : nullptr;
  // The split runs eight pairs at a time whenever the CPU has vector code for it, the gather
  // only with one material (its lanes of the material parameters are filled once).
  const GatherIsa isa = settings.vector_gather ? batch_gather_isa() : GatherIsa::kScalar;
  const bool vector_gather = uniform && isa != GatherIsa::kScalar;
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
  ensure_records();  // normally written by the step's kick and drift
  schedule_.prepare(n >= kParallelMin ? max_threads : 1);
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
    // The same blocks per thread as the kicks and the drift: each thread then works on the same
    // particles in every stage and finds them in its own cache (dynamic scheduling gives the
    // same results but moves the blocks between the cores: on quick, 2 threads, the kicks and
    // drift take 3.5x as long).
    const int tid = omp_get_thread_num();
    std::size_t first, last;
    schedule_.range(nblocks, tid, omp_get_num_threads(), first, last);
    for (std::size_t blk = first; blk < last; ++blk) {
      const std::size_t b0 = blk * block, b1 = std::min(n, b0 + block);
      for (std::size_t i = b0; i < b1; ++i) {
        force[i] = mass[i] * gravity;
        torque[i] = {};
      }
      // One flat loop over the block's pairs in list order (owners ascend), not a loop per
      // particle: a particle has only a few candidates, and the exits of four short loops per
      // particle are mispredicted branches. The owner's data come from the packed records.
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
        split_candidates(isa, kb, ke, kChunk, k_end - 1, owner, partner, shape, motion, spring,
                         touched, touching, nt, apart, na, separated, ns);
        // A pair apart now and at the last pass has a zero spring and zero entries already:
        // only pairs that have just separated are cleared (writing zeros over zeros into the
        // scattered reverse entries costs a quarter of the stage; the split finds the pairs
        // that have just separated eight at a time, where a test per pair apart costs 3 %).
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
            batch_gather8(batch, batch.size, touching + q, owner, partner, shape, motion, spring,
                          isa);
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
    schedule_.add_busy(tid, seconds_since(loop_start));
  }
  schedule_.rebalance(nblocks, n >= kParallelMin ? omp_get_max_threads() : 1);
  times_.pair += seconds_since(t0);
}

}  // namespace intrude
