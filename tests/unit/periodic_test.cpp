// Periodic boundaries by images: the pair list against a minimum-image brute force, a collision
// across a face against the same collision away from it, and momentum conservation and thread
// independence in a fully periodic granular gas.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <random>
#include <set>
#include <sstream>

#include "../support/scenes.hpp"
#include "intrude/neighbor/pair_list.hpp"
#include "intrude/neighbor/periodic_images.hpp"

namespace intrude {
namespace {

double min_image(double d, double period) {
  return period > 0.0 ? d - period * std::nearbyint(d / period) : d;
}

TEST(PeriodicPairList, MatchesMinimumImageBruteForce) {
  const Vec3 period{0.012, 0.010, 0.0};  // periodic in x and y, not in z
  const double skin = 2e-4;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> x;
  std::vector<double> r;
  for (int i = 0; i < 600; ++i) {
    // Some grains a little outside the box: wrapping must bring them in.
    x.push_back({period.x * (1.2 * u(rng) - 0.1), period.y * (1.2 * u(rng) - 0.1), 0.008 * u(rng)});
    r.push_back(0.0004 + 0.0002 * u(rng));
  }
  wrap_positions(x, period);
  for (const Vec3& p : x) {
    ASSERT_GE(p.x, 0.0);
    ASSERT_LT(p.x, period.x);
    ASSERT_GE(p.y, 0.0);
    ASSERT_LT(p.y, period.y);
  }
  const double cell = 2 * 0.0006 + skin;
  PeriodicImages images;
  build_images(x, period, cell, images);
  ASSERT_GT(images.size(), 100u);
  std::vector<Vec3> ext;
  append_images(x, images, ext);
  std::vector<double> rext = r;
  for (std::uint32_t o : images.owner) rext.push_back(r[o]);
  CellGrid grid;
  grid.build(ext, cell);
  PairList list;
  PairListScratch scratch;
  build_pair_list(grid, ext, rext, skin, list, scratch, &images);
  ASSERT_EQ(list.particles(), x.size());
  ASSERT_EQ(list.reverse_offset.size(), ext.size() + 1);

  const std::size_t n = x.size();
  std::set<std::pair<std::uint32_t, std::uint32_t>> listed;
  std::size_t across = 0;
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t k = list.offset[i]; k < list.offset[i + 1]; ++k) {
      const std::uint32_t j = list.partner[k];
      const std::uint32_t pj = j < n ? j : images.owner[j - n];
      EXPECT_LT(i, pj);
      EXPECT_TRUE(listed.insert({i, pj}).second) << "pair listed twice";
      // The listed partner is the nearest image.
      const Vec3 d = ext[i] - ext[j];
      EXPECT_NEAR(d.x, min_image(x[i].x - x[pj].x, period.x), 1e-15);
      EXPECT_NEAR(d.y, min_image(x[i].y - x[pj].y, period.y), 1e-15);
      EXPECT_EQ(d.z, x[i].z - x[pj].z);
      across += j >= n;
    }
  std::set<std::pair<std::uint32_t, std::uint32_t>> brute;
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t j = i + 1; j < n; ++j) {
      const Vec3 d{min_image(x[i].x - x[j].x, period.x), min_image(x[i].y - x[j].y, period.y),
                   x[i].z - x[j].z};
      const double reach = r[i] + r[j] + skin;
      if (norm2(d) < reach * reach) brute.insert({i, j});
    }
  EXPECT_GT(across, 20u);
  EXPECT_EQ(listed, brute);
}

// Two spinning grains meet obliquely across the face x = 0 and slide across y = 0 while in
// contact; with a small skin the list is rebuilt (and positions wrapped) many times during the
// contact. The same collision in a non-periodic world, away from any face, is the reference.
TEST(PeriodicWorld, CollisionAcrossAFaceEqualsOneAwayFromIt) {
  const double L = 0.010;
  auto make = [&](bool periodic) {
    World w = testing::two_material_world(1100, 5e6, 0.3, 0.5, 0.5);
    w.settings.timestep = 2e-6;
    w.settings.skin = 1e-5;
    if (periodic) w.settings.period = {L, L, L};
    // Periodic: they meet across x = 0 while both cross y = 0 (the image of the pair changes
    // during the contact). Reference: the same, shifted by one period in x and y.
    const double s = periodic ? 0.0 : L;
    w.particles.add({s + 0.0004, s + 0.0006, 0.005}, {-0.5, -1.0, 0.0}, {0, 30, 10}, 0.001, 1100,
                    0);
    w.particles.add({0.0079, s + 0.0007, 0.0051}, {0.5, -0.9, 0.0}, {5, 0, -20}, 0.001, 1100, 0);
    return w;
  };
  World per = make(true), ref = make(false);
  per.run(1500);
  ref.run(1500);
  EXPECT_GT(per.rebuilds(), 50u);
  for (std::size_t k = 0; k < 2; ++k) {
    const std::size_t a = per.particles.id[k] == 0 ? k : 1 - k;  // slots may be sorted
    const std::size_t b = ref.particles.id[0] == per.particles.id[a] ? 0 : 1;
    const Vec3 vp = per.particles.velocity[a], vr = ref.particles.velocity[b];
    EXPECT_GT(std::fabs(vr.x - (per.particles.id[a] == 0 ? -0.5 : 0.5)), 0.5);  // they collided
    EXPECT_LT(norm(vp - vr), 1e-9);
    EXPECT_LT(norm(per.particles.angular_velocity[a] - ref.particles.angular_velocity[b]), 1e-6);
    const Vec3 xp = per.particles.position[a], xr = ref.particles.position[b];
    EXPECT_NEAR(min_image(xp.x - xr.x, L), 0.0, 1e-12);
    EXPECT_NEAR(min_image(xp.y - xr.y, L), 0.0, 1e-12);
    EXPECT_NEAR(min_image(xp.z - xr.z, L), 0.0, 1e-12);
  }
}

// A dense frictional gas in a fully periodic box (no walls, no gravity): momentum is conserved
// to round-off, contacts form across the faces, and the state is the same on one and two
// threads.
World periodic_gas(int threads, int steps, Vec3* momentum0, std::size_t* across_max) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
  World w = testing::two_material_world(1100, 5e6, 0.3, 0.5, 0.5);
  w.settings.timestep = 2e-6;
  const int m = 11;
  const double a = 0.0022, L = m * a;
  w.settings.period = {L, L, L};
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j)
      for (int k = 0; k < m; ++k)
        w.particles.add({a * (i + 0.5), a * (j + 0.5), a * (k + 0.5)},
                        {0.8 * u(rng), 0.8 * u(rng), 0.8 * u(rng)}, {100 * u(rng), 0, 0}, 0.001,
                        1100, 0);
  Vec3 p0{};
  for (std::size_t i = 0; i < w.particles.size(); ++i)
    p0 += w.particles.mass[i] * w.particles.velocity[i];
  if (momentum0) *momentum0 = p0;
  w.setup();
  std::size_t most = 0;
  for (int s = 0; s < steps; s += 100) {
    w.run(100);
    std::size_t touching = 0;
    const std::size_t n = w.particles.size();
    for (std::size_t k = 0; k < w.pair_list().pairs(); ++k)
      touching += w.pair_list().partner[k] >= n && w.pair_force(k) != Vec3{};
    most = std::max(most, touching);
  }
  if (across_max) *across_max = most;
  omp_set_num_threads(saved);
  return w;
}

TEST(PeriodicWorld, GasConservesMomentumAndIsThreadIndependent) {
  Vec3 p0;
  std::size_t across = 0;
  const World one = periodic_gas(1, 4000, &p0, &across);
  const World two = periodic_gas(2, 4000, nullptr, nullptr);
  ASSERT_GT(one.particles.size(), 1000u);
  EXPECT_GT(across, 5u);
  Vec3 p{};
  double scale = 0.0;
  for (std::size_t i = 0; i < one.particles.size(); ++i) {
    p += one.particles.mass[i] * one.particles.velocity[i];
    scale += one.particles.mass[i] * norm(one.particles.velocity[i]);
  }
  EXPECT_GT(scale, 0.0);
  EXPECT_LT(norm(p - p0), 1e-12 * scale);
  EXPECT_EQ(one.state_checksum(), two.state_checksum());
}

TEST(PeriodicWorld, RefusesAPeriodBelowTwiceTheRangeAndCheckpoints) {
  World w = testing::two_material_world(1100, 5e6, 0.3, 0.5, 0.5);
  w.settings.period = {0.003, 0.0, 0.0};  // 2 r + skin = 0.0025: twice is 0.005
  w.particles.add({0.001, 0, 0}, {}, {}, 0.001, 1100, 0);
  w.particles.add({0.002, 0.01, 0}, {}, {}, 0.001, 1100, 0);
  EXPECT_THROW(w.setup(), std::invalid_argument);
  w.settings.period = {0.006, 0.0, 0.0};
  w.setup();
  std::ostringstream out;
  EXPECT_THROW(w.save(out), std::logic_error);
}

}  // namespace
}  // namespace intrude
