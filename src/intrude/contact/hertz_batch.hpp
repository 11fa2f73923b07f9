// The force law of hertz_history.hpp over a batch of contacts held as a structure of arrays, so
// that the compiler can run it in SIMD lanes. Each lane builds its contact's geometry and calls
// hertz_history, so the results are bit-identical to scalar calls (tested); the caller gathers
// the inputs and scatters the outputs.
#pragma once

#include <cstddef>
#include <cstdint>

namespace intrude {

struct alignas(64) HertzBatch {
  static constexpr std::size_t kCapacity = 128;
  using Lane = double[kCapacity];

  // Inputs per contact. d = x_i - x_j; rv = v_i - v_j; w_i, w_j angular velocities.
  alignas(64) Lane dx, dy, dz;
  alignas(64) Lane ri, rj, mi, mj;
  alignas(64) Lane rvx, rvy, rvz;
  alignas(64) Lane wix, wiy, wiz, wjx, wjy, wjz;
  alignas(64) Lane youngs, shear, beta, friction;  // PairParams of the pair
  // Tangential spring: read, advanced and written back in place.
  alignas(64) Lane sx, sy, sz;
  // Outputs: force on i, torque on i, torque on j.
  alignas(64) Lane fx, fy, fz, tix, tiy, tiz, tjx, tjy, tjz;
  // Bookkeeping for the caller (not touched by the kernel).
  std::uint32_t owner[kCapacity];
  std::uint32_t pair[kCapacity];
  std::uint32_t partner[kCapacity];
  std::size_t size = 0;
};

// Runs the kernel on lanes [0, batch.size). Every lane must be a touching contact
// (|d| < r_i + r_j); dt as for hertz_history.
void hertz_history_batch(HertzBatch& batch, double dt);

// Contacts of grains with walls and rods (bodies of infinite radius and mass that do not
// rotate), for the same kernel: the geometry comes from the body's closest point, so the lanes
// hold the normal and the distance instead of the separation vector, and there is no j side.
struct alignas(64) WallBatch {
  static constexpr std::size_t kCapacity = 128;
  using Lane = double[kCapacity];

  // Inputs per contact: unit outward normal of the body at the closest point, the grain's
  // radius, the signed distance of its centre from the surface (< radius), its mass,
  // rv = v_grain - v_body and the grain's angular velocity.
  alignas(64) Lane nx, ny, nz;
  alignas(64) Lane radius, distance, mass;
  alignas(64) Lane rvx, rvy, rvz;
  alignas(64) Lane wx, wy, wz;
  alignas(64) Lane youngs, shear, beta, friction;
  alignas(64) Lane sx, sy, sz;
  // Outputs: force and torque on the grain.
  alignas(64) Lane fx, fy, fz, tx, ty, tz;
  // Bookkeeping for the caller: the boundary list entry of each lane.
  std::uint32_t entry[kCapacity];
  std::size_t size = 0;
};

// Lanes [0, batch.size), each bit for bit what hertz_history gives for the geometry
// World::boundary_stage builds for a body (effective radius R_i, effective mass m_i, lever
// R_i - delta/2 on the grain, none on the body).
void hertz_wall_batch(WallBatch& batch, double dt);

}  // namespace intrude
