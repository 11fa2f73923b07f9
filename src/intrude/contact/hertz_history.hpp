// The LIGGGHTS 3.8 `model hertz tangential history` contact law as a stateless kernel
// (Pravin et al. 2021 Eq. 1 and Appendix A; shared/reference/liggghts-hertz-history.md).
// Body j may be a wall or intruder: then effective_radius = R_i, effective_mass = m_i and its
// angular velocity is zero. The only state is the tangential spring, owned by the caller.
#pragma once

#include <cmath>

#include "intrude/core/material.hpp"
#include "intrude/core/vec3.hpp"

namespace intrude {

struct ContactGeometry {
  Vec3 normal;               // unit normal from j to i
  double overlap = 0.0;      // delta_n > 0, m
  double effective_radius;   // R*, m
  double effective_mass;     // m*, kg
  double lever_i;            // c_i = R_i - delta_n/2, m
  double lever_j;            // c_j = R_j - delta_n/2 (unused when omega_j = 0)
};

struct ContactKinematics {
  Vec3 relative_velocity;  // v_i - v_j at the centres, m/s
  Vec3 angular_velocity_i;
  Vec3 angular_velocity_j;
};

struct ContactForce {
  Vec3 force_i;           // force on i (on j it is the opposite), N
  Vec3 torque_i;          // N m
  Vec3 torque_j;          // N m
  double normal_force;    // signed F_n (positive = repulsive), N
};

// sqrt(5/6) * 2, the prefactor of gamma_n and gamma_t (Eqs. A2, A4).
inline constexpr double kDampingPrefactor = 1.8257418583505538;  // 2*sqrt(5/6)

inline ContactForce hertz_history(const PairParams& p, const ContactGeometry& g,
                                  const ContactKinematics& k, Vec3& tangential_spring,
                                  double dt) {
  const Vec3& n = g.normal;
  const double sqrt_rd = std::sqrt(g.effective_radius * g.overlap);
  const double kn = 4.0 / 3.0 * p.effective_youngs * sqrt_rd;       // Eq. A1
  const double sn = 2.0 * p.effective_youngs * sqrt_rd;              // Eq. A5
  const double st = 8.0 * p.effective_shear * sqrt_rd;               // Eq. A6, k_t = S_t (A3)
  const double gamma_n = -kDampingPrefactor * p.beta * std::sqrt(sn * g.effective_mass);  // A2
  const double gamma_t = -kDampingPrefactor * p.beta * std::sqrt(st * g.effective_mass);  // A4

  const double vn = dot(k.relative_velocity, n);  // negative while approaching
  const Vec3 vt = k.relative_velocity - vn * n;
  const double fn = kn * g.overlap - gamma_n * vn;

  // Velocity of the contact point of i relative to j, tangential part.
  const Vec3 wr = g.lever_i * k.angular_velocity_i + g.lever_j * k.angular_velocity_j;
  const Vec3 vtr = vt - cross(wr, n);

  // Total tangential spring: accumulate, project onto the current tangent plane (no rescale).
  tangential_spring += dt * vtr;
  tangential_spring -= dot(tangential_spring, n) * n;
  const double spring_len = norm(tangential_spring);
  Vec3 ft = -st * tangential_spring;
  const double ft_spring = st * spring_len;
  const double ft_coulomb = p.friction * std::fabs(fn);
  if (ft_spring > ft_coulomb) {
    // Sliding: cap |F_t| at mu |F_n| and shorten the spring to match (no damping added).
    if (spring_len != 0.0) {
      ft *= ft_coulomb / ft_spring;
      tangential_spring = (-1.0 / st) * ft;
    } else {
      ft = {};
    }
  } else {
    ft -= gamma_t * vtr;  // damping after the test: a sticking |F_t| may exceed mu |F_n|
  }

  ContactForce out;
  out.force_i = fn * n + ft;
  const Vec3 n_cross_ft = cross(n, ft);
  out.torque_i = -g.lever_i * n_cross_ft;
  out.torque_j = -g.lever_j * n_cross_ft;
  out.normal_force = fn;
  return out;
}

}  // namespace intrude
