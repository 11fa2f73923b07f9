// A rigid boundary body (wall or intruder): shape, material, prescribed velocity, and the force
// and torque the particles exert on it, summed from its contacts each step.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "intrude/boundary/shapes.hpp"

namespace intrude {

struct Body {
  std::string name;
  Shape shape;
  std::uint32_t material = 0;
  Vec3 velocity;       // prescribed translation velocity, m/s
  Vec3 reference;      // the shape's position (plane point, rod centre); torques are about it, m
  Vec3 force;          // force of the particles on the body, N
  Vec3 torque;         // torque of the particles about `reference`, N m
  double moved_since_build = 0.0;  // distance travelled since the last neighbour rebuild, m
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
