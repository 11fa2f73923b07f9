// Free rigid bodies, tabulated and force-controlled motion against what mechanics says: the
// momenta of body + grains conserved, the energy at e = 1, mu = 0 bounded, Euler's equations of
// a torque-free body, the exact free fall of velocity Verlet, constraints, table poses and
// velocities as tabulated, and a servo that settles at its target force.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "../support/bodies.hpp"

namespace intrude {
namespace {

using testing::body_kinetic_energy;
using testing::free_ball_in_cloud;
using testing::total_angular_momentum;
using testing::total_momentum;

std::string to_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Many collisions of a free ball and grains: with gravity and walls off nothing acts from
// outside, and velocity Verlet conserves both momenta to round-off (every contact adds equal and
// opposite forces, and torques about the same contact point, to both sides in the same pass;
// the drift leaves x × v and the body's L unchanged). Tolerance: 1e-11 of the initial
// momentum (and of M v times the cloud's size for the angular momentum), some 10^4 times the
// round-off of one contact, for 10^4 steps with tens of contacts each (seen: about 1e-14).
TEST(FreeBody, MomentumAndAngularMomentumOfBodyAndGrainsAreConserved) {
  World w = free_ball_in_cloud(4, 0.5, 0.5);
  w.setup();
  const Vec3 p0 = total_momentum(w), l0 = total_angular_momentum(w);
  const double p_scale = norm(p0), l_scale = p_scale * 0.01;
  const Vec3 ball_v0 = w.bodies[0].velocity;
  std::size_t max_contacts = 0;
  for (int s = 0; s < 10; ++s) {
    w.run(1000);
    std::size_t touching = 0;
    for (std::size_t e = 0; e < w.boundary_list().size(); ++e)
      touching += norm(w.boundary_forces()[e]) > 0.0;
    max_contacts = std::max(max_contacts, touching);
    const Vec3 p = total_momentum(w), l = total_angular_momentum(w);
    EXPECT_LT(norm(p - p0), 1e-11 * p_scale) << "after " << (s + 1) * 1000 << " steps";
    EXPECT_LT(norm(l - l0), 1e-11 * l_scale) << "after " << (s + 1) * 1000 << " steps";
  }
  RecordProperty("momentum_change", to_text(norm(total_momentum(w) - p0) / p_scale));
  RecordProperty("angular_momentum_change",
                 to_text(norm(total_angular_momentum(w) - l0) / l_scale));
  // The ball did hit grains: it slowed down and turned its spin.
  EXPECT_GT(max_contacts, 2u);
  EXPECT_LT(w.bodies[0].velocity.x, 0.9 * ball_v0.x);
}

// Total energy: kinetic of grains and body, plus the Hertz potential 8/15 Y* sqrt(R*) d^(5/2)
// of each overlap (grain pairs; grain and body with R* = the grain's radius, as the wall law).
double total_energy(const World& w) {
  const Particles& p = w.particles;
  double e = w.kinetic_energy();
  for (const Body& b : w.bodies) e += body_kinetic_energy(b);
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double d = p.radius[i] + p.radius[j] - norm(p.position[i] - p.position[j]);
      if (d > 0)
        e += 8.0 / 15.0 * w.materials.pair(0, 0).effective_youngs *
             std::sqrt(p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j])) * std::pow(d, 2.5);
    }
    for (const Body& b : w.bodies) {
      const double d = p.radius[i] - b.surface_at(p.position[i]).distance;
      if (d > 0)
        e += 8.0 / 15.0 * w.materials.pair(0, 1).effective_youngs * std::sqrt(p.radius[i]) *
             std::pow(d, 2.5);
    }
  }
  return e;
}

// e = 1, mu = 0: no dissipation, so the total energy only wobbles within the integrator's
// error during contacts (velocity Verlet: O(dt^2), about 50 steps per contact here) and does
// not drift. Bound: 1e-5 of the total at every sample (seen: 9e-7).
TEST(FreeBody, EnergyIsBoundedWhenElasticAndFrictionless) {
  World w = free_ball_in_cloud(4, 1.0, 0.0);
  w.setup();
  const double e0 = total_energy(w);
  const double ball_e0 = body_kinetic_energy(w.bodies[0]);
  double worst = 0.0;
  for (int s = 0; s < 100; ++s) {
    w.run(100);
    worst = std::max(worst, std::fabs(total_energy(w) / e0 - 1.0));
  }
  RecordProperty("worst_relative_energy_change", to_text(worst));
  EXPECT_LT(worst, 1e-5);
  // Energy did go from the ball to the grains.
  EXPECT_LT(body_kinetic_energy(w.bodies[0]), 0.9 * ball_e0);
}

World lone_body(const Body& b, double dt) {
  World w = testing::two_material_world(testing::kDensity, 5e6, 0.3, 0.5, 0.5);
  w.settings.timestep = dt;
  w.add_body(b);
  w.setup();
  return w;
}

Body free_box(const Vec3& half, const Quat& q, const Vec3& w) {
  Body b;
  b.name = "box";
  b.shape = Prism{{0.0, 0.0, 0.5}, half};
  b.reference = {0.0, 0.0, 0.5};
  b.orientation = q;
  b.angular_velocity = w;
  b.motion.kind = MotionKind::kFree;
  b.motion.free = free_body(mass_properties(b.shape, 1000.0));
  return b;
}

// A torque-free box with three different moments spun near its intermediate axis (it tumbles,
// the hardest case): L stays constant (the drift never changes it, to the bit) and the kinetic
// energy within 1e-6 (the splitting's energy error is bounded, O((w dt)^2) = 1e-6 at
// w dt = 1e-3; seen: 2e-8), over some 30 turns.
TEST(FreeBody, TorqueFreeAsymmetricBodyKeepsAngularMomentumAndEnergy) {
  Body b = free_box({0.01, 0.02, 0.03}, from_axis_angle({1, 2, 3}, 0.7), {0.3, 10.0, 0.2});
  World w = lone_body(b, 1e-4);
  const Vec3 l0 = w.bodies[0].motion.angular_momentum;
  const double e0 = body_kinetic_energy(w.bodies[0]);
  double worst = 0.0;
  Vec3 body_w_min{1e9, 1e9, 1e9};
  for (int s = 0; s < 200; ++s) {
    w.run(1000);
    const Body& now = w.bodies[0];
    EXPECT_EQ(now.motion.angular_momentum, l0);
    worst = std::max(worst, std::fabs(body_kinetic_energy(now) / e0 - 1.0));
    const Vec3 bw = rotate_inverse(now.orientation, now.angular_velocity);
    body_w_min.y = std::min(body_w_min.y, bw.y);
  }
  RecordProperty("worst_relative_energy_change", to_text(worst));
  EXPECT_LT(worst, 1e-6);
  // It tumbled: the spin about the intermediate axis reversed.
  EXPECT_LT(body_w_min.y, -5.0);
}

// A symmetric top (I1 = I2): in the body frame the angular velocity turns about the symmetry
// axis at Omega = (I3 - I1) / I1 * w3 (Euler's equations), here given as a tensor in a turned
// body frame so that the principal axes are found. After 2 s (w dt = 1e-3) the body-frame
// angular velocity matches the closed form to 1e-5 of |w| (the splitting's phase error,
// O(dt^2); seen: 2e-6).
TEST(FreeBody, SymmetricTopPrecessesAsEulersEquationsSay) {
  const double i1 = 2e-4, i3 = 5e-4;
  const Quat tilt = from_axis_angle({1, 1, 0}, 0.4);  // body frame -> principal frame turned
  Mat3 inertia{};
  {
    // I = R diag(i1, i1, i3) R^T with R of `tilt`.
    const Vec3 e[3] = {rotate(tilt, {1, 0, 0}), rotate(tilt, {0, 1, 0}), rotate(tilt, {0, 0, 1})};
    const double m[3] = {i1, i1, i3};
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 3; ++k) inertia[r][c] += m[k] * e[k][r] * e[k][c];
    inertia[0][1] = inertia[1][0], inertia[0][2] = inertia[2][0], inertia[1][2] = inertia[2][1];
  }
  const Vec3 w0_principal{2.0, 0.0, 10.0};
  Body b = free_box({0.01, 0.01, 0.01}, {}, rotate(tilt, w0_principal));
  b.motion.free.inertia = inertia;
  World w = lone_body(b, 1e-4);
  w.run(20000);
  const double t = w.time();
  const double omega = (i3 - i1) / i1 * w0_principal.z;
  const Vec3 expected{2.0 * std::cos(omega * t), 2.0 * std::sin(omega * t), 10.0};
  const Body& now = w.bodies[0];
  const Vec3 got = rotate_inverse(tilt, rotate_inverse(now.orientation, now.angular_velocity));
  RecordProperty("relative_error", to_text(norm(got - expected) / norm(w0_principal)));
  EXPECT_LT(norm(got - expected), 1e-5 * norm(w0_principal))
      << got.x << " " << got.y << " " << got.z << " vs " << expected.x << " " << expected.y;
}

// Velocity Verlet is exact for a constant force: z = z0 - g t^2 / 2, v = -g t, to round-off
// (1e-12 m and m/s over 2000 steps), also when the grains' kick is deferred (run()).
TEST(FreeBody, FallsUnderGravityAsZ0MinusHalfGTSquared) {
  Body b = free_box({0.01, 0.02, 0.03}, {}, {});
  World w = testing::two_material_world(testing::kDensity, 5e6, 0.3, 0.5, 0.5);
  w.settings.gravity = {0.0, 0.0, -9.81};
  w.settings.timestep = 1e-4;
  w.add_body(b);
  w.setup();
  const double z0 = w.bodies[0].reference.z;
  for (int s = 0; s < 20; ++s) {
    w.run(100);
    const double t = static_cast<double>(w.steps_done()) * w.settings.timestep;
    const Body& now = w.bodies[0];
    EXPECT_NEAR(now.reference.z, z0 - 0.5 * 9.81 * t * t, 1e-12);
    EXPECT_NEAR(now.velocity.z, -9.81 * t, 1e-12);
    EXPECT_EQ(now.reference.x, 0.0);
    EXPECT_TRUE(now.orientation.is_identity());
    // The shape moved with its reference.
    EXPECT_EQ(std::get<Prism>(now.shape).center, now.reference);
  }
}

// A body that may only slide along x (and turn), pulled by a tilted gravity and hit off-centre
// by a grain, moves along x alone (x = x0 + a t^2 / 2 before the hit); one with a fixed
// orientation, hit off-centre with friction, never turns though the grain exerts a torque.
TEST(FreeBody, ConstraintsHold) {
  World w = testing::two_material_world(testing::kDensity, 5e6, 0.3, 0.5, 0.5);
  w.settings.gravity = {3.0, 0.0, -9.81};
  w.settings.timestep = 2e-6;
  Body slider = free_box({0.005, 0.005, 0.005}, {}, {0.0, 0.0, 0.0});
  slider.name = "slider";
  slider.velocity = {0.0, 0.2, 0.1};  // the parts off the axis are dropped at the start
  slider.motion.free.translation_axis = {1.0, 0.0, 0.0};
  Body fixed = free_box({0.005, 0.005, 0.005}, {}, {0.0, 0.0, 0.0});
  fixed.name = "fixed";
  fixed.shape = Prism{{0.1, 0.0, 0.5}, {0.005, 0.005, 0.005}};
  fixed.reference = {0.1, 0.0, 0.5};
  fixed.angular_velocity = {1.0, 2.0, 3.0};  // dropped: fixed orientation
  fixed.motion.free.fixed_orientation = true;
  w.add_body(slider);
  w.add_body(fixed);
  // Grains aimed at the slider's and the fixed box's top faces, off the centre, sideways too.
  const double r = testing::kGrainRadius;
  w.particles.add({0.003, 0.002, 0.5 + 0.005 + r + 1e-4}, {0.1, 0.3, -1.0}, {}, r, 2500, 0);
  w.particles.add({0.103, 0.002, 0.5 + 0.005 + r + 1e-4}, {0.1, 0.3, -1.0}, {}, r, 2500, 0);
  w.setup();
  const Vec3 y0 = w.bodies[0].reference;
  EXPECT_EQ(w.bodies[0].velocity, (Vec3{0.0, 0.0, 0.0}));
  EXPECT_EQ(w.bodies[1].angular_velocity, (Vec3{}));
  w.run(20);  // before the grain arrives
  const double t = w.time();
  EXPECT_NEAR(w.bodies[0].reference.x, y0.x + 0.5 * 3.0 * t * t, 1e-12);
  double max_torque = 0.0;
  for (int s = 0; s < 2000; ++s) {
    w.step();
    max_torque = std::max(max_torque, norm(w.bodies[1].torque));
    EXPECT_TRUE(w.bodies[1].orientation.is_identity());
    EXPECT_EQ(w.bodies[0].reference.y, y0.y);
    EXPECT_EQ(w.bodies[0].reference.z, y0.z);
    EXPECT_EQ(w.bodies[0].velocity.y, 0.0);
    EXPECT_EQ(w.bodies[1].angular_velocity, (Vec3{}));
  }
  EXPECT_FALSE(w.bodies[0].orientation.is_identity());  // the slider may turn, and did
  EXPECT_GT(max_torque, 0.0);                 // the grain did hit the fixed box off-centre
  EXPECT_GT(w.particles.velocity[0].z, 0.0);  // and both grains bounced
  EXPECT_GT(w.particles.velocity[1].z, 0.0);
}

// A tabulated body is at the table's pose at every step's end, with the step's difference
// velocities; at rest before the first and after the last row.
TEST(TableMotion, PosesAndVelocitiesAsTabulated) {
  Body b;
  b.name = "foot";
  b.shape = Sphere{{0.0, 0.0, 0.1}, 0.01};
  b.reference = {0.0, 0.0, 0.1};
  b.motion.kind = MotionKind::kTable;
  MotionTable& t = b.motion.table;
  t.time = {0.01, 0.02, 0.04};
  t.position = {{0.0, 0.0, 0.1}, {0.01, 0.0, 0.1}, {0.01, 0.0, 0.08}};
  t.orientation = {{}, from_axis_angle({0, 0, 1}, 0.5), from_axis_angle({0, 0, 1}, 0.5)};
  World w = lone_body(b, 1e-4);
  for (int s = 1; s <= 500; ++s) {
    w.step();
    const Body& now = w.bodies[0];
    const double time = w.time();
    if (time <= 0.01) {
      EXPECT_EQ(now.reference, t.position[0]);
      EXPECT_EQ(now.velocity, (Vec3{}));
    } else if (time > 0.0101 && time < 0.02) {
      // Linear between rows 0 and 1: 1 m/s along x, turning at 50 rad/s about z.
      const double s01 = (time - 0.01) / 0.01;
      EXPECT_NEAR(now.reference.x, 0.01 * s01, 1e-15);
      EXPECT_NEAR(now.velocity.x, 1.0, 1e-9);
      EXPECT_NEAR(now.angular_velocity.z, 50.0, 1e-7);
      EXPECT_NEAR(norm(rotation_vector(now.orientation)), 0.5 * s01, 1e-12);
    } else if (time > 0.0201 && time < 0.04) {
      EXPECT_NEAR(now.velocity.z, -1.0, 1e-9);
      EXPECT_NEAR(norm(now.angular_velocity), 0.0, 1e-7);
    } else if (time > 0.0401) {
      EXPECT_EQ(now.reference, t.position[2]);
      EXPECT_EQ(now.velocity, (Vec3{}));
      EXPECT_EQ(now.orientation, t.orientation[2]);
    }
    EXPECT_EQ(std::get<Sphere>(now.shape).center, now.reference);
  }
}

// The servo presses the plate onto nine grains on a floor: it settles where the push equals the
// target. Tolerance: the mean push over the last 2 ms within 2 % of the target. With the
// contact stiffness k ~ 6e3 N/m of the nine grain columns the controller's time constant is
// F / (k v_max gain) ~ 1.6 ms, so after 20 ms the start's error has decayed by e^-10; what
// remains is the grains' damped oscillation (e = 0.5).
TEST(Servo, SettlesAtItsTargetForce) {
  for (const double ki : {0.0, 200.0}) {
    World w = testing::servo_plate_on_grains(0.5, 0.05, 1.0, ki);
    w.setup();
    w.run(10000);  // 20 ms
    double sum = 0.0, lowest = 1e9, highest = 0.0;
    const int n = 1000;
    for (int s = 0; s < n; ++s) {
      w.step();
      const double push = -dot(w.bodies[1].force, w.bodies[1].motion.servo.axis);
      sum += push;
      lowest = std::min(lowest, push);
      highest = std::max(highest, push);
    }
    const double mean = sum / n;
    RecordProperty(ki == 0.0 ? "mean_push_p" : "mean_push_pi", to_text(mean));
    EXPECT_NEAR(mean, 0.5, 0.01) << "ki " << ki << " push in [" << lowest << ", " << highest << "]";
    // The plate touched all nine grains, and rests on them (no drift).
    EXPECT_LT(std::fabs(w.bodies[1].velocity.z), 1e-3) << "ki " << ki;
  }
}

}  // namespace
}  // namespace intrude
