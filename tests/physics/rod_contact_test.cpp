// Collisions with the rods' edges, corners, end caps and rims: a sphere sent head-on along the
// outward normal of each feature bounces straight back with the nominal restitution, and the
// impulse the rod receives is the opposite of the sphere's change of momentum.
#include <gtest/gtest.h>

#include <cmath>

#include "../support/scenes.hpp"

namespace intrude {
namespace {

struct Feature {
  const char* name;
  Shape shape;
  Vec3 surface_point;  // a point on the feature
  Vec3 normal;         // outward unit normal there
};

std::vector<Feature> features() {
  const Vec3 c{0.1, 0.1, 0.1};
  const double hw = 0.0025, hl = 0.025, s2 = std::sqrt(0.5), s3 = 1.0 / std::sqrt(3.0);
  const Prism prism{c, {hl, hw, hw}};
  const Cylinder cyl{c, hw, hl};
  return {
      {"prism bottom face", prism, c + Vec3{0.01, 0, -hw}, {0, 0, -1}},
      {"prism edge", prism, c + Vec3{0.005, hw, -hw}, {0, s2, -s2}},
      {"prism corner", prism, c + Vec3{hl, -hw, -hw}, {s3, -s3, -s3}},
      {"prism end face", prism, c + Vec3{-hl, 0.001, 0}, {-1, 0, 0}},
      {"cylinder mantle", cyl, c + Vec3{0.0, hw * s2, -hw * s2}, {0, s2, -s2}},
      {"cylinder end cap", cyl, c + Vec3{hl, 0.001, 0.0005}, {1, 0, 0}},
      {"cylinder rim", cyl, c + Vec3{-hl, 0, -hw}, {-s2, 0, -s2}},
  };
}

TEST(RodContact, HeadOnBounceOffEveryFeature) {
  const double r = 0.001, rho = 1100, v = 0.5, e = 0.5;
  for (const Feature& f : features()) {
    World w = testing::two_material_world(rho, 5e6, 0.3, e, 0.5);
    Body rod;
    rod.name = "rod0";
    rod.shape = f.shape;
    rod.material = 1;
    rod.reference = {0.1, 0.1, 0.1};
    w.bodies.push_back(rod);
    const Vec3 start = f.surface_point + (r + 1e-6) * f.normal;
    w.particles.add(start, -v * f.normal, {}, r, rho, 0);
    w.settings.timestep = 2e-7;
    w.setup();
    Vec3 impulse{};
    bool touched = false;
    for (int s = 0; s < 50000; ++s) {
      w.step();
      impulse += w.settings.timestep * w.bodies[0].force;
      const double gap = closest_point(f.shape, w.particles.position[0]).distance - r;
      touched |= gap < 0;
      if (touched && gap > 0) break;
    }
    ASSERT_TRUE(touched) << f.name;
    const Vec3 vel = w.particles.velocity[0];
    const double vn = dot(vel, f.normal);
    EXPECT_NEAR(vn / v, e, 0.01 * e) << f.name;                // restitution along the normal
    EXPECT_LT(norm(vel - vn * f.normal), 1e-9 * v) << f.name;  // no sideways deflection
    const Vec3 dp = w.particles.mass[0] * (vel - (-v * f.normal));
    EXPECT_LT(norm(impulse + dp), 2e-3 * norm(dp)) << f.name;  // momentum to the rod
  }
}

TEST(RodContact, ForceAndTorqueOnARodFromAGrainAtRest) {
  // A grain resting on top of a square rod, off its centre along x: the rod carries its weight
  // and the torque (r - c) x F about its centre.
  const double r = 0.001, rho = 1100, g = 9.81;
  World w = testing::two_material_world(rho, 5e6, 0.3, 0.2, 0.5);
  w.settings.gravity = {0, 0, -g};
  Body rod;
  rod.name = "rod0";
  const Vec3 c{0.0, 0.0, 0.0};
  rod.shape = Prism{c, {0.025, 0.0025, 0.0025}};
  rod.material = 1;
  rod.reference = c;
  w.bodies.push_back(rod);
  w.particles.add({0.01, 0.0, 0.0025 + r}, {}, {}, r, rho, 0);
  w.settings.timestep = 1e-6;
  w.setup();
  w.run(100000);  // 0.1 s: settled on the face
  const double weight = w.particles.mass[0] * g;
  EXPECT_NEAR(w.bodies[0].force.z / -weight, 1.0, 1e-4);
  EXPECT_NEAR(w.bodies[0].torque.y / (-0.01 * -weight), 1.0, 1e-3);  // (0.01,0,h) x (0,0,-W)
}

}  // namespace
}  // namespace intrude
