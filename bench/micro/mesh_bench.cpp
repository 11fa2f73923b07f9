// closest() of a 10^4- and a 10^5-triangle mesh rod (a box with each face split n x n x 2)
// against the analytic Prism it stands for, for points within a grain's reach of the
// surface (outside, as grains are). Items are queries; the counters give the index's size.
#include <benchmark/benchmark.h>

#include <map>
#include <random>
#include <vector>

#include "intrude/boundary/mesh.hpp"
#include "intrude/boundary/shapes.hpp"

namespace intrude {
namespace {

const Vec3 kHalf{0.025, 0.0025, 0.0025};  // the paper's square rod: 5 cm x 5 mm x 5 mm
constexpr double kReach = 0.0035;         // 6 mm grains: radius + a skin

// Points at a distance in (0, reach] outside the rod, the same for both benchmarks.
const std::vector<Vec3>& near_points() {
  static const std::vector<Vec3> points = [] {
    const Prism prism{{0, 0, 0}, kHalf};
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<Vec3> p;
    while (p.size() < 4096) {
      const Vec3 x{(kHalf.x + kReach) * u(rng), (kHalf.y + kReach) * u(rng),
                   (kHalf.z + kReach) * u(rng)};
      const double d = prism.closest(x).distance;
      if (d > 0.0 && d <= kReach) p.push_back(x);
    }
    return p;
  }();
  return points;
}

void BM_PrismClosest(benchmark::State& state) {
  const Prism prism{{0, 0, 0}, kHalf};
  const std::vector<Vec3>& pts = near_points();
  for (auto _ : state)
    for (const Vec3& x : pts) benchmark::DoNotOptimize(prism.closest(x));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(pts.size()));
}
BENCHMARK(BM_PrismClosest);

// state.range(0): divisions of each face (29: 10092 triangles; 91: 99372).
void BM_MeshClosest(benchmark::State& state) {
  static std::map<std::int64_t, TriangleMesh> meshes;
  auto it = meshes.find(state.range(0));
  if (it == meshes.end()) {
    TriangleMesh m = make_box_mesh(kHalf, static_cast<int>(state.range(0)));
    m.prepare(kReach);
    it = meshes.emplace(state.range(0), std::move(m)).first;
  }
  const TriangleMesh& mesh = it->second;
  const std::vector<Vec3>& pts = near_points();
  for (auto _ : state)
    for (const Vec3& x : pts) benchmark::DoNotOptimize(mesh.closest(x));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(pts.size()));
  const MeshGridStats s = mesh.grid_stats();
  state.counters["triangles"] = static_cast<double>(mesh.triangle_count());
  state.counters["cells"] = static_cast<double>(s.cells[0]) * s.cells[1] * s.cells[2];
  state.counters["seeded_cells"] = static_cast<double>(s.seeded_cells);
  state.counters["tree_nodes"] = static_cast<double>(s.tree_nodes);
}
BENCHMARK(BM_MeshClosest)->Arg(29)->Arg(91);

}  // namespace
}  // namespace intrude
