// A rigid boundary body (wall or intruder): shape, material, prescribed velocity, and the force
// and torque the particles exert on it, summed from its contacts each step. The step sees a body
// only through surface_at() (contacts) and advance() (motion): a new shape or a triangle mesh
// plugs in behind these two without touching the step.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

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
  Vec3 velocity;   // prescribed translation velocity, m/s
  Vec3 reference;  // the shape's position (plane point, rod centre); torques are about it, m
  Vec3 force;      // force of the particles on the body, N
  Vec3 torque;     // torque of the particles about `reference`, N m
  double moved_since_build = 0.0;  // distance travelled since the last neighbour rebuild, m

  // What a grain's contact needs of the body at the grain's centre x: the signed distance and
  // outward normal of the closest surface point, and that point's velocity.
  SurfaceContact surface_at(const Vec3& x) const {
    const SurfacePoint sp = closest_point(shape, x);
    return {sp.distance, sp.normal, velocity};  // translation only: every point moves alike
  }
  // Moves the body over one time step dt with its prescribed velocity.
  void advance(double dt) {
    if (velocity == Vec3{}) return;
    const Vec3 dx = dt * velocity;
    translate(shape, dx);
    reference += dx;
    moved_since_build += norm(dx);
  }
};

// Particle-boundary candidate contacts, kept sorted by (particle, body), with their springs.
struct BoundaryList {
  std::vector<std::uint32_t> particle;
  std::vector<std::uint32_t> body;
  std::vector<Vec3> spring;
  std::size_t size() const { return particle.size(); }
  long find(std::uint32_t p, std::uint32_t b) const;
};

}  // namespace intrude
