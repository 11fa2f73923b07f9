// Google Benchmark micro-benchmarks of the hot parts: the contact kernel, the neighbour-list
// build, a full force pass and a whole step on a poured bed. Items are contacts or particles;
// run with --benchmark_out=FILE --benchmark_out_format=json to keep figures in bench/results/.
#include <benchmark/benchmark.h>

#include <map>
#include <random>

#include "intrude/contact/hertz_history.hpp"
#include "intrude/io/config.hpp"
#include "intrude/neighbor/pair_list.hpp"
#include "intrude/scene/bed.hpp"

namespace intrude {
namespace {

void BM_HertzKernel(benchmark::State& state) {
  const PairParams p = make_pair_params({"a", 1100, 5e6, 0.3}, {"a", 1100, 5e6, 0.3}, 0.2, 0.5);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  const int n = 1024;
  std::vector<ContactGeometry> g(n);
  std::vector<ContactKinematics> k(n);
  std::vector<Vec3> spring(n);
  for (int i = 0; i < n; ++i) {
    Vec3 nn{u(rng), u(rng), u(rng)};
    nn *= 1.0 / norm(nn);
    g[i] = {nn, 1e-5 * (1.5 + u(rng)), 5e-4, 2.3e-6, 1e-3, 1e-3};
    k[i] = {{u(rng), u(rng), u(rng)}, {10 * u(rng), 0, 0}, {0, 10 * u(rng), 0}};
  }
  for (auto _ : state) {
    for (int i = 0; i < n; ++i) {
      const ContactForce f = hertz_history(p, g[i], k[i], spring[i], 5e-6);
      benchmark::DoNotOptimize(f);
    }
  }
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_HertzKernel);

// A poured, settled-ish bed of 6 mm grains (state.range(0) grains), shared by the benchmarks.
World& bed(std::int64_t n) {
  static std::map<std::int64_t, World> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  const RunConfig cfg = parse_run_config(
      "", "bench",
      {"particles.diameter=0.006", "container.size=[0.12, 0.10]", "container.fill_height=0.08",
       "intruders.depth=0.05", "bed.cache=false", "bed.particle_count=" + std::to_string(n)});
  World w = make_container(cfg);
  insert_particles(w, cfg, static_cast<std::uint64_t>(n));
  w.setup();
  w.run(20000);  // fallen and mostly at rest: a dense contact network
  return cache.emplace(n, std::move(w)).first->second;
}

void BM_NeighborBuild(benchmark::State& state) {
  World& w = bed(state.range(0));
  CellGrid grid;
  PairList list;
  for (auto _ : state) {
    grid.build(w.particles.position, 2 * 0.003 + w.settings.skin);
    build_pair_list(grid, w.particles.position, w.particles.radius, w.settings.skin, list);
    benchmark::DoNotOptimize(list.partner.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["pairs"] = static_cast<double>(list.pairs());
}
BENCHMARK(BM_NeighborBuild)->Arg(5000)->Unit(benchmark::kMillisecond);

// A whole step, with the time of each stage (the World's own stage clocks) per particle-step:
// pair = contact kernel + the fixed-order force reduction, boundary = walls, integrate = kicks
// and drift, neighbor = rebuilds.
void BM_Step(benchmark::State& state) {
  World& w = bed(state.range(0));
  const StageTimes t0 = w.stage_times();
  for (auto _ : state) w.step();
  state.SetItemsProcessed(state.iterations() * state.range(0));  // particle-steps
  const StageTimes& t = w.stage_times();
  const double ps = static_cast<double>(state.iterations()) * static_cast<double>(state.range(0));
  state.counters["pair_ns"] = 1e9 * (t.pair - t0.pair) / ps;
  state.counters["boundary_ns"] = 1e9 * (t.boundary - t0.boundary) / ps;
  state.counters["integrate_ns"] = 1e9 * (t.integrate - t0.integrate) / ps;
  state.counters["neighbor_ns"] = 1e9 * (t.neighbor - t0.neighbor) / ps;
}
BENCHMARK(BM_Step)->Arg(5000)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace intrude

BENCHMARK_MAIN();
