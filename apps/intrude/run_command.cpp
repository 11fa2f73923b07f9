// `intrude run CONFIG.toml [--set k=v ...] [--out DIR]`: settled bed (prepared, or loaded from
// the bed cache when its parameters match), then the two-rod intrusion. Writes force.csv,
// bed.csv, summary.json and the resolved config.toml, each atomically (the formats, the
// checkpoints and the bed cache are in the library: run/outputs.hpp, run/checkpoint.hpp).
#include <fmt/format.h>
#include <omp.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "commands.hpp"
#include "intrude/io/config.hpp"
#include "intrude/io/files.hpp"
#include "intrude/io/progress.hpp"
#include "intrude/run/checkpoint.hpp"
#include "intrude/run/outputs.hpp"
#include "intrude/scene/bed.hpp"
#include "intrude/scene/bodies.hpp"
#include "intrude/scene/intrusion.hpp"
#include "intrude/scene/measure.hpp"

namespace intrude::app {

namespace fs = std::filesystem;

namespace {

// Writes a checkpoint at most every run.checkpoint_interval seconds of wall time.
class Throttle {
 public:
  explicit Throttle(double interval)
      : interval_(interval), last_(std::chrono::steady_clock::now()) {}
  bool due() {
    if (interval_ <= 0.0) return false;
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_).count() < interval_) return false;
    last_ = now;
    return true;
  }

 private:
  double interval_;
  std::chrono::steady_clock::time_point last_;
};

// Reads a checkpoint with `read` if `path` exists; a file that cannot be read is reported and
// ignored. Returns whether it was resumed.
template <class Read>
bool try_resume(const fs::path& path, Read&& read) {
  if (!fs::exists(path)) return false;
  try {
    std::ifstream in(path, std::ios::binary);
    return read(in);
  } catch (const std::exception& e) {
    fmt::print(stderr, "intrude: ignoring checkpoint {} ({})\n", path.string(), e.what());
    return false;
  }
}

// Prepares a bed, resuming from `partial` if it holds a checkpoint of the same config, and
// writing one there every run.checkpoint_interval seconds.
BedStats prepare_resumable(const RunConfig& cfg, World& world, const fs::path& partial,
                           ProgressPrinter& progress) {
  const std::string fp = run_fingerprint(cfg);
  BedResume resume;
  const bool resumed = try_resume(
      partial, [&](std::istream& in) { return read_bed_checkpoint(in, fp, world, resume); });
  if (resumed)
    fmt::print(stderr, "intrude: resuming the bed preparation from {} (t = {:.4f} s)\n",
               partial.string(), world.time());
  else if (fs::exists(partial))
    world = make_container(cfg);
  Throttle throttle(cfg.run.checkpoint_interval);
  const BedStats stats = prepare_bed(
      world, cfg, [&](const Progress& p) { progress(p); },
      [&](const World& w, const BedResume& r) {
        if (!throttle.due()) return;
        write_atomically(
            partial, [&](std::ostream& o) { write_bed_checkpoint(o, fp, w, r); }, true);
      },
      resumed ? &resume : nullptr);
  progress.finish();
  return stats;
}

// Settled bed: from the cache when a bed with the same parameters exists, else prepared (and
// cached). Returns whether it came from the cache.
bool settled_bed(const RunConfig& cfg, World& world, BedStats& stats, ProgressPrinter& progress,
                 const fs::path& out) {
  const BedCacheEntry entry = bed_cache_entry(cfg);
  if (cfg.bed.cache && bed_cache_has(entry)) {
    try {
      stats = load_cached_bed(entry, world);
      // Measurements are cheap and depend on settings outside the cache key: redo them.
      const BedMeasurement fresh =
          measure_bed(world.particles, cfg.container, cfg.particles.mean_diameter(),
                      cfg.bed.wall_margin_over_d * cfg.particles.mean_diameter());
      stats.packing_fraction = fresh.packing_fraction;
      stats.surface_height = fresh.surface_height;
      return true;
    } catch (const std::exception& e) {
      fmt::print(stderr, "intrude: cached bed {} unreadable ({}); preparing a new one\n",
                 entry.bed.string(), e.what());
      world = make_container(cfg);
    }
  }
  const fs::path partial = cfg.bed.cache ? entry.partial : out / "bed.partial";
  stats = prepare_resumable(cfg, world, partial, progress);
  if (cfg.bed.cache) store_cached_bed(entry, cfg, world, stats);
  std::error_code ec;
  fs::remove(partial, ec);
  return false;
}

fs::path output_directory(const RunOptions& o) {
  const fs::path out =
      o.out.empty() ? fs::path("runs") / fs::path(o.config).stem() : fs::path(o.out);
  // Fail now, not after hours of bed preparation, if the output directory cannot be made.
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec || !fs::is_directory(out))
    throw std::runtime_error("cannot create the output directory '" + out.string() + "'" +
                             (ec ? ": " + ec.message() : ""));
  return out;
}

void warn_about_packing(const RunConfig& cfg, const BedStats& bed) {
  if (cfg.bed.packing_fraction > 0.0 &&
      std::fabs(bed.packing_fraction - cfg.bed.packing_fraction) > 0.01)
    fmt::print(stderr,
               "intrude: warning: packing fraction {:.4f} differs from bed.packing_fraction = {} "
               "by more than 0.01; adjust bed.densify_friction (now {}; lower gives denser beds)\n",
               bed.packing_fraction, cfg.bed.packing_fraction, cfg.bed.densify_friction);
}

// The bed's line of the results, and the run's throughput.
double print_bed(const World& world, const BedStats& bed, bool cached, std::uint64_t steps,
                 double wall_time) {
  fmt::print("particles {}  packing fraction {:.4f}  surface {:.2f} mm  bed {}\n",
             world.particles.size(), bed.packing_fraction, bed.surface_height * 1e3,
             cached ? "from cache" : fmt::format("prepared in {:.1f} s", bed.wall_time));
  return wall_time > 0 ? double(world.particles.size()) * double(steps) / wall_time : 0.0;
}

void print_results(const fs::path& out, const World& world, const BedStats& bed, bool cached,
                   const IntrusionResult& res, int threads) {
  const double pss = print_bed(world, bed, cached, res.steps, res.wall_time);
  fmt::print("intrusion to {:.1f} mm: {} steps in {:.1f} s ({:.3g} particle-steps/s, {} threads)\n",
             res.final_depth * 1e3, res.steps, res.wall_time, pss, threads);
  fmt::print("W = {:.6g} J  (above the surface: {:.3g} J)  peak force {:.4g} N\n", res.work,
             res.work_above_surface, res.peak_force);
  fmt::print("results in {}\n", out.string());
}

void print_bodies_results(const fs::path& out, const World& world, const BedStats& bed, bool cached,
                          const BodiesResult& res, int threads) {
  const double pss = print_bed(world, bed, cached, res.steps, res.wall_time);
  fmt::print(
      "{:.4g} s simulated (stopped by {}): {} steps in {:.1f} s ({:.3g} particle-steps/s, "
      "{} threads)\n",
      res.duration, res.stopped_by, res.steps, res.wall_time, pss, threads);
  for (const BodyRecord& b : res.bodies)
    fmt::print("{}: W = {:.6g} J  peak |F| {:.4g} N  depth {:.2f} mm (deepest {:.2f} mm)\n", b.name,
               b.samples.back().work, b.peak_force, b.samples.back().depth * 1e3,
               b.max_depth * 1e3);
  fmt::print("results in {}\n", out.string());
}

// Places the bodies (add_bodies); a body that cannot start where the config puts it is a config
// error (exit code 2).
PlacedBodies place_bodies(World& world, const RunConfig& cfg, double surface) {
  try {
    return add_bodies(world, cfg, surface);
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    throw ConfigError(what.starts_with("config error") ? what : "config error: " + what);
  }
}

// A run of [[intruders]]: the settled bed, the bodies over it, bodies/NAME.csv; resumed from
// OUT/bodies.checkpoint when one of the same config exists.
int run_bodies_command(const RunConfig& cfg, const fs::path& out, int threads, bool quiet) {
  ProgressPrinter progress(!quiet);
  const fs::path snapshot_dir = out / "snapshots";
  const fs::path ckpt = out / "bodies.checkpoint";
  const std::string fp = run_fingerprint(cfg);
  World world = make_container(cfg);
  CheckpointedBed bed;
  BodiesResume resume;
  PlacedBodies placed;
  const bool resumed = try_resume(ckpt, [&](std::istream& in) {
    if (!read_bodies_checkpoint(in, fp, resume, bed)) return false;
    placed =
        add_bodies(world, cfg, bed.stats.surface_height, &resume.placed, resume.state.start_time);
    world.load(in);
    return true;
  });
  if (resumed) {
    fmt::print(stderr, "intrude: resuming the bodies from {} (t = {:.4f} s)\n", ckpt.string(),
               world.time() - resume.state.start_time);
  } else {
    world = make_container(cfg);
    {  // what can be checked before the bed: footprints, motions, bodies inside each other
      World empty = make_container(cfg);
      empty.setup();
      place_bodies(empty, cfg, 0.5 * cfg.container.fill_height);
    }
    bed.cached = settled_bed(cfg, world, bed.stats, progress, out);
    placed = place_bodies(world, cfg, bed.stats.surface_height);  // clear of every grain
    write_text_atomically(out / "bed.csv", bed_csv(world.particles));
    if (cfg.output.snapshots) save_snapshot(snapshot_dir, world, cfg, nullptr, 0.0, "rest");
  }
  warn_about_packing(cfg, bed.stats);
  Throttle throttle(cfg.run.checkpoint_interval);
  const BodiesResult res = run_bodies(
      world, cfg, placed, bed.stats.surface_height, [&](const Progress& p) { progress(p); },
      [&](const World& w, double depth, const std::string& label) {
        if (!cfg.output.snapshots) return;
        save_snapshot(snapshot_dir, w, cfg, nullptr, depth, label);
        save_bodies_surface(snapshot_dir, w, placed, label);
      },
      [&](const World& w, const BodiesResume& now) {
        if (!throttle.due()) return;
        write_atomically(
            ckpt, [&](std::ostream& os) { write_bodies_checkpoint(os, fp, w, now, bed); }, true);
      },
      100, resumed ? &resume : nullptr);
  progress.finish();
  if (cfg.output.snapshots) {
    const double depth = res.bodies.front().samples.back().depth;
    save_snapshot(snapshot_dir, world, cfg, nullptr, depth, "end");
    save_bodies_surface(snapshot_dir, world, placed, "end");
    write_snapshot_series(snapshot_dir);
  }
  write_bodies_outputs(out, cfg, bed.stats, bed.cached, res, run_figures(world, threads));
  std::error_code rm_ec;
  fs::remove(ckpt, rm_ec);  // finished: nothing left to resume
  print_bodies_results(out, world, bed.stats, bed.cached, res, threads);
  return 0;
}

}  // namespace

int run_command(const RunOptions& o) {
  const RunConfig cfg = load_run_config(o.config, o.overrides);  // validated before any output
  const fs::path out = output_directory(o);
  if (cfg.run.threads > 0) omp_set_num_threads(cfg.run.threads);
  const int threads = omp_get_max_threads();
  if (!cfg.bodies.empty()) return run_bodies_command(cfg, out, threads, o.quiet);

  ProgressPrinter progress(!o.quiet);
  const std::string fp = run_fingerprint(cfg);
  const fs::path intrusion_ckpt = out / "intrusion.checkpoint";
  const fs::path snapshot_dir = out / "snapshots";

  // An interrupted intrusion of the same config resumes from its last checkpoint; its world
  // gets placeholder rods that World::load overwrites.
  World world = make_container(cfg);
  Rods rods;
  IntrusionResume resume;
  CheckpointedBed bed;
  const bool resumed = try_resume(intrusion_ckpt, [&](std::istream& in) {
    rods = add_rods(world, cfg);
    return read_intrusion_checkpoint(in, fp, world, resume, bed);
  });
  if (resumed) {
    fmt::print(stderr, "intrude: resuming the intrusion from {} (depth {:.2f} mm)\n",
               intrusion_ckpt.string(), resume.state.prev.depth * 1e3);
  } else {
    world = make_container(cfg);
    bed.cached = settled_bed(cfg, world, bed.stats, progress, out);
    write_text_atomically(out / "bed.csv", bed_csv(world.particles));
    if (cfg.output.snapshots) save_snapshot(snapshot_dir, world, cfg, nullptr, 0.0, "rest");
    rods = add_rods(world, cfg);
  }
  warn_about_packing(cfg, bed.stats);

  Throttle throttle(cfg.run.checkpoint_interval);
  const IntrusionResult res = run_intrusion(
      world, cfg, rods, bed.stats.surface_height, [&](const Progress& p) { progress(p); },
      [&](const World& w, const IntrusionState& st, const std::vector<ForceSample>& samples) {
        if (!throttle.due()) return;
        write_atomically(
            intrusion_ckpt,
            [&](std::ostream& os) { write_intrusion_checkpoint(os, fp, w, st, samples, bed); },
            true);
      },
      100, resumed ? &resume : nullptr,
      [&](const World& w, double depth) {
        if (cfg.output.snapshots)
          save_snapshot(snapshot_dir, w, cfg, &rods, depth,
                        fmt::format("z{:.2f}cm", depth * 100.0));
      });
  progress.finish();
  if (cfg.output.snapshots) write_snapshot_series(snapshot_dir);
  write_run_outputs(out, cfg, bed.stats, bed.cached, res, run_figures(world, threads));
  std::error_code rm_ec;
  fs::remove(intrusion_ckpt, rm_ec);  // finished: nothing left to resume
  print_results(out, world, bed.stats, bed.cached, res, threads);
  return 0;
}

}  // namespace intrude::app
