// `intrude rft CONFIG.toml [--set k=v ...] [--out DIR]`: the force and torque resistive force
// theory predicts on the config's bodies along their motion (rft/predict.hpp), written as a DEM
// run of bodies writes them: bodies/NAME.csv, summary.json, config.toml.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "intrude/core/version.hpp"
#include "intrude/io/config.hpp"
#include "intrude/io/files.hpp"
#include "intrude/rft/predict.hpp"
#include "intrude/run/outputs.hpp"
#include "intrude/scene/bed.hpp"
#include "intrude/scene/measure.hpp"

namespace intrude::app {

namespace fs = std::filesystem;

namespace {

// The scale of the medium must be given: rft.zeta, or for agarwal2023 mu_int and rho_c.
void check_medium(const RunConfig& cfg) {
  const RftSpec& r = cfg.rft;
  if (r.zeta > 0.0) return;
  if (r.model == RftModel::kAgarwal2023 && r.internal_friction > 0.0 && r.critical_density > 0.0)
    return;
  throw ConfigError(
      r.model == RftModel::kLi2013
          ? "config error: rft.zeta = 0: `intrude rft` needs the medium's scale, a number > 0 "
            "(N/m^3: the stress per depth on a horizontal plate pushed down; docs/rft.md says "
            "how to measure it)"
          : "config error: rft.zeta = 0: agarwal2023 needs rft.zeta > 0, or both "
            "rft.internal_friction > 0 and rft.critical_density > 0 (kg/m^3)");
}

// The free surface: rft.surface_height, else that of this config's cached bed (measured as
// `intrude run` measures it), else the fill height.
double free_surface(const RunConfig& cfg, std::string& source) {
  if (cfg.rft.surface_height > 0.0) {
    source = "rft.surface_height";
    return cfg.rft.surface_height;
  }
  const BedCacheEntry entry = bed_cache_entry(cfg);
  if (cfg.bed.cache && bed_cache_has(entry)) {
    World world = make_container(cfg);
    load_cached_bed(entry, cfg, world);
    source = "the cached bed " + entry.bed.string();
    return measure_bed(world.particles, cfg.container, cfg.particles.mean_diameter(),
                       cfg.bed.wall_margin_over_d * cfg.particles.mean_diameter())
        .surface_height;
  }
  source = "container.fill_height (no cached bed of this config)";
  return cfg.container.fill_height;
}

nlohmann::json summary_json(const RunConfig& cfg, const rft::Prediction& p, const rft::Medium& m,
                            const std::string& surface_source) {
  double total = 0.0;
  for (const BodyRecord& b : p.bodies) total += b.samples.back().work;
  return {{"program", "intrude rft"},
          {"version", kVersion},
          {"model", rft::model_name(m.model)},
          {"scale_N_m3", m.scale},
          {"zeta_N_m3", cfg.rft.zeta},
          {"surface_height_m", m.surface_height},
          {"surface_from", surface_source},
          {"bodies", bodies_json(p.bodies)},
          {"total_work_J", total},
          {"stopped_by", p.stopped_by},
          {"steps", p.steps},
          {"duration_s", p.duration},
          {"max_elements", p.elements},
          {"wall_time_s", p.wall_time}};
}

}  // namespace

int rft_command(const RunOptions& o) {
  const RunConfig cfg = load_run_config(o.config, o.overrides);
  check_medium(cfg);
  const bool no_end = !cfg.bodies.empty() && cfg.run.duration <= 0.0 &&
                      std::all_of(cfg.bodies.begin(), cfg.bodies.end(),
                                  [](const BodySpec& b) { return b.depth <= 0.0; });
  if (no_end)
    throw ConfigError(
        "config error: no body has a depth and run.duration = 0: the RFT motion "
        "would never end");
  std::string surface_source;
  const double surface = free_surface(cfg, surface_source);
  rft::RftBodies rb;
  try {
    rb = rft::rft_bodies(cfg, surface);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(e.what());
  }
  const fs::path out = o.out.empty()
                           ? fs::path("runs") / (fs::path(o.config).stem().string() + "-rft")
                           : fs::path(o.out);
  FileLock lock;
  locked_output_directory(out, lock);
  fs::create_directories(out / "bodies");
  const rft::Prediction p = rft::predict(cfg, rb, surface);
  // The medium as reported (its surface friction, per body in 3D-RFT, is not part of it).
  const rft::Medium medium = rft::medium_of(cfg, surface, 0.0);
  for (const BodyRecord& b : p.bodies)
    write_text_atomically(out / "bodies" / (b.name + ".csv"), body_csv(b));
  write_text_atomically(out / "config.toml", config_to_toml(cfg));
  write_text_atomically(out / "summary.json",
                        summary_json(cfg, p, medium, surface_source).dump(2) + "\n");
  if (!o.quiet) {
    fmt::print("RFT {} (scale {:.4g} N/m^3), free surface {:.2f} mm from {}\n",
               rft::model_name(medium.model), medium.scale, surface * 1e3, surface_source);
    fmt::print("{} steps of {:.3g} s ({:.4g} s, stopped by {}), up to {} elements, {:.2f} s\n",
               p.steps, p.duration / std::max<double>(1.0, double(p.steps)), p.duration,
               p.stopped_by, p.elements, p.wall_time);
    double total = 0.0;
    for (const BodyRecord& b : p.bodies) {
      total += b.samples.back().work;
      fmt::print("{}: W = {:.6g} J  peak |F| {:.4g} N  depth {:.2f} mm\n", b.name,
                 b.samples.back().work, b.peak_force, b.samples.back().depth * 1e3);
    }
    fmt::print("total W = {:.6g} J\nresults in {}\n", total, out.string());
  }
  return 0;
}

}  // namespace intrude::app
