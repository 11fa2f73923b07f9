// A grain on a moving surface feels the surface's velocity at the contact point, v + w x r: a
// sphere set down on a belt moving at V, or on a turntable whose surface moves at w rho, ends
// rolling without slipping at 2/7 of that speed (impulse and angular impulse of the friction:
// m v = J, I w = R J, with I = 2/5 m R^2 and v + w R = V).
#include <gtest/gtest.h>

#include <cmath>

#include "../support/scenes.hpp"
#include "intrude/sim/world.hpp"

namespace intrude {
namespace {

constexpr double kR = 1e-3;

// A grain resting on the top face of `surface`, pressed by gravity; returns its velocity after
// `time`.
Vec3 grain_velocity_on(Body surface, const Vec3& grain_at, double time) {
  World w = testing::two_material_world(2500.0, 5e6, 0.3, 0.3, 0.5);
  w.settings.gravity = {0.0, 0.0, -9.81};
  w.settings.timestep = 1e-6;
  surface.material = 1;
  w.particles.add(grain_at, {}, {}, kR, 2500.0, 0);
  w.bodies.push_back(surface);
  w.run(static_cast<std::uint64_t>(std::llround(time / w.settings.timestep)));
  return w.particles.velocity[0];
}

TEST(MovingSurface, GrainOnABeltRollsAtTwoSevenths) {
  Body belt;
  belt.shape = Prism{{0, 0, -0.005}, {0.1, 0.1, 0.005}};  // top face at z = 0
  belt.reference = {0, 0, -0.005};
  belt.velocity = {0.02, 0.0, 0.0};
  belt.motion.segments = {MotionSegment{}};  // keeps the velocity; the box does not sink
  belt.motion.segments[0].velocity = {0.02, 0.0, 0.0};
  const Vec3 v = grain_velocity_on(belt, {0, 0, kR - 1e-7}, 0.02);
  EXPECT_NEAR(v.x, 2.0 / 7.0 * 0.02, 0.01 * 2.0 / 7.0 * 0.02);
  EXPECT_NEAR(v.y, 0.0, 1e-9);
}

// The same on a turntable: a disc spinning about its own (vertical) axis moves under the
// grain at w x r, which the contact must see; the grain at radius rho ends at 2/7 w rho along
// the azimuth (it has moved by a few micrometres, so rho is the same to 1e-3).
TEST(MovingSurface, GrainOnATurntableRollsAtTwoSeventhsOfWRho) {
  Body disc;
  disc.shape = Cylinder{{0, 0, 0}, 0.05, 0.005};  // axis x: turned to z below
  disc.reference = {0, 0, 0};
  disc.orientation = from_axis_angle({0, 1, 0}, -0.5 * M_PI);  // x onto z: top face at z = 5 mm
  const double omega = 0.8, rho = 0.025;
  disc.angular_velocity = {0.0, 0.0, omega};
  disc.extent = std::hypot(0.05, 0.005);
  const Vec3 v = grain_velocity_on(disc, {rho, 0.0, 0.005 + kR - 1e-7}, 0.02);
  const double expect = 2.0 / 7.0 * omega * rho;  // along +y at (rho, 0)
  EXPECT_NEAR(v.y, expect, 0.01 * expect);
  EXPECT_NEAR(v.x, 0.0, 0.02 * expect);  // the centripetal part is second order
}

}  // namespace
}  // namespace intrude
