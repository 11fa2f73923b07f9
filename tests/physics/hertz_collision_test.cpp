// Single collisions against theory: Hertz impact duration, peak overlap and peak force at e = 1;
// restitution for e = 0.2 and 0.9; a sphere sliding on a plane until it rolls at 5/7 v0.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "../support/scenes.hpp"

namespace intrude {
namespace {

using testing::add_plane;
using testing::two_material_world;

// Hertz theory for an elastic sphere-wall impact at speed v (effective mass m, radius R).
struct HertzImpact {
  double max_overlap, peak_force, duration;
};
HertzImpact hertz_theory(double m, double radius, double y_eff, double v) {
  HertzImpact h;
  h.max_overlap = std::pow(15.0 * m * v * v / (16.0 * y_eff * std::sqrt(radius)), 0.4);
  h.peak_force = 4.0 / 3.0 * y_eff * std::sqrt(radius) * std::pow(h.max_overlap, 1.5);
  // t_c = 2 (delta_max / v) * int_0^1 (1 - x^(5/2))^(-1/2) dx = (4/5) B(2/5, 1/2) delta_max / v
  const double beta_fn = std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
  h.duration = 0.8 * beta_fn * h.max_overlap / v;
  return h;
}

struct Measured {
  double max_overlap = 0, peak_force = 0, duration = 0, rebound_velocity = 0;
};

// Sphere of radius r falling (no gravity) onto the plane z = 0 at speed v.
Measured wall_impact(double restitution, double v, double dt_fraction = 1e-3) {
  const double r = 1e-3, rho = 1100, E = 5e6, nu = 0.3;
  World w = two_material_world(rho, E, nu, restitution, 0.0);
  add_plane(w, {0, 0, 0}, {0, 0, 1});
  w.particles.add({0, 0, r + 1e-7}, {0, 0, -v}, {}, r, rho, 0);
  const double m = w.particles.mass[0];
  const double y_eff = w.materials.pair(0, 1).effective_youngs;
  const HertzImpact h = hertz_theory(m, r, y_eff, v);
  w.settings.timestep = h.duration * dt_fraction;
  w.setup();
  Measured out;
  int contact_steps = 0;
  for (int s = 0; s < 4.0 / dt_fraction; ++s) {
    w.step();
    const double overlap = r - w.particles.position[0].z;
    if (overlap > 0) {
      ++contact_steps;
      out.max_overlap = std::max(out.max_overlap, overlap);
      out.peak_force = std::max(out.peak_force, w.particles.force[0].z);
    } else if (contact_steps > 0) {
      break;
    }
  }
  out.duration = contact_steps * w.settings.timestep;
  out.rebound_velocity = w.particles.velocity[0].z;
  return out;
}

TEST(HertzImpact, ElasticWallImpactMatchesHertzTheory) {
  const double v = 0.5;
  const double r = 1e-3, rho = 1100;
  const double m = rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double y_eff = 1.0 / (2.0 * (1 - 0.09) / 5e6);
  const HertzImpact h = hertz_theory(m, r, y_eff, v);
  const Measured got = wall_impact(1.0, v);
  // dt = t_c / 1000: the discretisation error is far below these 0.5 % tolerances.
  EXPECT_NEAR(got.max_overlap / h.max_overlap, 1.0, 5e-3);
  EXPECT_NEAR(got.peak_force / h.peak_force, 1.0, 5e-3);
  EXPECT_NEAR(got.duration / h.duration, 1.0, 5e-3);
  EXPECT_NEAR(got.rebound_velocity / v, 1.0, 1e-4);  // elastic: speed restored
}

TEST(HertzImpact, ContactDurationScalesAsVelocityToMinusOneFifth) {
  const Measured slow = wall_impact(1.0, 0.1), fast = wall_impact(1.0, 3.2);
  EXPECT_NEAR(slow.duration / fast.duration, std::pow(32.0, 0.2), 0.01 * std::pow(32.0, 0.2));
}

// The LIGGGHTS damping, gamma ~ beta sqrt(m* S_n) with S_n ~ sqrt(delta), gives a restitution
// independent of impact speed and equal to the nominal e (the tolerance is 1 % of e: what the
// time discretisation at dt = t_c/1000 and the attractive tail before separation leave).
class Restitution : public ::testing::TestWithParam<double> {};

TEST_P(Restitution, ParticleParticleHeadOnMatchesE) {
  const double e = GetParam();
  const double r = 1e-3, rho = 1100, v = 0.5;
  World w = two_material_world(rho, 5e6, 0.3, e, 0.5);
  w.particles.add({-r - 1e-7, 0, 0}, {v, 0, 0}, {}, r, rho, 0);
  w.particles.add({r + 1e-7, 0, 0}, {-v, 0, 0}, {}, r, rho, 0);
  w.settings.timestep = 2e-7;  // the elastic contact lasts ~5e-4 s: ~2500 steps
  w.setup();
  auto gap = [&] { return norm(w.particles.position[1] - w.particles.position[0]) - 2 * r; };
  while (gap() > 0 && w.steps_done() < 200000) w.step();   // approach
  while (gap() <= 0 && w.steps_done() < 200000) w.step();  // contact until separation
  const double separation_speed = w.particles.velocity[1].x - w.particles.velocity[0].x;
  EXPECT_GT(norm(w.particles.position[1] - w.particles.position[0]), 2 * r);
  EXPECT_NEAR(separation_speed / (2 * v), e, 0.01 * e);
  // Momentum is conserved exactly by construction (equal and opposite pair forces).
  EXPECT_NEAR(w.particles.velocity[0].x + w.particles.velocity[1].x, 0.0, 1e-12);
}

TEST_P(Restitution, WallImpactMatchesEAtTwoSpeeds) {
  const double e = GetParam();
  for (double v : {0.2, 2.0}) {
    const Measured got = wall_impact(e, v);
    EXPECT_NEAR(got.rebound_velocity / v, e, 0.01 * e) << "v = " << v;
  }
}

INSTANTIATE_TEST_SUITE_P(PaperAndNearlyElastic, Restitution, ::testing::Values(0.2, 0.9));

// A sphere launched sliding without spin on a plane under gravity: friction decelerates it at
// mu g and spins it up until v = omega R, after which it rolls at 5/7 of its initial speed.
TEST(SlidingFriction, SlidesAtMuGThenRollsAtFiveSevenths) {
  const double r = 5e-3, rho = 2500, mu = 0.4, v0 = 0.5, g = 9.81;
  World w = two_material_world(rho, 1e8, 0.3, 0.5, mu);
  w.settings.gravity = {0, 0, -g};
  add_plane(w, {0, 0, 0}, {0, 0, 1});
  const double m = rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double y_eff = w.materials.pair(0, 1).effective_youngs;
  // Start at the static overlap so the normal force is m g from the first step.
  const double static_overlap = std::pow(m * g / (4.0 / 3.0 * y_eff * std::sqrt(r)), 2.0 / 3.0);
  w.particles.add({0, 0, r - static_overlap}, {v0, 0, 0}, {}, r, rho, 0);
  w.settings.timestep = 1e-6;  // 1/140 of the Rayleigh time
  w.setup();
  const double t_roll = 2.0 * v0 / (7.0 * mu * g);  // theory: v0 - mu g t = 5/7 v0
  const double t_mid = 0.5 * t_roll;
  while (w.time() < t_mid) w.step();
  const double v_mid = w.particles.velocity[0].x;
  EXPECT_NEAR(v_mid, v0 - mu * g * w.time(), 2e-3 * v0);
  while (w.time() < 1.5 * t_roll) w.step();
  EXPECT_NEAR(w.particles.velocity[0].x / v0, 5.0 / 7.0, 2e-3);
  // Rolling without slipping: contact-point velocity v - omega R ~ 0 (omega about +y).
  EXPECT_NEAR(w.particles.velocity[0].x - w.particles.angular_velocity[0].y * r, 0.0, 1e-3 * v0);
}

}  // namespace
}  // namespace intrude
