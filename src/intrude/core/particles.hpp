// Particle state as a structure of arrays: one std::vector per quantity, indexed by the
// particle's current slot. `id` is the stable identity (slots are permuted by spatial sorting).
#pragma once

#include <cstdint>
#include <vector>

#include "intrude/core/vec3.hpp"

namespace intrude {

// Moment of inertia factor of a solid sphere, I = 0.4 m R^2 (as LIGGGHTS nve/sphere).
inline constexpr double kSphereInertiaFactor = 0.4;

struct Particles {
  std::vector<Vec3> position;           // m
  std::vector<Vec3> velocity;           // m/s
  std::vector<Vec3> angular_velocity;   // rad/s
  std::vector<Vec3> force;              // N, total (contacts + gravity) of the last force pass
  std::vector<Vec3> torque;             // N m
  std::vector<double> radius;           // m
  std::vector<double> mass;             // kg
  std::vector<double> inv_mass;         // 1/kg
  std::vector<double> inv_inertia;      // 1/(kg m^2)
  std::vector<std::uint32_t> material;  // index into the MaterialTable
  std::vector<std::uint32_t> id;        // stable identity, 0..N-1 at creation

  std::size_t size() const { return position.size(); }

  // Appends a sphere at rest-free state; density in kg/m^3.
  void add(const Vec3& x, const Vec3& v, const Vec3& w, double r, double density,
           std::uint32_t mat);

  // Reorders every array so that new slot k holds old slot order[k].
  void permute(const std::vector<std::uint32_t>& order);
};

}  // namespace intrude
