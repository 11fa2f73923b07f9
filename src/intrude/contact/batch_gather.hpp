// Filling a HertzBatch from the packed partner records: eight touching pairs at a time, by
// loading whole records as vectors and transposing them in registers (AVX-512, or AVX2 four
// records at a time), instead of one scalar load and store per lane value. Only data movement
// and the subtractions of the scalar gather (d = x_i - x_j, rv = v_i - v_j, lane by lane): the
// lanes are bit-identical to it.
#pragma once

#include <cstddef>
#include <cstdint>

#include "intrude/contact/hertz_batch.hpp"
#include "intrude/core/vec3.hpp"

namespace intrude {

// What the contact kernel reads of a grain, packed: one 32-byte and one 64-byte record.
struct alignas(32) GrainShape {
  double x, y, z, r;
};
struct alignas(64) GrainMotion {
  Vec3 velocity, angular_velocity;
  double mass;
  std::uint32_t material;
};

// Lane s of `b` from pair k, one value at a time: geometry, velocities, masses, spring and the
// bookkeeping indices (not the material lanes). What batch_gather8 does for eight pairs.
inline void batch_gather1(HertzBatch& b, std::size_t s, std::uint32_t k, const std::uint32_t* owner,
                          const std::uint32_t* partner, const GrainShape* shape,
                          const GrainMotion* motion, const Vec3* spring) {
  const std::uint32_t i = owner[k], j = partner[k];
  const GrainShape& gi = shape[i];
  const GrainShape& gj = shape[j];
  const GrainMotion& mi = motion[i];
  const GrainMotion& mj = motion[j];
  b.dx[s] = gi.x - gj.x, b.dy[s] = gi.y - gj.y, b.dz[s] = gi.z - gj.z;
  b.ri[s] = gi.r, b.rj[s] = gj.r, b.mi[s] = mi.mass, b.mj[s] = mj.mass;
  b.rvx[s] = mi.velocity.x - mj.velocity.x;
  b.rvy[s] = mi.velocity.y - mj.velocity.y;
  b.rvz[s] = mi.velocity.z - mj.velocity.z;
  b.wix[s] = mi.angular_velocity.x, b.wiy[s] = mi.angular_velocity.y;
  b.wiz[s] = mi.angular_velocity.z;
  b.wjx[s] = mj.angular_velocity.x, b.wjy[s] = mj.angular_velocity.y;
  b.wjz[s] = mj.angular_velocity.z;
  b.sx[s] = spring[k].x, b.sy[s] = spring[k].y, b.sz[s] = spring[k].z;
  b.owner[s] = i, b.pair[s] = k, b.partner[s] = j;
}

// The vector code of the gather and the split: none (scalar, also in sanitizer builds), AVX2
// (four records per transpose) or AVX-512 F/VL (eight).
enum class GatherIsa { kScalar, kAvx2, kAvx512 };
// The widest this CPU and build run, checked once.
GatherIsa batch_gather_isa();
// True when the widest is a vector one (gather8 is then faster than eight batch_gather1).
bool batch_gather8_available();

// Lanes [s, s + 8) of `b` from the pairs pair[0..8) (owners owner[pair[q]], partners
// partner[pair[q]]): geometry, velocities, masses, springs and the bookkeeping indices. The
// material lanes are left alone (the caller fills them once for a single material). Requires
// s + 8 <= HertzBatch::kCapacity and an `isa` this CPU runs (at most batch_gather_isa()).
void batch_gather8(HertzBatch& b, std::size_t s, const std::uint32_t* pair,
                   const std::uint32_t* owner, const std::uint32_t* partner,
                   const GrainShape* shape, const GrainMotion* motion, const Vec3* spring,
                   GatherIsa isa = batch_gather_isa());

// Splits the candidate pairs [kb, ke) into touching (|x_i - x_j| < r_i + r_j, tested exactly as
// norm2(d) < (r_i + r_j)^2) and apart, appending their indices in list order at touching + nt
// and apart + na (both advanced). touched[k] (0 or 1 per pair: touching at the last split) is
// updated, and the pairs that touched then and are apart now are appended at separated + ns.
// The three arrays need 8 entries of room beyond what is appended. The records of the partners
// `ahead` pairs later (clamped to k_last) and those pairs' springs are prefetched. Eight pairs
// at a time with `isa` AVX2 or AVX-512 (at most batch_gather_isa()), one by one with kScalar.
void split_candidates(GatherIsa isa, std::uint32_t kb, std::uint32_t ke, std::uint32_t ahead,
                      std::uint32_t k_last, const std::uint32_t* owner,
                      const std::uint32_t* partner, const GrainShape* shape,
                      const GrainMotion* motion, const Vec3* spring, std::uint8_t* touched,
                      std::uint32_t* touching, std::uint32_t& nt, std::uint32_t* apart,
                      std::uint32_t& na, std::uint32_t* separated, std::uint32_t& ns);

}  // namespace intrude
