// `intrude run CONFIG.toml [--set k=v ...] [--out DIR]`: settled bed (prepared, or loaded from
// the bed cache when its parameters match), then the two-rod intrusion. Writes force.csv,
// bed.csv, summary.json and the resolved config.toml, each atomically.
#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.hpp"
#include "intrude/analysis/snapshot.hpp"
#include "intrude/core/binary_io.hpp"
#include "intrude/core/version.hpp"
#include "intrude/io/config.hpp"
#include "intrude/io/files.hpp"
#include "intrude/io/progress.hpp"
#include "intrude/io/vtk.hpp"
#include "intrude/scene/bed.hpp"
#include "intrude/scene/intrusion.hpp"
#include "intrude/scene/measure.hpp"

namespace intrude::app {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json stage_json(const StageTimes& t) {
  return {{"neighbor_s", t.neighbor},
          {"particle_contacts_s", t.pair},
          {"wall_and_rod_contacts_s", t.boundary},
          {"integration_s", t.integrate}};
}

json bed_json(const BedStats& s) {
  return {{"steps", s.steps},
          {"simulated_time_s", s.simulated_time},
          {"wall_time_s", s.wall_time},
          {"particle_steps_per_second",
           s.wall_time > 0 ? double(s.particles) * double(s.steps) / s.wall_time : 0.0},
          {"energy_ratio", s.energy_ratio},
          {"packing_fraction", s.packing_fraction},
          {"surface_height_m", s.surface_height},
          {"particles", s.particles},
          {"stage_times", stage_json(s.stage_times)},
          {"patch_steps", s.patch_steps},
          {"patch_particles", s.patch_particles}};
}

BedStats bed_from_json(const json& j) {
  BedStats s;
  s.steps = j.at("steps").get<std::uint64_t>();
  s.simulated_time = j.at("simulated_time_s").get<double>();
  s.wall_time = j.at("wall_time_s").get<double>();
  s.energy_ratio = j.at("energy_ratio").get<double>();
  s.packing_fraction = j.at("packing_fraction").get<double>();
  s.surface_height = j.at("surface_height_m").get<double>();
  s.particles = j.at("particles").get<std::size_t>();
  s.patch_steps = j.value("patch_steps", std::uint64_t{0});  // beds cached before replication
  s.patch_particles = j.value("patch_particles", std::size_t{0});
  return s;
}

// What a checkpoint must match to be resumed: the config, except what cannot change results.
std::string fingerprint(const RunConfig& cfg) {
  json j = without_run_environment(config_to_json(cfg));
  j.erase("output");  // what is written, not what is simulated
  return j.dump();
}

using binary::get;
using binary::get_string;
using binary::put;
using binary::put_string;

// Writes a checkpoint at most every run.checkpoint_interval seconds of wall time.
class Throttle {
 public:
  explicit Throttle(double interval) : interval_(interval), last_(std::chrono::steady_clock::now()) {}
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

constexpr std::uint64_t kBedPartialMagic = 0x32304c5452415042ull;    // "BPARTL02"
constexpr std::uint64_t kIntrusionMagic = 0x31304b43524e5449ull;     // "ITNRCK01"

// Prepares a bed, resuming from `partial` if it holds a checkpoint of the same config, and
// writing one there every run.checkpoint_interval seconds.
BedStats prepare_resumable(const RunConfig& cfg, World& world, const fs::path& partial,
                           ProgressPrinter& progress) {
  const std::string fp = fingerprint(cfg);
  BedResume resume;
  bool resumed = false;
  if (fs::exists(partial)) {
    try {
      std::ifstream in(partial, std::ios::binary);
      std::uint64_t magic = 0;
      get(in, magic);
      if (magic == kBedPartialMagic && get_string(in) == fp) {
        get(in, resume);
        world.load(in);
        resumed = true;
        fmt::print(stderr, "intrude: resuming the bed preparation from {} (t = {:.4f} s)\n",
                   partial.string(), world.time());
      }
    } catch (const std::exception& e) {
      fmt::print(stderr, "intrude: ignoring checkpoint {} ({})\n", partial.string(), e.what());
    }
    if (!resumed) world = make_container(cfg);
  }
  Throttle throttle(cfg.run.checkpoint_interval);
  const BedStats stats = prepare_bed(
      world, cfg, [&](const Progress& p) { progress(p); },
      [&](const World& w, const BedResume& r) {
        if (!throttle.due()) return;
        write_atomically(partial, [&](std::ostream& o) {
          put(o, kBedPartialMagic);
          put_string(o, fp);
          put(o, r);
          w.save(o);
        }, true);
      },
      resumed ? &resume : nullptr);
  progress.finish();
  return stats;
}

// Settled bed: from the cache when a bed with the same parameters exists, else prepared (and
// cached). Returns whether it came from the cache.
bool settled_bed(const RunConfig& cfg, World& world, BedStats& stats, ProgressPrinter& progress,
                 const fs::path& out) {
  const std::string key = bed_cache_key(cfg);
  const fs::path dir = bed_cache_directory(cfg.bed.cache_dir);
  const fs::path bed_file = dir / (key + ".bed"), meta_file = dir / (key + ".json");
  if (cfg.bed.cache && fs::exists(bed_file) && fs::exists(meta_file)) {
    try {
      std::ifstream meta(meta_file);
      const json m = json::parse(meta);
      std::ifstream in(bed_file, std::ios::binary);
      world.load(in);
      stats = bed_from_json(m.at("bed"));
      // Measurements are cheap and depend on settings outside the cache key: redo them.
      const BedMeasurement fresh =
          measure_bed(world.particles, cfg.container, cfg.particles.mean_diameter(),
                      cfg.bed.wall_margin_over_d * cfg.particles.mean_diameter());
      stats.packing_fraction = fresh.packing_fraction;
      stats.surface_height = fresh.surface_height;
      return true;
    } catch (const std::exception& e) {
      fmt::print(stderr, "intrude: cached bed {} unreadable ({}); preparing a new one\n",
                 bed_file.string(), e.what());
      world = make_container(cfg);
    }
  }
  const fs::path partial = cfg.bed.cache ? dir / (key + ".partial") : out / "bed.partial";
  stats = prepare_resumable(cfg, world, partial, progress);
  if (cfg.bed.cache) {
    write_atomically(bed_file, [&](std::ostream& o) { world.save(o); }, true);
    const json m = {{"version", kVersion}, {"key", bed_key_json(cfg)}, {"bed", bed_json(stats)}};
    write_text_atomically(meta_file, m.dump(2) + "\n");
  }
  std::error_code ec;
  fs::remove(partial, ec);
  return false;
}

std::string bed_csv(const World& w) {
  std::string s = "id,x,y,z,radius,density\n";
  const Particles& p = w.particles;
  std::vector<std::uint32_t> slot(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) slot[p.id[k]] = static_cast<std::uint32_t>(k);
  for (std::uint32_t id = 0; id < p.size(); ++id) {
    const std::size_t k = slot[id];
    const double r = p.radius[k];
    const double density = p.mass[k] / (4.0 / 3.0 * 3.14159265358979323846 * r * r * r);
    s += fmt::format("{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", id, p.position[k].x,
                     p.position[k].y, p.position[k].z, r, density);
  }
  return s;
}

// The rods as the snapshot describes them (empty before they exist).
std::vector<RodGeometry> rod_geometry(const World& w, const RunConfig& cfg) {
  std::vector<RodGeometry> rods;
  for (const Body& b : w.bodies)
    if (b.name.rfind("rod", 0) == 0) {
      // Zeroed first: the record is written as raw bytes, padding after the bool included.
      RodGeometry g;
      std::memset(static_cast<void*>(&g), 0, sizeof g);
      g.square = cfg.intruders.shape == IntruderShape::kSquare;
      g.center = b.reference;
      g.width = cfg.intruders.width;
      g.length = cfg.intruders.length;
      rods.push_back(g);
    }
  return rods;
}

void save_snapshot(const fs::path& dir, const World& w, const RunConfig& cfg, double depth,
                   const std::string& label) {
  fs::create_directories(dir);
  const Snapshot s = capture_snapshot(w, depth, label, rod_geometry(w, cfg));
  write_snapshot((dir / (label + ".snap")).string(), s);
  write_particles_vtu((dir / (label + "_particles.vtu")).string(), s);
  write_contacts_vtu((dir / (label + "_contacts.vtu")).string(), s);
  write_rods_vtu((dir / (label + "_rods.vtu")).string(), s);
}

// ParaView series over every snapshot on disk, ordered by simulated time.
void write_snapshot_series(const fs::path& dir) {
  if (!fs::exists(dir)) return;
  std::vector<std::pair<double, std::string>> labels;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".snap")
      labels.push_back({read_snapshot(e.path().string()).time, e.path().stem().string()});
  std::sort(labels.begin(), labels.end());
  for (const char* kind : {"particles", "contacts", "rods"}) {
    std::vector<std::pair<double, std::string>> entries;
    for (const auto& [t, label] : labels) entries.push_back({t, label + "_" + kind + ".vtu"});
    write_pvd((dir / (std::string(kind) + ".pvd")).string(), entries);
  }
}

}  // namespace

int run_command(const RunOptions& o) {
  const RunConfig cfg = load_run_config(o.config, o.overrides);  // validated before any output
  const fs::path out = o.out.empty() ? fs::path("runs") / fs::path(o.config).stem() : fs::path(o.out);
  // Fail now, not after hours of bed preparation, if the output directory cannot be made.
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec || !fs::is_directory(out))
    throw std::runtime_error("cannot create the output directory '" + out.string() + "'" +
                             (ec ? ": " + ec.message() : ""));
  if (cfg.run.threads > 0) omp_set_num_threads(cfg.run.threads);
  const int threads = omp_get_max_threads();

  ProgressPrinter progress(!o.quiet);
  const std::string fp = fingerprint(cfg);
  const fs::path intrusion_ckpt = out / "intrusion.checkpoint";
  World world = make_container(cfg);
  BedStats bed;
  bool cached = false;
  IntrusionState resume_state;
  std::vector<ForceSample> resume_samples;
  bool resumed = false;
  // An interrupted intrusion of the same config resumes from its last checkpoint.
  if (fs::exists(intrusion_ckpt)) {
    try {
      std::ifstream in(intrusion_ckpt, std::ios::binary);
      std::uint64_t magic = 0;
      get(in, magic);
      if (magic == kIntrusionMagic && get_string(in) == fp) {
        get(in, resume_state);
        std::uint64_t ns = 0;
        get(in, ns);
        resume_samples.resize(ns);
        in.read(reinterpret_cast<char*>(resume_samples.data()),
                static_cast<std::streamsize>(ns * sizeof(ForceSample)));
        const json bj = json::parse(get_string(in));
        bed = bed_from_json(bj);
        cached = bj.value("cached", false);
        add_rods(world, cfg);  // placeholders: load() puts them where they were
        world.load(in);
        resumed = true;
        fmt::print(stderr, "intrude: resuming the intrusion from {} (depth {:.2f} mm)\n",
                   intrusion_ckpt.string(), resume_state.prev.depth * 1e3);
      }
    } catch (const std::exception& e) {
      fmt::print(stderr, "intrude: ignoring checkpoint {} ({})\n", intrusion_ckpt.string(), e.what());
    }
    if (!resumed) world = make_container(cfg);
  }
  const fs::path snapshot_dir = out / "snapshots";
  if (!resumed) {
    cached = settled_bed(cfg, world, bed, progress, out);
    write_text_atomically(out / "bed.csv", bed_csv(world));
    if (cfg.output.snapshots) save_snapshot(snapshot_dir, world, cfg, 0.0, "rest");
  }
  if (cfg.bed.packing_fraction > 0.0 && std::fabs(bed.packing_fraction - cfg.bed.packing_fraction) > 0.01)
    fmt::print(stderr,
               "intrude: warning: packing fraction {:.4f} differs from bed.packing_fraction = {} "
               "by more than 0.01; adjust bed.densify_friction (now {}; lower gives denser beds)\n",
               bed.packing_fraction, cfg.bed.packing_fraction, cfg.bed.densify_friction);

  Throttle throttle(cfg.run.checkpoint_interval);
  json bed_for_ckpt = bed_json(bed);
  bed_for_ckpt["cached"] = cached;
  const IntrusionResult res = run_intrusion(
      world, cfg, bed.surface_height, [&](const Progress& p) { progress(p); },
      [&](const World& w, const IntrusionState& st, const std::vector<ForceSample>& samples) {
        if (!throttle.due()) return;
        write_atomically(intrusion_ckpt, [&](std::ostream& os) {
          put(os, kIntrusionMagic);
          put_string(os, fp);
          put(os, st);
          put(os, static_cast<std::uint64_t>(samples.size()));
          os.write(reinterpret_cast<const char*>(samples.data()),
                  static_cast<std::streamsize>(samples.size() * sizeof(ForceSample)));
          put_string(os, bed_for_ckpt.dump());
          w.save(os);
        }, true);
      },
      100, resumed ? &resume_state : nullptr, std::move(resume_samples),
      [&](const World& w, double depth) {
        if (cfg.output.snapshots)
          save_snapshot(snapshot_dir, w, cfg, depth, fmt::format("z{:.2f}cm", depth * 100.0));
      });
  progress.finish();
  if (cfg.output.snapshots) write_snapshot_series(snapshot_dir);
  std::string force_csv =
      "time_s,depth_m,fz_total_N,fx_rod0_N,fy_rod0_N,fz_rod0_N,fx_rod1_N,fy_rod1_N,fz_rod1_N\n";
  for (const ForceSample& smp : res.samples)
    force_csv += fmt::format("{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n",
                             smp.time, smp.depth, smp.fz_total, smp.rod[0].x, smp.rod[0].y,
                             smp.rod[0].z, smp.rod[1].x, smp.rod[1].y, smp.rod[1].z);

  const double n = static_cast<double>(world.particles.size());
  const double pss = res.wall_time > 0 ? n * double(res.steps) / res.wall_time : 0.0;
  json intrusion = {{"steps", res.steps},
                    {"wall_time_s", res.wall_time},
                    {"particle_steps_per_second", pss},
                    {"final_depth_m", res.final_depth},
                    {"stage_times", stage_json(res.stage_times)}};
  json bed_summary = bed_json(bed);
  bed_summary["cached"] = cached;
  bed_summary["packing_fraction_target"] = cfg.bed.packing_fraction;
  bed_summary["cache_key"] = bed_cache_key(cfg);
  const json summary = {{"program", "intrude"},
                        {"version", kVersion},
                        {"work_J", res.work},
                        {"work_above_surface_J", res.work_above_surface},
                        {"peak_force_N", res.peak_force},
                        {"particles", world.particles.size()},
                        {"packing_fraction", bed.packing_fraction},
                        {"surface_height_m", bed.surface_height},
                        {"rod_start_bottom_z_m", res.start_bottom_z},
                        {"steps", res.steps},
                        {"wall_time_s", res.wall_time},
                        {"particle_steps_per_second", pss},
                        {"threads", threads},
                        {"memory_bytes", world.memory_bytes()},
                        {"memory_bytes_per_particle", double(world.memory_bytes()) / n},
                        {"pairs_in_list", world.pair_list().pairs()},
                        {"bed", bed_summary},
                        {"intrusion", intrusion},
                        {"config", config_to_json(cfg)}};
  write_text_atomically(out / "force.csv", force_csv);
  write_text_atomically(out / "config.toml", config_to_toml(cfg));
  write_text_atomically(out / "summary.json", summary.dump(2) + "\n");
  std::error_code rm_ec;
  fs::remove(intrusion_ckpt, rm_ec);  // finished: nothing left to resume

  fmt::print("particles {}  packing fraction {:.4f}  surface {:.2f} mm  bed {}\n",
             world.particles.size(), bed.packing_fraction, bed.surface_height * 1e3,
             cached ? "from cache" : fmt::format("prepared in {:.1f} s", bed.wall_time));
  fmt::print("intrusion to {:.1f} mm: {} steps in {:.1f} s ({:.3g} particle-steps/s, {} threads)\n",
             res.final_depth * 1e3, res.steps, res.wall_time, pss, threads);
  fmt::print("W = {:.6g} J  (above the surface: {:.3g} J)  peak force {:.4g} N\n", res.work,
             res.work_above_surface, res.peak_force);
  fmt::print("results in {}\n", out.string());
  return 0;
}

}  // namespace intrude::app
