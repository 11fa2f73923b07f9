// Stage 5 of the step: grain-wall and grain-intruder contacts, one per boundary candidate.
// Each body is seen only through Body::surface_at (distance, normal and velocity of the closest
// surface point); the touching candidates go through the same force law as the pairs, in SIMD
// batches. The body's force and torque are summed in list order (thread-count independent).
#include <omp.h>

#include <algorithm>

#include "intrude/sim/stage_clock.hpp"
#include "intrude/sim/world.hpp"

namespace intrude {

void World::boundary_stage(double spring_dt) {
  const auto t0 = Clock::now();
  const double dt = spring_dt;
  const auto& x = particles.position;
  const int max_threads = omp_get_max_threads();
  const std::size_t ne = boundary_.size();
  // A list restored from a checkpoint comes without hints.
  if (boundary_.hint.size() != ne) boundary_.hint.assign(ne, TriangleMesh::kNoHint);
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
  // Per body, once per pass: whether its contacts need more than the shape's closest point.
  translates_only_.resize(bodies.size());
  for (std::size_t b = 0; b < bodies.size(); ++b) translates_only_[b] = bodies[b].translates_only();
  const std::uint8_t* const translates_only = translates_only_.data();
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
      // A mesh starts its search from the grain's last triangle; a body that only translates
      // needs the shape's closest point alone.
      const Vec3 xg{gs.x, gs.y, gs.z};
      SurfaceContact sp;
      if (body.is_mesh()) {
        sp = body.surface_at(xg, boundary_.hint[e]);
      } else if (translates_only[boundary_.body[e]]) {
        const SurfacePoint c = closest_point(body.shape, xg);
        sp = {c.distance, c.normal, body.velocity};
      } else {
        sp = body.surface_at(xg);
      }
      if (gs.r - sp.distance <= 0.0) {
        boundary_.spring[e] = {};
        boundary_force_[e] = boundary_torque_[e] = boundary_body_torque_[e] = {};
        continue;
      }
      const std::size_t q = batch.size++;
      batch.nx[q] = sp.normal.x, batch.ny[q] = sp.normal.y, batch.nz[q] = sp.normal.z;
      batch.radius[q] = gs.r, batch.distance[q] = sp.distance, batch.mass[q] = gm.mass;
      const Vec3 rv = gm.velocity - sp.velocity;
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
}

}  // namespace intrude
