// Sequential deposition: the packing is overlap-free, inside the container, every grain is
// carried by the grains placed before it (or the floor) with non-negative normal forces, and the
// bulk packing fraction is that of random sequential deposition (Visscher & Bolsterli 1972).
#include "intrude/scene/deposit.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "../support/deposit_box.hpp"
#include "intrude/io/config.hpp"
#include "intrude/neighbor/cell_grid.hpp"
#include "intrude/neighbor/pair_list.hpp"
#include "intrude/scene/bed.hpp"
#include "intrude/scene/measure.hpp"

namespace intrude {
namespace {

using testing::deposit_box;

// Is the weight (+z support force) a non-negative combination of the normals? Tries every
// subset of one, two or three normals (a grain has a handful of touching supports).
bool carries_weight(const std::vector<Vec3>& normals) {
  const Vec3 z{0, 0, 1};
  const std::size_t n = normals.size();
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b)
      for (std::size_t c = b + 1; c < n; ++c) {
        const Vec3 &na = normals[a], &nb = normals[b], &nc = normals[c];
        const double det = dot(na, cross(nb, nc));
        if (std::fabs(det) < 1e-9) continue;
        const double fa = dot(z, cross(nb, nc)) / det, fb = dot(na, cross(z, nc)) / det,
                     fc = dot(na, cross(nb, z)) / det;
        if (fa >= -1e-9 && fb >= -1e-9 && fc >= -1e-9) return true;
      }
  // Two supports: z in their plane with non-negative coefficients (lowest point of a circle).
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b) {
      const double g = dot(normals[a], normals[b]);
      const double za = normals[a].z, zb = normals[b].z;
      const double det = 1.0 - g * g;
      if (det < 1e-12) continue;
      const double fa = (za - g * zb) / det, fb = (zb - g * za) / det;
      if (fa < -1e-9 || fb < -1e-9) continue;
      if (norm(fa * normals[a] + fb * normals[b] - z) < 1e-6) return true;
    }
  return false;
}

// Overlap-free (brute force over all pairs), inside the container, every grain on the floor or
// carried by the grains placed before it and the walls it touches.
void expect_stable_packing(const RunConfig& cfg) {
  World w = make_container(cfg);
  const std::uint64_t count = particle_count_for(cfg);
  const DepositStats stats = deposit_particles(w, cfg, count, /*compress=*/false);
  const Particles& p = w.particles;
  ASSERT_EQ(p.size(), count);
  EXPECT_EQ(stats.unresolved, 0u);
  const double d = cfg.particles.smallest_diameter(), tol = 1e-9 * d, touch = 1e-7 * d;
  const double lx = cfg.container.size_x, ly = cfg.container.size_y;
  double worst = 0.0;
  std::size_t on_floor = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 x = p.position[i];
    const double r = p.radius[i];
    EXPECT_GE(x.x, r - tol);
    EXPECT_LE(x.x, lx - r + tol);
    EXPECT_GE(x.y, r - tol);
    EXPECT_LE(x.y, ly - r + tol);
    EXPECT_GE(x.z, r - tol);
    EXPECT_EQ(p.velocity[i], Vec3{});
    // Supports: grains placed before i that touch it, and the walls it touches.
    std::vector<Vec3> normals;
    for (std::size_t j = 0; j < p.size(); ++j) {
      if (j == i) continue;
      const double dist = norm(x - p.position[j]);
      const double gap = dist - (r + p.radius[j]);
      worst = std::max(worst, -gap);
      if (j < i && gap < touch) normals.push_back((1.0 / dist) * (x - p.position[j]));
    }
    if (x.z - r < touch) {
      ++on_floor;
      continue;
    }
    if (x.x - r < touch) normals.push_back({1, 0, 0});
    if (lx - r - x.x < touch) normals.push_back({-1, 0, 0});
    if (x.y - r < touch) normals.push_back({0, 1, 0});
    if (ly - r - x.y < touch) normals.push_back({0, -1, 0});
    EXPECT_TRUE(carries_weight(normals))
        << "grain " << i << " at z = " << x.z / d << " d has " << normals.size() << " supports";
  }
  EXPECT_LE(worst, tol);
  EXPECT_GT(on_floor, 20u);  // the first layer lies on the floor
}

TEST(Deposit, OverlapFreeInsideAndEveryGrainCarried) { expect_stable_packing(deposit_box(10, 8)); }

TEST(Deposit, PolydisperseOverlapFreeAndCarried) {
  expect_stable_packing(
      deposit_box(10, 8, {"particles.diameter_min=0.004", "particles.diameter_max=0.008"}));
}

TEST(Deposit, DeterministicInTheSeed) {
  const RunConfig cfg = deposit_box(10, 5);
  auto positions = [](const RunConfig& c) {
    World w = make_container(c);
    deposit_particles(w, c, particle_count_for(c), false);
    return w.particles.position;
  };
  const auto a = positions(cfg);
  EXPECT_EQ(a, positions(cfg));
  EXPECT_NE(a, positions(deposit_box(10, 5, {"bed.seed=2"})));
}

// Visscher & Bolsterli (1972) and Jullien & Meakin (1987): 0.58 in the bulk for monodisperse
// spheres rolling by steepest descent.
TEST(Deposit, BulkPackingFractionOfSequentialDeposition) {
  const RunConfig cfg = deposit_box(24, 14);
  World w = make_container(cfg);
  deposit_particles(w, cfg, particle_count_for(cfg), false);
  const double d = cfg.particles.diameter;
  const BedMeasurement m = measure_bed(w.particles, cfg.container, d, 3.0 * d);
  EXPECT_NEAR(m.packing_fraction, 0.58, 0.015);
}

// Mean kinetic energy per grain over m g d, the settling measure, after `steps` from the
// deposited packing; the largest value seen at checks every 200 steps.
double peak_energy_ratio(const RunConfig& cfg, bool compress, int checks) {
  World w = make_container(cfg);
  deposit_particles(w, cfg, particle_count_for(cfg), compress);
  w.setup();
  double peak = 0.0;
  for (int k = 0; k < checks; ++k) {
    w.run(200);
    peak = std::max(peak, settling_energy_ratio(w, cfg));
  }
  return peak;
}

// The compression: heights only go down, by more the higher the grain stands (U grows with z,
// so every layer sinks into the one below), and the Hertz forces through the middle of the bed
// carry the weight above it. Dynamically: released under gravity, the compressed
// packing moves far less than the uncompressed one, which sinks as a whole.
TEST(Deposit, CompressedUnderWeightStartsNearRest) {
  const RunConfig cfg = deposit_box(12, 12);
  World loose = make_container(cfg), packed = make_container(cfg);
  const std::uint64_t count = particle_count_for(cfg);
  deposit_particles(loose, cfg, count, false);
  const DepositStats s = deposit_particles(packed, cfg, count, true);
  const double d = cfg.particles.diameter;
  EXPECT_GT(s.settlement, 1e-3 * d);
  EXPECT_LT(s.settlement, 0.2 * d);
  const Particles& a = loose.particles;
  const Particles& b = packed.particles;
  double top = 0.0, weight_above = 0.0, carried = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) top = std::max(top, a.position[i].z);
  const double mid = 0.5 * top;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.position[i].x, b.position[i].x);
    EXPECT_LE(b.position[i].z, a.position[i].z);
    if (b.position[i].z > mid) weight_above += b.mass[i] * 9.81;
    for (std::size_t j = 0; j < a.size(); ++j) {
      if (a.position[j].z <= a.position[i].z) continue;
      EXPECT_GE(a.position[j].z - b.position[j].z, a.position[i].z - b.position[i].z - 1e-15);
    }
  }
  const PairParams& pp = packed.materials.pair(kParticleMaterial, kParticleMaterial);
  for (std::size_t i = 0; i < b.size(); ++i)
    for (std::size_t j = i + 1; j < b.size(); ++j) {
      const Vec3 dx = b.position[i] - b.position[j];
      const double dist = norm(dx), overlap = d - dist;
      const double lo = std::min(b.position[i].z, b.position[j].z);
      const double hi = std::max(b.position[i].z, b.position[j].z);
      if (overlap <= 0.0 || !(lo < mid && hi >= mid)) continue;
      carried += 4.0 / 3.0 * pp.effective_youngs * std::sqrt(0.25 * d) * std::pow(overlap, 1.5) *
                 std::fabs(dx.z) / dist;
    }
  // The calibrated affine estimate carries the weight; the non-affine factor 1.5 on the
  // settlement makes it 1.5^(3/2) = 1.84 times the weight at the start.
  EXPECT_GT(carried / weight_above, 1.4);
  EXPECT_LT(carried / weight_above, 2.4);
  const double peak_loose = peak_energy_ratio(cfg, false, 10);
  const double peak_packed = peak_energy_ratio(cfg, true, 10);
  EXPECT_LT(peak_packed, 0.3 * peak_loose) << peak_packed << " vs " << peak_loose;
}

}  // namespace
}  // namespace intrude
