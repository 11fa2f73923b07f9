// A rigid boundary body (wall or intruder): shape, material, pose and motion, and the force and
// torque the particles exert on it, summed from its contacts each step. The step sees a body
// only through surface_at() (contacts) and advance() (motion): a new shape or a triangle mesh
// plugs in behind these two without touching the step.
//
// Pose: the shape is stored as placed with the identity orientation; `orientation` turns it
// about `reference` (the shape and `reference` translate together). A query point x is taken
// back to the unturned placement, x' = reference + q*(x - reference), the shape's closest point
// found there, and its normal turned forward.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "intrude/boundary/motion.hpp"
#include "intrude/boundary/shapes.hpp"

namespace intrude {

struct SurfaceContact {
  double distance;  // signed distance of the query point from the surface (negative inside), m
  Vec3 normal;      // unit outward normal at the closest point
  Vec3 velocity;    // velocity of the closest surface point, m/s
};

struct Body {
  std::string name;
  Shape shape;
  std::uint32_t material = 0;
  Vec3 velocity;          // of the reference point, m/s
  Vec3 angular_velocity;  // rad/s, world frame
  Vec3 reference;         // the shape's position (plane point, rod centre); torques are about it, m
  Quat orientation;       // of the body about `reference`, from the shape as stored
  Motion motion;          // what sets velocity and angular_velocity (motion.hpp)
  Vec3 force;             // force of the particles on the body, N
  Vec3 torque;            // torque of the particles about `reference`, N m
  // Largest distance of a surface point from `reference`, m (what a turn moves the surface by;
  // set by World::add_body when 0).
  double extent = 0.0;
  double moved_since_build = 0.0;  // farthest any surface point moved since the last rebuild, m

  // What a grain's contact needs of the body at the grain's centre x: the signed distance and
  // outward normal of the closest surface point, and that point's velocity v + w x r.
  // Neither turned nor turning: every surface point moves with `velocity` (walls, the paper's
  // rods), and surface_at is the shape's closest point alone.
  bool translates_only() const { return orientation.is_identity() && angular_velocity == Vec3{}; }
  SurfaceContact surface_at(const Vec3& x) const {
    return contact_at(x, [&](const Vec3& y) { return closest_point(shape, y); });
  }
  // The same with a mesh's warm start `hint` (TriangleMesh::closest(x, hint)): the same result,
  // far cheaper for a mesh when the hint is the triangle of the grain's last query.
  SurfaceContact surface_at(const Vec3& x, std::uint32_t& hint) const {
    return contact_at(x, [&](const Vec3& y) { return closest_point(shape, y, hint); });
  }
  bool is_mesh() const { return std::holds_alternative<MeshShape>(shape); }
  // Moves the body over the time step [time, time + dt]: its motion sets the velocities for
  // the step, then the pose advances with them (a free body drifts with the velocities of its
  // first half kick).
  void advance(double dt, double time);
  // Checks the motion against the step (time step dt, skin: a prescribed body moves at most
  // half the skin per step, a servo's cap likewise) and sets what it starts from (a free
  // body's angular momentum from its angular velocity, once). Throws std::invalid_argument
  // naming the body, the value and the rule.
  void start(double dt, double skin);
  // The half kick of a free body with the force and torque of the last force pass:
  // v += h (F/m + g), L += h T, then w = R I^-1 R^T L (nothing for other kinds).
  void kick(double half_dt, const Vec3& gravity) {
    if (motion.kind == MotionKind::kFree) kick_free(half_dt, gravity);
  }

 private:
  void advance_table(double dt, double time);
  void advance_servo(double dt);
  void drift_free(double dt);
  void kick_free(double half_dt, const Vec3& gravity);
  Vec3 free_angular_velocity() const;
  // surface_at by the shape's query `closest` in the stored placement.
  template <class Closest>
  SurfaceContact contact_at(const Vec3& x, const Closest& closest) const {
    const SurfacePoint sp = orientation.is_identity() ? closest(x) : turned_closest(x, closest);
    if (angular_velocity == Vec3{}) return {sp.distance, sp.normal, velocity};
    const Vec3 r = x - sp.distance * sp.normal - reference;
    return {sp.distance, sp.normal, velocity + cross(angular_velocity, r)};
  }
  template <class Closest>
  SurfacePoint turned_closest(const Vec3& x, const Closest& closest) const {
    SurfacePoint sp = closest(reference + rotate_inverse(orientation, x - reference));
    sp.normal = rotate(orientation, sp.normal);
    return sp;
  }
};

// Particle-boundary candidate contacts, kept sorted by (particle, body), with their springs.
struct BoundaryList {
  std::vector<std::uint32_t> particle;
  std::vector<std::uint32_t> body;
  std::vector<Vec3> spring;
  // Per entry of a mesh body, the triangle closest at the last query (TriangleMesh::kNoHint
  // before the first): a cache that makes the next query cheaper and never changes its result.
  // Carried over at rebuilds like the springs; not in checkpoints (a restored list starts
  // without hints).
  std::vector<std::uint32_t> hint;
  std::size_t size() const { return particle.size(); }
  long find(std::uint32_t p, std::uint32_t b) const;
};

}  // namespace intrude
