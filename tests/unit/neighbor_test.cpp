// Verlet lists against an O(N^2) brute force, and tangential history across rebuilds and
// spatial re-sorting of particle slots.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <set>

#include "../support/scenes.hpp"
#include "intrude/neighbor/counting_sort.hpp"
#include "intrude/neighbor/pair_list.hpp"

namespace intrude {
namespace {

std::set<std::pair<std::uint32_t, std::uint32_t>> pairs_of(const PairList& l) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> s;
  for (std::uint32_t i = 0; i + 1 < l.offset.size(); ++i)
    for (std::uint32_t k = l.offset[i]; k < l.offset[i + 1]; ++k) s.insert({i, l.partner[k]});
  return s;
}

// n spheres appended to x, r: centres uniform in 20 x 20 x (20 * height) mm, radii uniform in
// [0.4, 1.2] mm.
void random_spheres(std::mt19937_64& rng, int n, double height, std::vector<Vec3>& x,
                    std::vector<double>& r) {
  std::uniform_real_distribution<double> u(0.0, 0.02), ur(0.0004, 0.0012);
  for (int i = 0; i < n; ++i) {
    x.push_back({u(rng), u(rng), height * u(rng)});
    r.push_back(ur(rng));
  }
}

// The tiled order is a permutation of all particles, goes column by column (each column of
// tile x tile cells bottom to top), and is the plain cell order when one tile covers the grid.
// The parallel counting sort against std::stable_sort, on one and on two threads, with empty
// keys, a crowded key and sizes below and above the parallel threshold.
TEST(CountingSort, EqualsStableSortOnAnyThreadCount) {
  std::mt19937_64 rng(5);
  for (std::size_t m : {0u, 1u, 17u, 5000u, 100003u}) {
    const std::size_t nkeys = 1 + m / 3;
    std::uniform_int_distribution<std::uint32_t> pick(0, static_cast<std::uint32_t>(nkeys - 1));
    std::vector<std::uint32_t> key(m);
    for (std::size_t q = 0; q < m; ++q) key[q] = q % 11 == 0 ? 0u : pick(rng);  // key 0 crowded
    std::vector<std::uint32_t> expect(m);
    std::iota(expect.begin(), expect.end(), 0u);
    std::stable_sort(expect.begin(), expect.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return key[a] < key[b]; });
    for (int threads : {1, 2}) {
      SCOPED_TRACE(::testing::Message() << "m " << m << ", " << threads << " threads");
      const int before = omp_get_max_threads();
      omp_set_num_threads(threads);
      std::vector<std::uint32_t> offset, sorted;
      CountingSortScratch scratch;
      counting_sort(key.data(), m, nkeys, offset, sorted, scratch, 1000);
      omp_set_num_threads(before);
      ASSERT_EQ(offset.size(), nkeys + 1);
      EXPECT_EQ(sorted, expect);
      for (std::size_t c = 0; c < nkeys; ++c) {
        ASSERT_LE(offset[c], offset[c + 1]);
        for (std::uint32_t r = offset[c]; r < offset[c + 1]; ++r) ASSERT_EQ(key[sorted[r]], c);
      }
      EXPECT_EQ(offset[nkeys], m);
    }
  }
}

TEST(CellGrid, TiledOrderVisitsColumnsBottomUp) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 0.05);
  std::vector<Vec3> x;
  for (int i = 0; i < 3000; ++i) x.push_back({u(rng), 0.8 * u(rng), 0.4 * u(rng)});
  CellGrid grid;
  grid.build(x, 0.002);
  ASSERT_GT(grid.nx(), 20);
  const int tile = 4;
  const std::vector<std::uint32_t> order = grid.tiled_order(tile);
  ASSERT_EQ(order.size(), x.size());
  EXPECT_EQ(std::set<std::uint32_t>(order.begin(), order.end()).size(), x.size());
  long last_column = -1, last_z = -1;
  for (std::uint32_t i : order) {
    int cx, cy, cz;
    grid.cell_coords(x[i], cx, cy, cz);
    const long column = static_cast<long>(cy / tile) * ((grid.nx() + tile - 1) / tile) + cx / tile;
    ASSERT_GE(column, last_column) << "columns are visited one after another";
    if (column != last_column) last_z = -1;
    ASSERT_GE(cz, last_z) << "each column from the bottom up";
    last_column = column, last_z = cz;
  }
  EXPECT_EQ(grid.tiled_order(std::max(grid.nx(), grid.ny())), grid.cell_particles());
}

// World builds each list into the buffers of the list before last: whatever `out` held before
// (more pairs, non-zero springs), the result equals a build into an empty list.
TEST(PairList, BuildIntoUsedListEqualsFreshBuild) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 0.02);
  std::vector<Vec3> dense, sparse;
  for (int i = 0; i < 1200; ++i) dense.push_back({u(rng), u(rng), u(rng)});
  for (int i = 0; i < 800; ++i) sparse.push_back({u(rng), u(rng), 2.0 * u(rng)});
  const std::vector<double> rd(dense.size(), 0.001), rs(sparse.size(), 0.001);
  const double skin = 0.0004;
  CellGrid grid;
  PairList used, fresh;
  PairListScratch scratch;
  grid.build(dense, 0.0024);
  build_pair_list(grid, dense, rd, skin, used, scratch);
  for (Vec3& s : used.spring) s = {1.0, 2.0, 3.0};
  grid.build(sparse, 0.0024);
  build_pair_list(grid, sparse, rs, skin, used, scratch);
  build_pair_list(grid, sparse, rs, skin, fresh);
  ASSERT_LT(fresh.pairs(), 0.5 * used.partner.capacity());
  EXPECT_EQ(used.offset, fresh.offset);
  EXPECT_EQ(used.partner, fresh.partner);
  EXPECT_EQ(used.reverse_offset, fresh.reverse_offset);
  EXPECT_EQ(used.reverse_pair, fresh.reverse_pair);
  EXPECT_EQ(used.reverse_slot, fresh.reverse_slot);
  ASSERT_EQ(used.spring.size(), fresh.spring.size());
  for (const Vec3& s : used.spring) EXPECT_EQ(norm2(s), 0.0);
}

// The candidates tested eight at a time give exactly the list of the one-by-one test (same
// pairs, same order), on 1 and 2 threads: crowded rows of cells (several vectors per row),
// sparse ones (empty rows, partial vectors), polydisperse radii, pairs at exactly the reach.
TEST(PairList, VectorSearchEqualsOneByOneSearch) {
  if (!vector_pair_search_available()) GTEST_SKIP() << "no AVX-512 search on this build or CPU";
  const int before = omp_get_max_threads();
  for (const int seed : {1, 2, 3}) {
    std::mt19937_64 rng(seed);
    std::vector<Vec3> x;
    std::vector<double> r;
    // seed 2: crowded, seed 3: sparse
    random_spheres(rng, seed == 3 ? 300 : 3000, seed == 2 ? 0.5 : 2.0, x, r);
    // A few pairs whose distance is exactly r_i + r_j + skin (kept by neither test: strict <).
    const double skin = 0.00025;
    for (int q = 0; q < 20; ++q) {
      x.push_back(x[q] + Vec3{r[q] + r[q] + skin, 0.0, 0.0});
      r.push_back(r[q]);
    }
    CellGrid grid;
    grid.build(x, 2 * 0.0012 + skin);
    for (const int threads : {1, 2}) {
      omp_set_num_threads(threads);
      PairList one, eight;
      PairListScratch s1, s8;
      s1.vector_search = false;
      build_pair_list(grid, x, r, skin, one, s1);
      build_pair_list(grid, x, r, skin, eight, s8);
      EXPECT_GT(one.pairs(), seed == 3 ? 10u : 1000u);
      EXPECT_EQ(eight.offset, one.offset) << "seed " << seed << ", " << threads << " threads";
      EXPECT_EQ(eight.partner, one.partner) << "seed " << seed << ", " << threads << " threads";
    }
  }
  omp_set_num_threads(before);
}

// Without a permutation the springs move over by a merge per grain: every pair of the new list
// that was in the old one gets its old spring, every other pair a zero spring (checked against
// a search of the old list per pair).
TEST(PairList, TransferWithoutPermutationEqualsSearchPerPair) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> du(-0.0003, 0.0003);
  std::vector<Vec3> x;
  std::vector<double> r;
  random_spheres(rng, 2000, 1.0, x, r);
  const double skin = 0.0003;
  CellGrid grid;
  grid.build(x, 2 * 0.0012 + skin);
  PairList old, fresh;
  build_pair_list(grid, x, r, skin, old);
  for (Vec3& sp : old.spring) sp = {du(rng), du(rng), du(rng)};
  for (Vec3& p : x) p += Vec3{du(rng), du(rng), du(rng)};  // pairs leave and enter the list
  grid.build(x, 2 * 0.0012 + skin);
  build_pair_list(grid, x, r, skin, fresh);
  transfer_springs(old, {}, fresh);
  std::size_t kept = 0, fresh_pairs = 0;
  for (std::uint32_t i = 0; i + 1 < fresh.offset.size(); ++i)
    for (std::uint32_t k = fresh.offset[i]; k < fresh.offset[i + 1]; ++k) {
      const long ko = old.find(i, fresh.partner[k]);
      const Vec3 want = ko >= 0 ? old.spring[static_cast<std::size_t>(ko)] : Vec3{};
      EXPECT_EQ(fresh.spring[k].x, want.x);
      EXPECT_EQ(fresh.spring[k].y, want.y);
      EXPECT_EQ(fresh.spring[k].z, want.z);
      (ko >= 0 ? kept : fresh_pairs) += 1;
    }
  EXPECT_GT(kept, 1000u);
  EXPECT_GT(fresh_pairs, 100u);
}

TEST(PairList, MatchesBruteForceForPolydisperseParticles) {
  std::mt19937_64 rng(7);
  std::vector<Vec3> x;
  std::vector<double> r;
  random_spheres(rng, 1500, 2.0, x, r);
  const double skin = 0.0003;
  CellGrid grid;
  grid.build(x, 2 * 0.0012 + skin);
  PairList cells, brute;
  build_pair_list(grid, x, r, skin, cells);
  build_pair_list_brute_force(x, r, skin, brute);
  EXPECT_GT(brute.pairs(), 1000u);
  EXPECT_EQ(pairs_of(cells), pairs_of(brute));
  // Reverse index: every pair appears once under its partner.
  std::size_t rev = 0;
  for (std::uint32_t j = 0; j < x.size(); ++j)
    for (std::uint32_t q = cells.reverse_offset[j]; q < cells.reverse_offset[j + 1]; ++q) {
      EXPECT_EQ(cells.partner[cells.reverse_pair[q]], j);
      EXPECT_EQ(cells.reverse_slot[cells.reverse_pair[q]], q);  // the inverse map
      ++rev;
    }
  EXPECT_EQ(rev, cells.pairs());
  ASSERT_EQ(cells.reverse_slot.size(), cells.pairs());
}

TEST(PairList, SpringsFollowPairsThroughAPermutation) {
  std::vector<Vec3> x{{0, 0, 0}, {0.001, 0, 0}, {0.002, 0, 0}};
  std::vector<double> r{0.0006, 0.0006, 0.0006};
  PairList old;
  build_pair_list_brute_force(x, r, 0.0, old);
  ASSERT_EQ(old.pairs(), 2u);  // (0,1) and (1,2)
  old.spring[old.find(0, 1)] = {1, 2, 3};
  old.spring[old.find(1, 2)] = {4, 5, 6};
  // New slots: new 0 = old 2, new 1 = old 0, new 2 = old 1.
  const std::vector<std::uint32_t> old_of_new{2, 0, 1};
  std::vector<Vec3> xn{x[2], x[0], x[1]};
  PairList fresh;
  build_pair_list_brute_force(xn, r, 0.0, fresh);
  transfer_springs(old, old_of_new, fresh);
  // old (0,1) is new (1,2): same orientation. old (1,2) is new (2,0) -> stored as (0,2): flipped.
  EXPECT_EQ(fresh.spring[fresh.find(1, 2)], (Vec3{1, 2, 3}));
  EXPECT_EQ(fresh.spring[fresh.find(0, 2)], (Vec3{-4, -5, -6}));
}

// A sheared packing with many sticking contacts: a run that rebuilds and re-sorts every few
// steps must give the same trajectory as one that never rebuilds (large skin, no sorting).
TEST(PairList, HistorySurvivesRebuildsAndSorting) {
  auto make = [](double skin, int sort_every) {
    World w = testing::two_material_world(1100, 5e6, 0.3, 0.5, 0.5);
    w.settings.gravity = {0, 0, -9.81};
    w.settings.timestep = 2e-6;
    w.settings.skin = skin;
    w.settings.sort_every_rebuilds = sort_every;
    testing::add_plane(w, {0, 0, 0}, {0, 0, 1});
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j)
        for (int k = 0; k < 3; ++k)
          w.particles.add({0.00201 * i, 0.00201 * j, 0.00101 + 0.00201 * k},
                          {0.2 + 0.05 * u(rng), 0.05 * u(rng), -0.1}, {50 * u(rng), 0, 0}, 0.001,
                          1100, 0);
    return w;
  };
  World many = make(4e-5, 1), none = make(0.02, 0);
  many.run(3000);
  none.run(3000);
  EXPECT_GT(many.rebuilds(), 20u);
  EXPECT_EQ(none.rebuilds(), 1u);
  // Compare by stable id: slot orders differ.
  std::vector<Vec3> a(many.particles.size()), b(none.particles.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    a[many.particles.id[k]] = many.particles.position[k];
    b[none.particles.id[k]] = none.particles.position[k];
  }
  double moved = 0.0, diff = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff = std::max(diff, norm(a[i] - b[i]));
    moved = std::max(moved, std::fabs(a[i].x - 0.00201 * (i / 18)));
  }
  EXPECT_GT(moved, 5e-4);  // things really happened
  EXPECT_LT(diff, 1e-12);  // summation order differs after sorting: round-off only
}

}  // namespace
}  // namespace intrude
