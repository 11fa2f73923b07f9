// The contact law of contact/hertz_history.hpp against Pravin et al. Appendix A and the LIGGGHTS
// source (shared/reference/liggghts-hertz-history.md), one regime at a time: normal force and
// damping, e = 1, the spring's accumulation and projection, sticking with damping, the Coulomb
// cap (|F_t| = mu |F_n|, spring shortened, no damping), friction in the attractive phase, mu = 0,
// torques and the wall form (no lever or spin on body j). The expected values are computed here
// from the equations, so a change in the law is caught even though every caller runs it.
#include <gtest/gtest.h>

#include <cmath>

#include "intrude/contact/hertz_history.hpp"

namespace intrude {
namespace {

const Material kGrain{"grain", 1100.0, 5e6, 0.3};
const Material kSteel{"steel", 7800.0, 2e11, 0.28};

// The coefficients of Eqs. A1-A6 for a geometry.
struct Coefficients {
  double kn, kt, gamma_n, gamma_t;
};
Coefficients coefficients(const PairParams& p, const ContactGeometry& g) {
  const double root = std::sqrt(g.effective_radius * g.overlap);
  const double sn = 2.0 * p.effective_youngs * root;  // A5
  const double st = 8.0 * p.effective_shear * root;   // A6
  const double c = -2.0 * std::sqrt(5.0 / 6.0) * p.beta;
  return {4.0 / 3.0 * p.effective_youngs * root, st, c * std::sqrt(sn * g.effective_mass),
          c * std::sqrt(st * g.effective_mass)};
}

// A grain pair: radii 1 and 0.8 mm, overlap 10 um, normal along a tilted unit vector.
ContactGeometry pair_geometry() {
  const double ri = 1e-3, rj = 0.8e-3, overlap = 1e-5;
  const double mi = 1100.0 * 4.18879 * ri * ri * ri, mj = 1100.0 * 4.18879 * rj * rj * rj;
  ContactGeometry g;
  const Vec3 n{0.3, -0.4, 0.8};
  g.normal = (1.0 / norm(n)) * n;
  g.overlap = overlap;
  g.effective_radius = ri * rj / (ri + rj);
  g.effective_mass = mi * mj / (mi + mj);
  g.lever_i = ri - 0.5 * overlap;
  g.lever_j = rj - 0.5 * overlap;
  return g;
}

// Any vector orthogonal to n, of length `len`.
Vec3 tangent(const Vec3& n, const Vec3& towards, double len) {
  const Vec3 t = towards - dot(towards, n) * n;
  return (len / norm(t)) * t;
}

void expect_vec_near(const Vec3& got, const Vec3& want, double tol) {
  EXPECT_NEAR(got.x, want.x, tol) << "x";
  EXPECT_NEAR(got.y, want.y, tol) << "y";
  EXPECT_NEAR(got.z, want.z, tol) << "z";
}

TEST(ContactLaw, NormalForceIsHertzPlusViscousDamping) {
  const PairParams p = make_pair_params(kGrain, kGrain, 0.2, 0.5);
  const ContactGeometry g = pair_geometry();
  const Coefficients c = coefficients(p, g);
  for (double vn : {-1.0, -0.1, 0.0, 0.3}) {
    // Head on: the relative velocity along the normal, no spin, no spring.
    const ContactKinematics k{vn * g.normal, {}, {}};
    Vec3 spring;
    const ContactForce f = hertz_history(p, g, k, spring, 5e-6);
    const double fn = c.kn * g.overlap - c.gamma_n * vn;  // Eq. 1, A1, A2
    EXPECT_NEAR(f.normal_force, fn, 1e-14 * std::fabs(c.kn * g.overlap));
    expect_vec_near(f.force_i, fn * g.normal, 1e-14 * std::fabs(fn));
    // v_t is zero up to the rounding of v_r - v_n n.
    expect_vec_near(f.torque_i, {}, 1e-15 * g.lever_i * std::fabs(fn));
    expect_vec_near(spring, {}, 1e-20);
  }
  EXPECT_GT(c.gamma_n, 0.0);  // beta < 0 for e < 1: approach (vn < 0) is resisted
}

TEST(ContactLaw, ElasticContactIsUndamped) {
  const PairParams p = make_pair_params(kGrain, kSteel, 1.0, 0.5);
  const ContactGeometry g = pair_geometry();
  const Coefficients c = coefficients(p, g);
  const Vec3 vt = tangent(g.normal, {1, 0, 0}, 0.01);
  const ContactKinematics k{-0.7 * g.normal + vt, {}, {}};
  Vec3 spring;
  const double dt = 5e-6;
  const ContactForce f = hertz_history(p, g, k, spring, dt);
  EXPECT_EQ(f.normal_force, c.kn * g.overlap);  // beta = 0: no velocity dependence
  // Sticking without damping: F_t = -k_t xi with xi = vt dt.
  expect_vec_near(spring, dt * vt, 1e-13 * dt * norm(vt));
  expect_vec_near(f.force_i - f.normal_force * g.normal, -c.kt * spring,
                  1e-12 * c.kt * norm(spring));
}

TEST(ContactLaw, StickingSpringAccumulatesIsProjectedAndDamped) {
  const PairParams p = make_pair_params(kGrain, kGrain, 0.5, 0.9);
  const ContactGeometry g = pair_geometry();
  const Coefficients c = coefficients(p, g);
  const Vec3& n = g.normal;
  const ContactKinematics k{-0.05 * n + tangent(n, {0, 1, 0}, 0.02), {3, -1, 2}, {-2, 4, 1}};
  // An old spring with a component along the current normal (the normal has turned).
  const Vec3 old_spring = tangent(n, {1, 1, 0}, 2e-8) + 1e-9 * n;
  Vec3 spring = old_spring;
  const double dt = 5e-6;
  const ContactForce f = hertz_history(p, g, k, spring, dt);

  // Contact-point velocity (the levers enter with omega), accumulation, projection.
  const Vec3 vt = k.relative_velocity - dot(k.relative_velocity, n) * n;
  const Vec3 wr = g.lever_i * k.angular_velocity_i + g.lever_j * k.angular_velocity_j;
  const Vec3 vtr = vt - cross(wr, n);
  Vec3 xi = old_spring + dt * vtr;
  xi = xi - dot(xi, n) * n;
  ASSERT_LT(c.kt * norm(xi), p.friction * std::fabs(f.normal_force));  // the sticking regime
  expect_vec_near(spring, xi, 1e-20);
  EXPECT_NEAR(dot(spring, n), 0.0, 1e-22);
  const Vec3 ft = -c.kt * xi - c.gamma_t * vtr;
  expect_vec_near(f.force_i, f.normal_force * n + ft, 1e-13 * norm(ft));
  // Torques -c n x F_t on both sides.
  expect_vec_near(f.torque_i, -g.lever_i * cross(n, ft), 1e-13 * g.lever_i * norm(ft));
  expect_vec_near(f.torque_j, -g.lever_j * cross(n, ft), 1e-13 * g.lever_j * norm(ft));
}

TEST(ContactLaw, StickingDampingMayExceedTheCoulombLimit) {
  // The cap tests the spring force alone; the damping added afterwards may take |F_t| above
  // mu |F_n| without the spring being shortened.
  const PairParams p = make_pair_params(kGrain, kGrain, 0.2, 0.5);
  const ContactGeometry g = pair_geometry();
  const Coefficients c = coefficients(p, g);
  const Vec3 vt = tangent(g.normal, {0, 0, 1}, 2.0);  // fast tangential slip, no spring yet
  Vec3 spring;
  const ContactForce f = hertz_history(p, g, {vt, {}, {}}, spring, 1e-9);
  ASSERT_LT(c.kt * norm(spring), p.friction * f.normal_force);
  const Vec3 ft = f.force_i - f.normal_force * g.normal;
  EXPECT_GT(norm(ft), p.friction * f.normal_force);
  expect_vec_near(ft, -c.kt * spring - c.gamma_t * vt, 1e-13 * norm(ft));
  expect_vec_near(spring, 1e-9 * vt, 1e-24);
}

TEST(ContactLaw, SlidingCapsAtCoulombShortensTheSpringAndIsUndamped) {
  const PairParams p = make_pair_params(kGrain, kSteel, 0.2, 0.4);
  const ContactGeometry g = pair_geometry();
  const Coefficients c = coefficients(p, g);
  const Vec3& n = g.normal;
  // A long spring and a slip velocity at an angle to it: the capped force stays along -xi.
  const Vec3 old_spring = tangent(n, {1, 0, 0}, 1e-4);
  const ContactKinematics k{-0.2 * n + tangent(n, {0, 1, 0}, 0.5), {10, 0, -5}, {}};
  Vec3 spring = old_spring;
  const double dt = 5e-6;
  const ContactForce f = hertz_history(p, g, k, spring, dt);
  const Vec3 vt = k.relative_velocity - dot(k.relative_velocity, n) * n;
  const Vec3 vtr = vt - cross(g.lever_i * k.angular_velocity_i, n);
  Vec3 xi = old_spring + dt * vtr;
  xi = xi - dot(xi, n) * n;
  const double limit = p.friction * std::fabs(f.normal_force);
  ASSERT_GT(c.kt * norm(xi), limit);  // the sliding regime
  const Vec3 ft = f.force_i - f.normal_force * n;
  EXPECT_NEAR(norm(ft), limit, 1e-13 * limit);
  expect_vec_near(ft, (-limit / norm(xi)) * xi, 1e-13 * limit);
  expect_vec_near(spring, (-1.0 / c.kt) * ft, 1e-13 * norm(spring));
  EXPECT_NEAR(norm(spring), limit / c.kt, 1e-13 * norm(spring));
}

TEST(ContactLaw, FrictionActsInTheAttractivePhase) {
  // Separating fast with damping: F_n < 0, and the cap uses |F_n|.
  const PairParams p = make_pair_params(kGrain, kGrain, 0.2, 0.5);
  const ContactGeometry g = pair_geometry();
  const Coefficients c = coefficients(p, g);
  const Vec3 old_spring = tangent(g.normal, {0, 1, 0}, 1e-4);
  Vec3 spring = old_spring;
  const ContactForce f = hertz_history(p, g, {2.0 * g.normal, {}, {}}, spring, 0.0);
  ASSERT_LT(f.normal_force, 0.0);
  const double limit = p.friction * -f.normal_force;
  const Vec3 ft = f.force_i - f.normal_force * g.normal;
  EXPECT_NEAR(norm(ft), limit, 1e-13 * limit);
  // Still against the spring (dt = 0: the old spring, already tangential, is not advanced).
  expect_vec_near(ft, (-limit / norm(old_spring)) * old_spring, 1e-13 * limit);
  EXPECT_NEAR(norm(spring), limit / c.kt, 1e-13 * norm(spring));
}

TEST(ContactLaw, FrictionlessContactDropsTheSpring) {
  const PairParams p = make_pair_params(kGrain, kGrain, 0.2, 0.0);
  const ContactGeometry g = pair_geometry();
  Vec3 spring = tangent(g.normal, {1, 0, 0}, 1e-6);
  const ContactKinematics k{tangent(g.normal, {0, 1, 0}, 0.3), {}, {}};
  const ContactForce f = hertz_history(p, g, k, spring, 5e-6);
  expect_vec_near(f.force_i - f.normal_force * g.normal, {}, 1e-18);
  expect_vec_near(f.torque_i, {}, 0.0);
  expect_vec_near(spring, {}, 0.0);
}

TEST(ContactLaw, WallFormHasNoLeverOrSpinOnTheBody) {
  // Body j a wall: R* = R_i, m* = m_i, lever_j = 0, omega_j = 0. The contact point of the grain
  // moves at v_t - c_i omega_i x n; the torque on i is -c_i n x F_t and none goes to the body.
  const PairParams p = make_pair_params(kGrain, kSteel, 0.5, 0.5);
  ContactGeometry g = pair_geometry();
  const double ri = 1e-3;
  g.effective_radius = ri;
  g.effective_mass = 1100.0 * 4.18879 * ri * ri * ri;
  g.lever_i = ri - 0.5 * g.overlap;
  g.lever_j = 0.0;
  const Vec3& n = g.normal;
  const Vec3 w{0, 0, 50};  // rolling without slip would need v_t = c_i omega x n
  const Vec3 v_roll = cross(g.lever_i * w, n);
  Vec3 spring;
  const ContactForce f = hertz_history(p, g, {-0.01 * n + v_roll, w, {}}, spring, 5e-6);
  expect_vec_near(spring, {}, 1e-22);  // no slip at the contact point
  expect_vec_near(f.force_i, f.normal_force * n, 1e-15 * f.normal_force);
  expect_vec_near(f.torque_j, {}, 0.0);
}

}  // namespace
}  // namespace intrude
