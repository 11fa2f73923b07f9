// A guard of the SIMD lanes: the batch kernels run the force law of hertz_history.hpp lane by
// lane, and each lane must give, bit for bit, what a scalar call of hertz_history gives for the
// geometry World builds (the lanes' own geometry from the separation, radii and masses; the wall
// lanes' from the normal and distance; the loads and stores; a vectorised clone that rounds as a
// scalar call does). Random contacts cover sticking, sliding (spring rescaled), a zero spring,
// e = 1 (no damping) and mixed materials; a full batch and batches whose size is not a multiple
// of the SIMD width. The law itself is tested against Appendix A in physics/contact_law_test.
#include "intrude/contact/hertz_batch.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <random>
#include <vector>

#include "intrude/contact/hertz_history.hpp"

namespace intrude {
namespace {

struct Case {
  PairParams params;
  ContactGeometry geometry;
  ContactKinematics kinematics;
  Vec3 spring;
  Vec3 d;  // x_i - x_j
  double ri, rj, mi, mj;
};

bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

// Lane q of three lane arrays equals v bit for bit.
void expect_lane_bits(const double* x, const double* y, const double* z, std::size_t q,
                      const Vec3& v) {
  EXPECT_TRUE(same_bits(x[q], v.x)) << x[q] << " vs " << v.x;
  EXPECT_TRUE(same_bits(y[q], v.y)) << y[q] << " vs " << v.y;
  EXPECT_TRUE(same_bits(z[q], v.z)) << z[q] << " vs " << v.z;
}

// Which side of the Coulomb cap the scalar call's result is on.
void count_regime(const ContactForce& f, const Vec3& normal, double friction, int& sliding,
                  int& sticking) {
  const double ft_len = norm(f.force_i - f.normal_force * normal);
  (ft_len >= friction * std::fabs(f.normal_force) * (1 - 1e-12) ? sliding : sticking)++;
}

Vec3 random_vec(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return {u(rng), u(rng), u(rng)};
}

std::vector<Case> random_cases(std::size_t count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Material grain{"grain", 1100.0, 5e6, 0.3}, steel{"steel", 7800.0, 2e11, 0.28};
  std::vector<Case> cases;
  for (std::size_t c = 0; c < count; ++c) {
    Case k;
    const double restitution = (c % 5 == 0) ? 1.0 : 0.2 + 0.7 * u(rng);
    const double friction = (c % 7 == 0) ? 0.0 : 0.1 + 0.9 * u(rng);
    k.params = make_pair_params(grain, c % 3 == 0 ? steel : grain, restitution, friction);
    k.ri = 1e-3 * (0.5 + u(rng));
    k.rj = 1e-3 * (0.5 + u(rng));
    k.mi = 1100.0 * 4.18879 * k.ri * k.ri * k.ri;
    k.mj = 1100.0 * 4.18879 * k.rj * k.rj * k.rj;
    // Overlaps from 1e-6 to 5 % of the radius sum.
    const double rsum = k.ri + k.rj;
    const double dist = rsum * (1.0 - 0.05 * std::pow(u(rng), 3.0) - 1e-9);
    Vec3 dir = random_vec(rng, 1.0);
    dir = (1.0 / norm(dir)) * dir;
    k.d = dist * dir;
    k.kinematics = {random_vec(rng, 1.0), random_vec(rng, 300.0), random_vec(rng, 300.0)};
    // Springs: zero, small (sticking) or long (sliding, rescaled).
    const int kind = static_cast<int>(c % 4);
    k.spring = kind == 0 ? Vec3{} : random_vec(rng, kind == 1 ? 1e-7 : 1e-4);
    // The geometry exactly as World::boundary_stage builds it.
    const double r = std::sqrt(norm2(k.d));
    const double rinv = 1.0 / r;
    k.geometry.normal = rinv * k.d;
    k.geometry.overlap = rsum - r;
    k.geometry.effective_radius = k.ri * k.rj / rsum;
    k.geometry.effective_mass = k.mi * k.mj / (k.mi + k.mj);
    k.geometry.lever_i = k.ri - 0.5 * k.geometry.overlap;
    k.geometry.lever_j = k.rj - 0.5 * k.geometry.overlap;
    cases.push_back(k);
  }
  return cases;
}

void fill(HertzBatch& b, const std::vector<Case>& cases, std::size_t first, std::size_t count) {
  b.size = count;
  for (std::size_t q = 0; q < count; ++q) {
    const Case& k = cases[first + q];
    b.dx[q] = k.d.x, b.dy[q] = k.d.y, b.dz[q] = k.d.z;
    b.ri[q] = k.ri, b.rj[q] = k.rj, b.mi[q] = k.mi, b.mj[q] = k.mj;
    const ContactKinematics& m = k.kinematics;
    b.rvx[q] = m.relative_velocity.x, b.rvy[q] = m.relative_velocity.y;
    b.rvz[q] = m.relative_velocity.z;
    b.wix[q] = m.angular_velocity_i.x, b.wiy[q] = m.angular_velocity_i.y;
    b.wiz[q] = m.angular_velocity_i.z;
    b.wjx[q] = m.angular_velocity_j.x, b.wjy[q] = m.angular_velocity_j.y;
    b.wjz[q] = m.angular_velocity_j.z;
    b.youngs[q] = k.params.effective_youngs, b.shear[q] = k.params.effective_shear;
    b.beta[q] = k.params.beta, b.friction[q] = k.params.friction;
    b.sx[q] = k.spring.x, b.sy[q] = k.spring.y, b.sz[q] = k.spring.z;
  }
}

// Runs `count` cases through the batch and through scalar calls; counts the regimes seen.
void expect_bitwise_equal(std::size_t count, std::uint64_t seed, int& sliding, int& sticking) {
  const std::vector<Case> cases = random_cases(count, seed);
  HertzBatch batch;
  for (std::size_t first = 0; first < count; first += HertzBatch::kCapacity) {
    const std::size_t m = std::min(HertzBatch::kCapacity, count - first);
    fill(batch, cases, first, m);
    const double dt = 5e-6;
    hertz_history_batch(batch, dt);
    for (std::size_t q = 0; q < m; ++q) {
      const Case& k = cases[first + q];
      Vec3 spring = k.spring;
      const ContactForce f = hertz_history(k.params, k.geometry, k.kinematics, spring, dt);
      count_regime(f, k.geometry.normal, k.params.friction, sliding, sticking);
      SCOPED_TRACE(::testing::Message() << "case " << first + q);
      expect_lane_bits(batch.fx, batch.fy, batch.fz, q, f.force_i);
      expect_lane_bits(batch.tix, batch.tiy, batch.tiz, q, f.torque_i);
      expect_lane_bits(batch.tjx, batch.tjy, batch.tjz, q, f.torque_j);
      expect_lane_bits(batch.sx, batch.sy, batch.sz, q, spring);
    }
  }
}

TEST(HertzBatch, MatchesScalarKernelBitForBit) {
  int sliding = 0, sticking = 0;
  expect_bitwise_equal(5 * HertzBatch::kCapacity, 7, sliding, sticking);
  // Both regimes of the Coulomb cap were exercised.
  EXPECT_GT(sliding, 50);
  EXPECT_GT(sticking, 50);
}

TEST(HertzBatch, PartialBatchesMatchToo) {
  int sliding = 0, sticking = 0;
  for (std::size_t count : {1u, 3u, 7u, 9u, 17u, 127u})
    expect_bitwise_equal(count, 100 + count, sliding, sticking);
}

// Wall and rod contacts: the geometry World::boundary_stage builds for a body (closest point
// normal and distance, effective radius and mass of the grain, no lever or spin on the body).
TEST(HertzBatch, WallKernelMatchesScalarKernelBitForBit) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Material grain{"grain", 1100.0, 5e6, 0.3}, steel{"steel", 7800.0, 2e11, 0.28};
  constexpr std::size_t kCount = 6 * WallBatch::kCapacity + 5;
  const double dt = 5e-6;
  int sliding = 0, sticking = 0;
  WallBatch batch;
  for (std::size_t first = 0; first < kCount; first += WallBatch::kCapacity) {
    const std::size_t m = std::min(WallBatch::kCapacity, kCount - first);
    std::vector<PairParams> params(m);
    std::vector<Vec3> springs(m), rv(m), w(m), normal(m);
    batch.size = m;
    for (std::size_t q = 0; q < m; ++q) {
      const std::size_t c = first + q;
      params[q] =
          make_pair_params(grain, c % 2 ? steel : grain, c % 5 == 0 ? 1.0 : 0.2 + 0.7 * u(rng),
                           c % 7 == 0 ? 0.0 : 0.1 + 0.9 * u(rng));
      const double r = 1e-3 * (0.5 + u(rng));
      Vec3 dir = random_vec(rng, 1.0);
      normal[q] = (1.0 / norm(dir)) * dir;
      rv[q] = random_vec(rng, 1.0);
      w[q] = random_vec(rng, 300.0);
      const int kind = static_cast<int>(c % 4);
      springs[q] = kind == 0 ? Vec3{} : random_vec(rng, kind == 1 ? 1e-7 : 1e-4);
      batch.nx[q] = normal[q].x, batch.ny[q] = normal[q].y, batch.nz[q] = normal[q].z;
      batch.radius[q] = r;
      batch.distance[q] = r * (1.0 - 0.05 * std::pow(u(rng), 3.0) - 1e-9);
      batch.mass[q] = 1100.0 * 4.18879 * r * r * r;
      batch.rvx[q] = rv[q].x, batch.rvy[q] = rv[q].y, batch.rvz[q] = rv[q].z;
      batch.wx[q] = w[q].x, batch.wy[q] = w[q].y, batch.wz[q] = w[q].z;
      batch.youngs[q] = params[q].effective_youngs, batch.shear[q] = params[q].effective_shear;
      batch.beta[q] = params[q].beta, batch.friction[q] = params[q].friction;
      batch.sx[q] = springs[q].x, batch.sy[q] = springs[q].y, batch.sz[q] = springs[q].z;
    }
    WallBatch inputs = batch;
    hertz_wall_batch(batch, dt);
    for (std::size_t q = 0; q < m; ++q) {
      ContactGeometry g;
      g.normal = normal[q];
      g.overlap = inputs.radius[q] - inputs.distance[q];
      g.effective_radius = inputs.radius[q];
      g.effective_mass = inputs.mass[q];
      g.lever_i = inputs.radius[q] - 0.5 * g.overlap;
      g.lever_j = 0.0;
      Vec3 spring = springs[q];
      const ContactForce f = hertz_history(params[q], g, {rv[q], w[q], Vec3{}}, spring, dt);
      count_regime(f, g.normal, params[q].friction, sliding, sticking);
      SCOPED_TRACE(::testing::Message() << "case " << first + q);
      expect_lane_bits(batch.fx, batch.fy, batch.fz, q, f.force_i);
      expect_lane_bits(batch.tx, batch.ty, batch.tz, q, f.torque_i);
      expect_lane_bits(batch.sx, batch.sy, batch.sz, q, spring);
    }
  }
  EXPECT_GT(sliding, 50);
  EXPECT_GT(sticking, 50);
}

TEST(HertzBatch, EmptyBatchDoesNothing) {
  HertzBatch batch;
  batch.size = 0;
  batch.fx[0] = 42.0;
  hertz_history_batch(batch, 5e-6);
  EXPECT_EQ(batch.fx[0], 42.0);
}

}  // namespace
}  // namespace intrude
