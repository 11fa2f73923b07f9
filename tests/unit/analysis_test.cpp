// Analysis against exact answers: coarse graining conserves mass and momentum, an imposed
// linear shear gives the imposed strain rate, the force PDF integrates to 1, profile binning of
// synthetic data, and a snapshot written and read back is identical.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "intrude/analysis/fields.hpp"

namespace intrude {
namespace {

TEST(CoarseGraining, ConservesMassAndMomentum) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(0.02, 0.08), v(-1, 1);
  std::vector<Vec3> x, vel;
  std::vector<double> m;
  Vec3 p_total{};
  double m_total = 0;
  for (int i = 0; i < 400; ++i) {
    x.push_back({u(rng), u(rng), u(rng)});
    vel.push_back({v(rng), v(rng), v(rng)});
    m.push_back(1e-5 * (1 + 0.5 * v(rng)));
    m_total += m.back();
    p_total += m.back() * vel.back();
  }
  // Grid covers [0, 0.1]^3 with margin beyond the 3 w kernel reach of every particle.
  const double h = 0.0025;
  const GridField f = coarse_grain(x, vel, m, {0, 0, 0}, h, 41, 41, 41, 0.004, 0.0);
  double mass = 0;
  Vec3 mom{};
  for (std::size_t n = 0; n < f.density.size(); ++n) {
    mass += f.density[n] * h * h * h;
    mom += (h * h * h) * f.momentum[n];
  }
  EXPECT_NEAR(mass / m_total, 1.0, 1e-12);
  EXPECT_NEAR(mom.x, p_total.x, 1e-12 * m_total);
  EXPECT_NEAR(mom.y, p_total.y, 1e-12 * m_total);
  EXPECT_NEAR(mom.z, p_total.z, 1e-12 * m_total);
}

TEST(CoarseGraining, LinearShearGivesTheImposedStrainRate) {
  // Particles on a cubic lattice moving with u = (gamma z, 0, 0): eps_xz = gamma/2, so
  // |eps| = sqrt(2 (gamma/2)^2) = gamma / sqrt(2) everywhere in the interior.
  const double a = 0.002, gamma = 50.0;
  std::vector<Vec3> x, vel;
  std::vector<double> m;
  for (int i = 0; i < 30; ++i)
    for (int j = 0; j < 30; ++j)
      for (int k = 0; k < 30; ++k) {
        x.push_back({a * i, a * j, a * k});
        vel.push_back({gamma * a * k, 0, 0});
        m.push_back(4.6e-6);
      }
  const double h = 0.002;
  const GridField f = coarse_grain(x, vel, m, {0, 0, 0}, h, 30, 30, 30, 0.002, 1.0);
  const auto eps = strain_rate_magnitude(f);
  // Interior nodes: a particle within 3 w of the grid edge has a truncated, renormalised kernel
  // that reaches 3 w inwards, and the gradient looks one node further: stay 8 nodes inside.
  int checked = 0;
  for (int k = 8; k < 22; ++k)
    for (int j = 8; j < 22; ++j)
      for (int i = 8; i < 22; ++i) {
        EXPECT_NEAR(eps[f.index(i, j, k)], gamma / std::sqrt(2.0), 1e-6 * gamma);
        ++checked;
      }
  EXPECT_EQ(checked, 14 * 14 * 14);
}

Snapshot synthetic() {
  Snapshot s;
  s.time = 0.1;
  s.depth = 0.04;
  s.label = "z=4cm";
  for (std::uint32_t i = 0; i < 50; ++i) {
    s.id.push_back(i);
    s.position.push_back(
        {0.05 + 0.001 * (i % 5), 0.05 + 0.002 * (i - 25.0), 0.02 - 0.0005 * (i % 7)});
    s.velocity.push_back({0, i < 25 ? -0.5 : 0.5, -0.2});
    s.angular_velocity.push_back({0, 0, 1.0 * i});
    s.radius.push_back(0.001);
  }
  for (std::uint32_t i = 0; i + 1 < 50; ++i)
    s.contacts.push_back(
        {i, static_cast<std::int64_t>(i + 1), {0, 0, 0}, 0.1 + 0.01 * i, {0, 0, 0}});
  s.contacts.push_back({3, -1, {0, 0, 0}, 100.0, {0, 0, 0}});  // a wall contact: not counted
  s.contacts.back().normal_force = 100.0;
  s.contacts[10].normal_force = 5.0;  // one very strong force
  s.rods.push_back({true, {0.05, 0.045, 0.025}, 0.005, 0.05});
  s.body_names = {"floor", "rod0"};
  return s;
}

TEST(ForceStatistics, PdfIntegratesToOneAndCountsVeryStrongForces) {
  const Snapshot s = synthetic();
  const ForceStatistics st = normal_force_statistics(s, 0.25, 30.0, 6.0);
  EXPECT_EQ(st.contacts, 49u);  // particle-particle only
  double integral = 0;
  for (double p : st.density) integral += p * 0.25;
  EXPECT_NEAR(integral, 1.0, 1e-12);
  EXPECT_EQ(st.very_strong, 1u);  // 5 N against a mean of ~0.43 N
}

TEST(Profiles, BinsSyntheticVelocitiesBySideOfTheGap) {
  const Snapshot s = synthetic();
  ProfileRegion r{0.05, 0.05, 0.021, 0.002};
  const auto bins = velocity_profile(s, r, 1.0);
  int left = 0, right = 0;
  for (const auto& b : bins) {
    if (b.count == 0) continue;
    if (b.y_over_d < 0) {
      EXPECT_DOUBLE_EQ(b.vy, -0.5);
      ++left;
    } else {
      EXPECT_DOUBLE_EQ(b.vy, 0.5);
      ++right;
    }
    EXPECT_DOUBLE_EQ(b.vz, -0.2);
  }
  EXPECT_GT(left, 5);
  EXPECT_GT(right, 5);
}

TEST(Snapshot, WrittenAndReadBackIsIdentical) {
  const Snapshot s = synthetic();
  const auto path = (std::filesystem::temp_directory_path() / "intrude_snap_test.snap").string();
  write_snapshot(path, s);
  const Snapshot r = read_snapshot(path);
  EXPECT_EQ(r.label, s.label);
  EXPECT_EQ(r.time, s.time);
  EXPECT_EQ(r.id, s.id);
  EXPECT_EQ(r.position, s.position);
  EXPECT_EQ(r.velocity, s.velocity);
  EXPECT_EQ(r.angular_velocity, s.angular_velocity);
  EXPECT_EQ(r.radius, s.radius);
  ASSERT_EQ(r.contacts.size(), s.contacts.size());
  for (std::size_t k = 0; k < s.contacts.size(); ++k) {
    EXPECT_EQ(r.contacts[k].a, s.contacts[k].a);
    EXPECT_EQ(r.contacts[k].b, s.contacts[k].b);
    EXPECT_EQ(r.contacts[k].normal_force, s.contacts[k].normal_force);
  }
  EXPECT_EQ(r.body_names, s.body_names);
  EXPECT_EQ(r.rods.size(), 1u);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace intrude
