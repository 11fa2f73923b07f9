// The contact force law: LIGGGHTS 3.8 `model hertz tangential history` (Hertz normal force,
// Mindlin no-slip tangential spring with history, viscous damping, Coulomb cap), as Pravin et al.
// 2021 Eq. 1 and Appendix A write it and shared/reference/liggghts-hertz-history.md reads it from
// the LIGGGHTS source. It is written once, here, as a stateless kernel on plain structs in the
// style of LAMMPS GRANULAR: parameters of the material pair (PairParams), the contact's geometry
// and kinematics, and the one piece of state, the tangential spring, which the caller owns.
//
// Every caller runs this function: the scalar call sites (tests, micro-benchmarks) and, lane by
// lane, the SIMD batch kernels of hertz_batch.cpp that production uses. It is therefore
// branch-free (the Coulomb cap is a set of selects) and always inlined, so that the compiler can
// vectorise the lanes; the build has -ffp-contract=off, so every lane does the same rounded
// operations as a scalar call and gives the same bits (tests/unit/hertz_batch_test.cpp).
//
// Body j may be a wall or intruder: then effective_radius = R_i, effective_mass = m_i, its
// angular velocity is zero and lever_j does not enter.
#pragma once

#include <cmath>

#include "intrude/core/material.hpp"
#include "intrude/core/vec3.hpp"

namespace intrude {

struct ContactGeometry {
  Vec3 normal;              // unit normal from j to i
  double overlap = 0.0;     // delta_n > 0, m
  double effective_radius;  // R*, m (Eq. A10)
  double effective_mass;    // m*, kg (Eq. A11)
  double lever_i;           // c_i = R_i - delta_n/2, m
  double lever_j;           // c_j = R_j - delta_n/2 (unused when omega_j = 0)
};

struct ContactKinematics {
  Vec3 relative_velocity;  // v_i - v_j at the centres, m/s
  Vec3 angular_velocity_i;
  Vec3 angular_velocity_j;
};

struct ContactForce {
  Vec3 force_i;         // force on i (on j it is the opposite), N
  Vec3 torque_i;        // N m
  Vec3 torque_j;        // N m
  double normal_force;  // signed F_n (positive = repulsive), N
};

// sqrt(5/6) * 2, the prefactor of gamma_n and gamma_t (Eqs. A2, A4).
inline constexpr double kDampingPrefactor = 1.8257418583505538;  // 2*sqrt(5/6)

// Force and torques of one touching contact (overlap > 0); advances the spring by dt (dt = 0
// only projects it). Never branches on the data.
[[gnu::always_inline]] inline ContactForce hertz_history(const PairParams& p,
                                                         const ContactGeometry& g,
                                                         const ContactKinematics& k,
                                                         Vec3& tangential_spring, double dt) {
  const Vec3& n = g.normal;

  // Stiffness and damping coefficients.
  const double sqrt_rd = std::sqrt(g.effective_radius * g.overlap);
  const double kn = 4.0 / 3.0 * p.effective_youngs * sqrt_rd;  // Eq. A1
  const double sn = 2.0 * p.effective_youngs * sqrt_rd;        // Eq. A5
  const double st = 8.0 * p.effective_shear * sqrt_rd;         // Eq. A6, k_t = S_t (A3)
  const double gamma_n = -kDampingPrefactor * p.beta * std::sqrt(sn * g.effective_mass);  // A2
  const double gamma_t = -kDampingPrefactor * p.beta * std::sqrt(st * g.effective_mass);  // A4

  // Normal force, Eq. 1: F_n = k_n delta_n - gamma_n v_n (may turn attractive; not limited).
  const double vn = dot(k.relative_velocity, n);  // negative while approaching
  const Vec3 vt = k.relative_velocity - vn * n;
  const double fn = kn * g.overlap - gamma_n * vn;

  // Velocity of the contact point of i relative to j, tangential part.
  const Vec3 wr = g.lever_i * k.angular_velocity_i + g.lever_j * k.angular_velocity_j;
  const Vec3 vtr = vt - cross(wr, n);

  // Total tangential spring: accumulate, project onto the current tangent plane (no rescale);
  // spring force F_t = -k_t xi (Eq. 1 with delta_t = -xi).
  tangential_spring += dt * vtr;
  tangential_spring -= dot(tangential_spring, n) * n;
  const double spring_len = norm(tangential_spring);
  const Vec3 ft_elastic = -st * tangential_spring;
  const double ft_spring = st * spring_len;
  const double ft_coulomb = p.friction * std::fabs(fn);

  // Coulomb cap. Sliding (k_t |xi| > mu |F_n|): |F_t| = mu |F_n| and the spring shortened to
  // match, no damping (with a zero spring, F_t = 0). Sticking: the tangential damping is added
  // after the test, so a sticking |F_t| may exceed mu |F_n|. Both sides are computed and the
  // result selected per component (blends in SIMD lanes; GCC 12 vectorises these nested
  // conditionals, not a select function called on whole vectors); the divisors of the side not
  // taken are replaced by 1, so that no lane divides by zero.
  const bool slide = ft_spring > ft_coulomb;
  const bool has_spring = spring_len != 0.0;
  const double scale = ft_coulomb / (slide ? ft_spring : 1.0);
  const double inv_minus_st = -1.0 / (slide ? st : 1.0);
  const Vec3 ft_capped = ft_elastic * scale;
  const Vec3 ft_sticking = ft_elastic - gamma_t * vtr;
  const Vec3 ft = {slide ? (has_spring ? ft_capped.x : 0.0) : ft_sticking.x,
                   slide ? (has_spring ? ft_capped.y : 0.0) : ft_sticking.y,
                   slide ? (has_spring ? ft_capped.z : 0.0) : ft_sticking.z};
  const bool rescale = slide && has_spring;
  const Vec3 spring_capped = inv_minus_st * ft;
  tangential_spring = {rescale ? spring_capped.x : tangential_spring.x,
                       rescale ? spring_capped.y : tangential_spring.y,
                       rescale ? spring_capped.z : tangential_spring.z};

  ContactForce out;
  out.force_i = fn * n + ft;
  const Vec3 n_cross_ft = cross(n, ft);
  out.torque_i = -g.lever_i * n_cross_ft;
  out.torque_j = -g.lever_j * n_cross_ft;
  out.normal_force = fn;
  return out;
}

}  // namespace intrude
