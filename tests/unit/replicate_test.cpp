// Replicated beds: a periodic patch is inserted and compacted without overlaps across its faces;
// tiled into a periodic container it continues exactly as the patch does (positions, contact
// springs across tile borders and with the floor copied); tiled into the walled container it is
// cut at the walls.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "intrude/io/config.hpp"
#include "intrude/scene/bed.hpp"

namespace intrude {
namespace {

RunConfig replicated_config() {
  return parse_run_config(
      "", "rep",
      {"particles.diameter=0.006", "container.size=[0.12, 0.10]", "container.fill_height=0.04",
       "intruders.depth=0.02", "bed.replicate=[2, 2]", "bed.cache=false"});
}

// The patch of replicated_config() after a short pour: contacts with springs everywhere.
World poured_patch(const RunConfig& cfg, RunConfig& pc) {
  World patch = make_patch(cfg, pc);
  insert_particles(patch, pc, pc.bed.particle_count);
  compact_column(patch, pc, 0.55);
  patch.setup();
  patch.run(6000);
  return patch;
}

double min_image(double d, double period) {
  return period > 0.0 ? d - period * std::nearbyint(d / period) : d;
}

TEST(Replicate, PatchIsPeriodicAndFreeOfOverlapsAcrossItsFaces) {
  const RunConfig cfg = replicated_config();
  RunConfig pc;
  World patch = make_patch(cfg, pc);
  EXPECT_DOUBLE_EQ(pc.container.size_x, 0.06);
  EXPECT_DOUBLE_EQ(pc.container.size_y, 0.05);
  EXPECT_DOUBLE_EQ(patch.settings.period.x, 0.06);
  EXPECT_DOUBLE_EQ(patch.settings.period.y, 0.05);
  ASSERT_EQ(patch.bodies.size(), 1u);  // the floor; the sides are periodic
  // A quarter of the grains, and the share the walls will cut (about 2 r / L per direction).
  const double quarter = particle_count_for(cfg) / 4.0;
  EXPECT_GT(static_cast<double>(pc.bed.particle_count), 1.08 * quarter);
  EXPECT_LT(static_cast<double>(pc.bed.particle_count), 1.25 * quarter);
  insert_particles(patch, pc, pc.bed.particle_count);
  compact_column(patch, pc, 0.55);
  const Particles& p = patch.particles;
  const double r = 0.003, L[2] = {0.06, 0.05};
  double worst = 0.0;
  int near_face = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (int a = 0; a < 2; ++a) {
      const double x = a == 0 ? p.position[i].x : p.position[i].y;
      ASSERT_GE(x, 0.0);
      ASSERT_LT(x, L[a]);
      near_face += x < 0.5 * r || x > L[a] - 0.5 * r;  // no wall there
    }
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const Vec3 d{min_image(p.position[i].x - p.position[j].x, L[0]),
                   min_image(p.position[i].y - p.position[j].y, L[1]),
                   p.position[i].z - p.position[j].z};
      worst = std::max(worst, 2 * r - norm(d));
    }
  }
  EXPECT_GT(near_face, 5);
  EXPECT_LE(worst, 1e-6 * 0.006);
}

// The poured patch tiled 2 x 2 into a periodic container: every copy must then move exactly as
// its original does in the patch.
TEST(Replicate, PeriodicCopiesMoveAsThePatch) {
  const RunConfig cfg = replicated_config();
  RunConfig pc;
  World patch = poured_patch(cfg, pc);
  std::size_t sticking = 0;
  for (const Vec3& s : patch.pair_list().spring) sticking += s != Vec3{};
  ASSERT_GT(sticking, 500u);
  const std::size_t n = patch.particles.size();
  // Copy c = t * n + slot at the time of replication (all kept): remember the patch ids.
  const std::vector<std::uint32_t> id_at_copy = patch.particles.id;
  World full = replicate_patch(patch, cfg, /*periodic=*/true);
  ASSERT_EQ(full.particles.size(), 4 * n);
  patch.run(400);
  full.run(400);
  std::vector<std::size_t> patch_slot(n), full_slot(4 * n);
  for (std::size_t k = 0; k < n; ++k) patch_slot[patch.particles.id[k]] = k;
  for (std::size_t k = 0; k < 4 * n; ++k) full_slot[full.particles.id[k]] = k;
  double dx = 0.0, dv = 0.0, vmax = 0.0;
  for (std::size_t c = 0; c < 4 * n; ++c) {
    const std::size_t i = patch_slot[id_at_copy[c % n]], f = full_slot[c];
    const Vec3 a = patch.particles.position[i], b = full.particles.position[f];
    dx = std::max({dx, std::fabs(min_image(a.x - b.x, 0.06)), std::fabs(min_image(a.y - b.y, 0.05)),
                   std::fabs(a.z - b.z)});
    dv = std::max(dv, norm(patch.particles.velocity[i] - full.particles.velocity[f]));
    vmax = std::max(vmax, norm(patch.particles.velocity[i]));
  }
  EXPECT_GT(vmax, 0.01);  // still moving: the comparison means something
  EXPECT_LT(dx, 1e-12);
  EXPECT_LT(dv, 1e-9 * vmax);
}

TEST(Replicate, CopiesAreCutAtTheWalls) {
  const RunConfig cfg = replicated_config();
  RunConfig pc;
  const World patch = poured_patch(cfg, pc);
  const World full = replicate_patch(patch, cfg);
  ASSERT_EQ(full.bodies.size(), 5u);
  const double r = 0.003, lx = 0.12, ly = 0.10;
  std::size_t cut_expected = 0;
  for (const Vec3& x0 : patch.particles.position) {
    const double x = x0.x - 0.06 * std::floor(x0.x / 0.06),
                 y = x0.y - 0.05 * std::floor(x0.y / 0.05);
    // Per direction, the copy in the first or the last tile is cut.
    const int keep_x = 2 - (x < r) - (x + 0.06 > lx - r),
              keep_y = 2 - (y < r) - (y + 0.05 > ly - r);
    cut_expected += 4 - keep_x * keep_y;
  }
  EXPECT_GT(cut_expected, 0u);
  EXPECT_EQ(full.particles.size(), 4 * patch.particles.size() - cut_expected);
  // Within a few percent of the container's count (the patch held the share the walls cut).
  EXPECT_NEAR(static_cast<double>(full.particles.size()),
              static_cast<double>(particle_count_for(cfg)), 0.04 * particle_count_for(cfg));
  for (const Vec3& x : full.particles.position) {
    EXPECT_GE(x.x, r);
    EXPECT_LE(x.x, lx - r);
    EXPECT_GE(x.y, r);
    EXPECT_LE(x.y, ly - r);
  }
  std::size_t sticking = 0, sticking_patch = 0;
  for (const Vec3& s : full.pair_list().spring) sticking += s != Vec3{};
  for (const Vec3& s : patch.pair_list().spring) sticking_patch += s != Vec3{};
  EXPECT_GT(sticking, 3 * sticking_patch);  // four copies, less what the walls cut
  EXPECT_LE(sticking, 4 * sticking_patch);
}

}  // namespace
}  // namespace intrude
