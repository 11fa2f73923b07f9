// Filling a HertzBatch from the packed partner records: eight touching pairs at a time, by
// loading whole records as vectors and transposing them in registers (AVX-512), instead of one
// scalar load and store per lane value. Only data movement and the subtractions of the scalar
// gather (d = x_i - x_j, rv = v_i - v_j, lane by lane): the lanes are bit-identical to it.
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

// True when this CPU runs gather8 (AVX-512 F and VL), checked once.
bool batch_gather8_available();

// Lanes [s, s + 8) of `b` from the pairs pair[0..8) (owners owner[pair[q]], partners
// partner[pair[q]]): geometry, velocities, masses, springs and the bookkeeping indices. The
// material lanes are left alone (the caller fills them once for a single material). Requires
// s + 8 <= HertzBatch::kCapacity and batch_gather8_available().
void batch_gather8(HertzBatch& b, std::size_t s, const std::uint32_t* pair,
                   const std::uint32_t* owner, const std::uint32_t* partner,
                   const GrainShape* shape, const GrainMotion* motion, const Vec3* spring);

// Splits the candidate pairs [kb, ke) into touching (|x_i - x_j| < r_i + r_j, tested exactly as
// norm2(d) < (r_i + r_j)^2) and apart, appending their indices in list order at touching + nt
// and apart + na (both advanced). Both arrays need 8 entries of room beyond what is appended.
// The records of the partners `ahead` pairs later (clamped to k_last) and those pairs' springs
// are prefetched. Eight pairs at a time with AVX-512 when `vector` and batch_gather8_available().
void split_candidates(bool vector, std::uint32_t kb, std::uint32_t ke, std::uint32_t ahead,
                      std::uint32_t k_last,
                      const std::uint32_t* owner, const std::uint32_t* partner,
                      const GrainShape* shape, const GrainMotion* motion, const Vec3* spring,
                      std::uint32_t* touching, std::uint32_t& nt, std::uint32_t* apart,
                      std::uint32_t& na);

}  // namespace intrude
