// Cost per particle-step from ~10 k to ~1 M grains, from one settled bed: the bed of a config
// (taken from the bed cache; `intrude run CONFIG` prepares it) is cut to a fraction of its
// container or tiled side by side (the container grows with it), the two rods are added at the
// centre, and a few hundred steps of the intrusion are timed. Tiles meet where the original side
// walls were, so the grains at a seam are at least one diameter apart and nothing overlaps.
//
//   build/bench/scaling/intrude_scaling examples/paper/reduced.toml
//       --layouts 0.3x0.3,0.5x0.5,1x1,2x1,2x2,3x3 --steps 300 --threads 2   (one line)
//
// Prints one row per layout: grains, pairs per grain, wall time, particle-steps/s, the stage
// breakdown and bytes per grain (lists and contact history included), and the same as JSON.
#include <fmt/format.h>
#include <omp.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "intrude/io/config.hpp"
#include "intrude/io/files.hpp"
#include "intrude/run/outputs.hpp"
#include "intrude/scene/intrusion.hpp"

namespace fs = std::filesystem;
using namespace intrude;

namespace {

struct Layout {
  double fx, fy;  // <= 1: cut the container to this fraction; integer > 1: tiles
};

Layout parse_layout(const std::string& s) {
  const auto x = s.find('x');
  if (x == std::string::npos)
    throw CLI::ValidationError("--layouts", "'" + s + "' is not FXxFY (e.g. 2x2)");
  Layout l{std::stod(s.substr(0, x)), std::stod(s.substr(x + 1))};
  for (double f : {l.fx, l.fy})
    if (!(f > 0.0) || (f > 1.0 && f != std::floor(f)))
      throw CLI::ValidationError("--layouts",
                                 "'" + s + "': factors are fractions <= 1 or whole tiles > 1");
  return l;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cost per particle-step against the number of grains (cut or tiled bed)"};
  std::string config;
  std::string layouts = "0.3x0.3,0.5x0.5,1x1,2x1,2x2,3x3";
  int steps = 300, warmup = 50, threads = 0;
  app.add_option("config", config, "run config whose cached bed is used")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--layouts", layouts,
                 "comma-separated FXxFY: fractions <= 1 cut the bed, whole numbers tile it");
  app.add_option("--steps", steps, "timed steps per layout")->check(CLI::PositiveNumber);
  app.add_option("--warmup", warmup, "untimed steps first")->check(CLI::NonNegativeNumber);
  app.add_option("--threads", threads, "OpenMP threads (0: all cores)")
      ->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);
  if (threads > 0) omp_set_num_threads(threads);

  const RunConfig cfg = load_run_config(config);
  const BedCacheEntry entry = bed_cache_entry(cfg);
  const fs::path bed_file = entry.bed;
  if (!bed_cache_has(entry)) {
    fmt::print(stderr, "no cached bed {} for {}: run `intrude run {}` first\n", bed_file.string(),
               config, config);
    return 2;
  }
  World bed = make_container(cfg);
  load_cached_bed(entry, cfg, bed);
  const double lx = cfg.container.size_x, ly = cfg.container.size_y;
  fmt::print(
      "bed {} ({} grains, {:.3g} x {:.3g} m), {} threads, {} steps per layout after {} warm-up\n",
      bed_file.string(), bed.particles.size(), lx, ly, omp_get_max_threads(), steps, warmup);
  fmt::print("{:>9} {:>9} {:>7} {:>8} {:>11} {:>6} {:>6} {:>6} {:>6} {:>7}\n", "layout", "grains",
             "pairs/N", "wall s", "p-steps/s", "pair", "bound", "integ", "neigh", "B/grain");
  nlohmann::json rows = nlohmann::json::array();
  std::stringstream list(layouts);
  std::string item;
  while (std::getline(list, item, ',')) {
    const Layout l = parse_layout(item);
    RunConfig c = cfg;
    c.container.size_x = l.fx * lx;
    c.container.size_y = l.fy * ly;
    World w = make_container(c);
    const int tx = l.fx > 1.0 ? static_cast<int>(l.fx) : 1,
              ty = l.fy > 1.0 ? static_cast<int>(l.fy) : 1;
    const Particles& p = bed.particles;
    for (int a = 0; a < tx; ++a)
      for (int b = 0; b < ty; ++b)
        for (std::size_t i = 0; i < p.size(); ++i) {
          const Vec3 x = p.position[i] + Vec3{a * lx, b * ly, 0.0};
          // Only a cut side drops grains (those reaching past the new wall); grains resting against
          // an original wall overlap it slightly and are kept.
          if ((l.fx < 1.0 && x.x + p.radius[i] > c.container.size_x) ||
              (l.fy < 1.0 && x.y + p.radius[i] > c.container.size_y))
            continue;
          w.particles.add(x, p.velocity[i], p.angular_velocity[i], p.radius[i],
                          cfg.particles.density, p.material[i]);
        }
    add_rods(w, c);
    w.record_pair_forces = false;  // as during an intrusion between snapshots
    w.setup();
    w.run(static_cast<std::uint64_t>(warmup));
    const StageTimes before = w.stage_times();
    const auto t0 = std::chrono::steady_clock::now();
    w.run(static_cast<std::uint64_t>(steps));
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const StageTimes& after = w.stage_times();
    const double n = static_cast<double>(w.particles.size());
    const double pps = n * steps / wall;
    const double pair = after.pair - before.pair, bound = after.boundary - before.boundary,
                 integ = after.integrate - before.integrate,
                 neigh = after.neighbor - before.neighbor;
    const double bytes = static_cast<double>(w.memory_bytes()) / n;
    fmt::print(
        "{:>9} {:>9} {:>7.2f} {:>8.2f} {:>11.4g} {:>5.0f}% {:>5.0f}% {:>5.0f}% {:>5.0f}% "
        "{:>7.0f}\n",
        item, w.particles.size(), w.pair_list().pairs() / n, wall, pps, 100 * pair / wall,
        100 * bound / wall, 100 * integ / wall, 100 * neigh / wall, bytes);
    std::fflush(stdout);
    rows.push_back(
        {{"layout", item},
         {"grains", w.particles.size()},
         {"pairs", w.pair_list().pairs()},
         {"steps", steps},
         {"wall_time_s", wall},
         {"particle_steps_per_second", pps},
         {"ns_per_particle_step", 1e9 / pps},
         {"bytes_per_grain", bytes},
         {"stage_s",
          {{"pair", pair}, {"boundary", bound}, {"integrate", integ}, {"neighbor", neigh}}}});
  }
  fmt::print("{}\n", nlohmann::json{{"threads", omp_get_max_threads()}, {"rows", rows}}.dump());
  return 0;
}
