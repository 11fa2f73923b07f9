// Scenes with moving bodies shared by the motion tests: a free sphere fired into a loose cloud
// of grains, a plate pressed by a servo onto a layer of grains on a floor, and the totals the
// conservation tests compare.
#pragma once

#include <cmath>

#include "scenes.hpp"

namespace intrude::testing {

inline constexpr double kGrainRadius = 1e-3;  // m
inline constexpr double kDensity = 2500.0;    // kg/m^3

// A free sphere of radius 5 mm, fired at 1 m/s along x (and spinning) into a cloud of
// n^3 grains on a lattice of 3 mm with small pseudo-random velocities around the origin.
inline World free_ball_in_cloud(int n, double restitution, double friction) {
  World w = two_material_world(kDensity, 5e6, 0.3, restitution, friction);
  w.settings.timestep = 2e-6;
  const double a = 3e-3, half = 0.5 * (n - 1) * a;
  int k = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int l = 0; l < n; ++l, ++k) {
        const Vec3 x{i * a - half, j * a - half, l * a - half};
        const Vec3 v{0.05 * std::sin(1.3 * k), 0.05 * std::cos(2.1 * k), 0.05 * std::sin(0.7 * k)};
        w.particles.add(x, v, {0.0, 0.0, 10.0 * std::cos(k)}, kGrainRadius, kDensity, 0);
      }
  Body ball;
  ball.name = "ball";
  const Vec3 c{-half - 8e-3, 0.4e-3, 0.7e-3};  // a little off the lattice rows
  ball.shape = Sphere{c, 5e-3};
  ball.material = 1;
  ball.reference = c;
  ball.velocity = {1.0, 0.0, 0.0};
  ball.angular_velocity = {0.0, 30.0, 5.0};
  ball.motion.kind = MotionKind::kFree;
  ball.motion.free = free_body(mass_properties(ball.shape, kDensity));
  w.add_body(ball);
  return w;
}

// Total linear momentum of grains and free bodies.
inline Vec3 total_momentum(const World& w) {
  Vec3 p{};
  for (std::size_t i = 0; i < w.particles.size(); ++i)
    p += w.particles.mass[i] * w.particles.velocity[i];
  for (const Body& b : w.bodies)
    if (b.motion.kind == MotionKind::kFree) p += b.motion.free.mass * b.velocity;
  return p;
}

// Total angular momentum about the origin: grains m x × v + I w, bodies M x_c × v + L.
inline Vec3 total_angular_momentum(const World& w) {
  const Particles& p = w.particles;
  Vec3 l{};
  for (std::size_t i = 0; i < p.size(); ++i)
    l += p.mass[i] * cross(p.position[i], p.velocity[i]) +
         (1.0 / p.inv_inertia[i]) * p.angular_velocity[i];
  for (const Body& b : w.bodies)
    if (b.motion.kind == MotionKind::kFree)
      l += b.motion.free.mass * cross(b.reference, b.velocity) + b.motion.angular_momentum;
  return l;
}

// Kinetic energy of a free body: translation + rotation (1/2 L . w).
inline double body_kinetic_energy(const Body& b) {
  return 0.5 * b.motion.free.mass * norm2(b.velocity) +
         0.5 * dot(b.motion.angular_momentum, b.angular_velocity);
}

// A 3 x 3 layer of grains on a floor at z = 0 (apart from each other: each is a column between
// the floor and the plate), and a plate above them pressed down by a servo to target_force.
inline World servo_plate_on_grains(double target_force, double max_speed, double gain,
                                   double integral_gain) {
  World w = two_material_world(kDensity, 5e6, 0.3, 0.5, 0.3);
  w.settings.gravity = {0.0, 0.0, -9.81};
  w.settings.timestep = 2e-6;
  add_plane(w, {0, 0, 0}, {0, 0, 1});
  const double r = kGrainRadius;
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      w.particles.add({3 * r * i, 3 * r * j, r}, {}, {}, r, kDensity, 0);
  Body plate;
  plate.name = "plate";
  const Vec3 c{0.0, 0.0, 2 * r + 0.05e-3 + 0.5e-3};  // 0.05 mm above the grains, 1 mm thick
  plate.shape = Prism{c, {6e-3, 6e-3, 0.5e-3}};
  plate.material = 1;
  plate.reference = c;
  plate.motion.kind = MotionKind::kServo;
  plate.motion.servo = {{0.0, 0.0, -1.0}, target_force, max_speed, gain, integral_gain};
  w.add_body(plate);
  return w;
}

}  // namespace intrude::testing
