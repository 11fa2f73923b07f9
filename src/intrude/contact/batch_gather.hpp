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

}  // namespace intrude
