// Small scene builders shared by the tests: single collisions and particle gases.
#pragma once

#include "intrude/sim/world.hpp"

namespace intrude::testing {

inline World two_material_world(double density, double youngs, double poisson, double restitution,
                                double friction) {
  World w;
  w.materials.add({"grain", density, youngs, poisson});
  w.materials.add({"wall", density, youngs, poisson});
  w.materials.set_interaction(0, 0, restitution, friction);
  w.materials.set_interaction(0, 1, restitution, friction);
  w.materials.set_interaction(1, 1, restitution, friction);
  w.settings.gravity = {0, 0, 0};
  return w;
}

inline void add_plane(World& w, Vec3 point, Vec3 normal) {
  Body b;
  b.shape = Plane{point, normal};
  b.material = 1;
  b.reference = point;
  w.bodies.push_back(b);
}

}  // namespace intrude::testing
