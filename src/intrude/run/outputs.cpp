// The output files of `intrude run` and the bed cache entries.
#include "intrude/run/outputs.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <numbers>

#include "intrude/core/binary_io.hpp"
#include "intrude/core/version.hpp"
#include "intrude/io/config.hpp"
#include "intrude/io/files.hpp"
#include "intrude/io/vtk.hpp"
#include "intrude/run/checkpoint.hpp"

namespace intrude {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
constexpr std::uint64_t kBedCacheMagic = 0x3130484343444542ull;  // "BEDCCH01"
}  // namespace

json stage_times_json(const StageTimes& t) {
  return {{"neighbor_s", t.neighbor},
          {"particle_contacts_s", t.pair},
          {"wall_and_rod_contacts_s", t.boundary},
          {"integration_s", t.integrate}};
}

json bed_stats_json(const BedStats& s) {
  return {{"steps", s.steps},
          {"simulated_time_s", s.simulated_time},
          {"wall_time_s", s.wall_time},
          {"particle_steps_per_second",
           s.wall_time > 0 ? double(s.particles) * double(s.steps) / s.wall_time : 0.0},
          {"energy_ratio", s.energy_ratio},
          {"packing_fraction", s.packing_fraction},
          {"surface_height_m", s.surface_height},
          {"particles", s.particles},
          {"stage_times", stage_times_json(s.stage_times)},
          {"patch_steps", s.patch_steps},
          {"patch_particles", s.patch_particles}};
}

BedStats bed_stats_from_json(const json& j) {
  BedStats s;
  s.steps = j.at("steps").get<std::uint64_t>();
  s.simulated_time = j.at("simulated_time_s").get<double>();
  s.wall_time = j.at("wall_time_s").get<double>();
  s.energy_ratio = j.at("energy_ratio").get<double>();
  s.packing_fraction = j.at("packing_fraction").get<double>();
  s.surface_height = j.at("surface_height_m").get<double>();
  s.particles = j.at("particles").get<std::size_t>();
  s.patch_steps = j.value("patch_steps", std::uint64_t{0});
  s.patch_particles = j.value("patch_particles", std::size_t{0});
  return s;
}

std::string force_csv(const std::vector<ForceSample>& samples) {
  std::string s =
      "time_s,depth_m,fz_total_N,fx_rod0_N,fy_rod0_N,fz_rod0_N,fx_rod1_N,fy_rod1_N,fz_rod1_N\n";
  for (const ForceSample& f : samples)
    s += fmt::format("{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", f.time,
                     f.depth, f.fz_total, f.rod[0].x, f.rod[0].y, f.rod[0].z, f.rod[1].x,
                     f.rod[1].y, f.rod[1].z);
  return s;
}

std::string bed_csv(const Particles& p) {
  std::string s = "id,x,y,z,radius,density\n";
  std::vector<std::uint32_t> slot(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) slot[p.id[k]] = static_cast<std::uint32_t>(k);
  for (std::uint32_t id = 0; id < p.size(); ++id) {
    const std::size_t k = slot[id];
    const double r = p.radius[k];
    const double density = p.mass[k] / (4.0 / 3.0 * std::numbers::pi * r * r * r);
    s += fmt::format("{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", id, p.position[k].x,
                     p.position[k].y, p.position[k].z, r, density);
  }
  return s;
}

RunFigures run_figures(const World& world, int threads) {
  RunFigures f{
      world.particles.size(), world.memory_bytes(), world.pair_list().pairs(), threads, {}};
  const ThreadGovernor& g = world.thread_governor();
  for (int t = 1; t <= std::max(threads, 1) && t <= 8; ++t) f.team_steps.push_back(g.steps_at(t));
  f.team_switches = g.switches();
  return f;
}

std::string threads_text(const RunFigures& f) {
  std::string s = fmt::format("{} thread{}", f.threads, f.threads == 1 ? "" : "s");
  std::uint64_t total = 0, fewer = 0;
  for (std::size_t t = 0; t < f.team_steps.size(); ++t) {
    total += f.team_steps[t];
    if (static_cast<int>(t) + 1 < f.threads) fewer += f.team_steps[t];
  }
  if (f.team_switches == 0 || fewer == 0 || total == 0) return s;  // probes only
  std::size_t most = 0;  // the smaller team size that ran most steps
  for (std::size_t t = 0; t + 1 < f.team_steps.size(); ++t)
    if (f.team_steps[t] > f.team_steps[most]) most = t;
  return s + fmt::format(" ({} for {:.0f} % of the steps: the cores were busy)", most + 1,
                         100.0 * static_cast<double>(fewer) / static_cast<double>(total));
}

namespace {

// Steps per team size, keyed by the size ("1", "2", ...).
json team_steps_json(const RunFigures& f) {
  json j = json::object();
  for (std::size_t t = 0; t < f.team_steps.size(); ++t) j[std::to_string(t + 1)] = f.team_steps[t];
  return j;
}

// The bed record of a summary.json: as the cache keeps it, and where it came from.
json bed_summary_json(const RunConfig& cfg, const BedStats& bed, bool bed_cached) {
  json j = bed_stats_json(bed);
  j["cached"] = bed_cached;
  j["packing_fraction_target"] = cfg.bed.packing_fraction;
  j["cache_key"] = bed_cache_key(cfg);
  return j;
}

}  // namespace

json run_summary_json(const RunConfig& cfg, const BedStats& bed, bool bed_cached,
                      const IntrusionResult& res, const RunFigures& f) {
  const double n = static_cast<double>(f.particles);
  const double pss = res.wall_time > 0 ? n * double(res.steps) / res.wall_time : 0.0;
  const json intrusion = {{"steps", res.steps},
                          {"wall_time_s", res.wall_time},
                          {"particle_steps_per_second", pss},
                          {"final_depth_m", res.final_depth},
                          {"stage_times", stage_times_json(res.stage_times)}};
  const json bed_summary = bed_summary_json(cfg, bed, bed_cached);
  return {{"program", "intrude"},
          {"version", kVersion},
          {"work_J", res.work},
          {"work_above_surface_J", res.work_above_surface},
          {"peak_force_N", res.peak_force},
          {"particles", f.particles},
          {"packing_fraction", bed.packing_fraction},
          {"surface_height_m", bed.surface_height},
          {"rod_start_bottom_z_m", res.start_bottom_z},
          {"steps", res.steps},
          {"wall_time_s", res.wall_time},
          {"particle_steps_per_second", pss},
          {"threads", f.threads},
          {"team_steps", team_steps_json(f)},
          {"team_switches", f.team_switches},
          {"memory_bytes", f.memory_bytes},
          {"memory_bytes_per_particle", double(f.memory_bytes) / n},
          {"pairs_in_list", f.pairs_in_list},
          {"bed", bed_summary},
          {"intrusion", intrusion},
          {"config", config_to_json(cfg)}};
}

void write_run_outputs(const fs::path& dir, const RunConfig& cfg, const BedStats& bed,
                       bool bed_cached, const IntrusionResult& res, const RunFigures& figures) {
  write_text_atomically(dir / "force.csv", force_csv(res.samples));
  write_text_atomically(dir / "config.toml", config_to_toml(cfg));
  write_text_atomically(dir / "summary.json",
                        run_summary_json(cfg, bed, bed_cached, res, figures).dump(2) + "\n");
}

std::string body_csv(const BodyRecord& body) {
  std::string s =
      "# force, torque: of the grains on the body (N, N m; torque about the reference point); "
      "work: done by the body on the grains, -integral of (F.v + T.w) dt (J); depth: of the "
      "lowest point below the free surface (m); z up\n"
      "time_s,x_m,y_m,z_m,qw,qx,qy,qz,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s,fx_N,fy_N,"
      "fz_N,tx_N_m,ty_N_m,tz_N_m,depth_m,work_J\n";
  for (const BodySample& b : body.samples)
    s += fmt::format(
        "{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},"
        "{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n",
        b.time, b.position.x, b.position.y, b.position.z, b.orientation.w, b.orientation.x,
        b.orientation.y, b.orientation.z, b.velocity.x, b.velocity.y, b.velocity.z,
        b.angular_velocity.x, b.angular_velocity.y, b.angular_velocity.z, b.force.x, b.force.y,
        b.force.z, b.torque.x, b.torque.y, b.torque.z, b.depth, b.work);
  return s;
}

json bodies_json(const std::vector<BodyRecord>& records) {
  json bodies = json::array();
  for (const BodyRecord& b : records) {
    const BodySample& last = b.samples.back();
    bodies.push_back({{"name", b.name},
                      {"work_J", last.work},
                      {"peak_force_N", b.peak_force},
                      {"max_depth_m", b.max_depth},
                      {"final_depth_m", last.depth},
                      {"final_position_m", {last.position.x, last.position.y, last.position.z}},
                      {"file", "bodies/" + b.name + ".csv"}});
  }
  return bodies;
}

json bodies_summary_json(const RunConfig& cfg, const BedStats& bed, bool bed_cached,
                         const BodiesResult& res, const RunFigures& f) {
  const double n = static_cast<double>(f.particles);
  const double pss = res.wall_time > 0 ? n * double(res.steps) / res.wall_time : 0.0;
  const json bodies = bodies_json(res.bodies);
  const json bed_summary = bed_summary_json(cfg, bed, bed_cached);
  return {{"program", "intrude"},
          {"version", kVersion},
          {"bodies", bodies},
          {"stopped_by", res.stopped_by},
          {"duration_s", res.duration},
          {"particles", f.particles},
          {"packing_fraction", bed.packing_fraction},
          {"surface_height_m", bed.surface_height},
          {"steps", res.steps},
          {"wall_time_s", res.wall_time},
          {"particle_steps_per_second", pss},
          {"threads", f.threads},
          {"team_steps", team_steps_json(f)},
          {"team_switches", f.team_switches},
          {"memory_bytes", f.memory_bytes},
          {"stage_times", stage_times_json(res.stage_times)},
          {"bed", bed_summary},
          {"config", config_to_json(cfg)}};
}

void write_bodies_outputs(const fs::path& dir, const RunConfig& cfg, const BedStats& bed,
                          bool bed_cached, const BodiesResult& res, const RunFigures& figures) {
  fs::create_directories(dir / "bodies");
  for (const BodyRecord& b : res.bodies)
    write_text_atomically(dir / "bodies" / (b.name + ".csv"), body_csv(b));
  write_text_atomically(dir / "config.toml", config_to_toml(cfg));
  write_text_atomically(dir / "summary.json",
                        bodies_summary_json(cfg, bed, bed_cached, res, figures).dump(2) + "\n");
}

BedCacheEntry bed_cache_entry(const RunConfig& cfg) {
  const std::string key = bed_cache_key(cfg);
  const fs::path dir = bed_cache_directory(cfg.bed.cache_dir);
  return {dir / (key + ".bed"), dir / (key + ".json"), dir / (key + ".partial"),
          dir / (key + ".lock")};
}

bool bed_cache_has(const BedCacheEntry& e) { return fs::exists(e.bed) && fs::exists(e.meta); }

BedStats load_cached_bed(const BedCacheEntry& e, const RunConfig& cfg, World& world) {
  json record;
  read_sealed(e.bed, [&](std::istream& in) {
    std::uint64_t magic = 0;
    binary::get(in, magic);
    if (magic != kBedCacheMagic) throw std::runtime_error("not an intrude bed cache entry");
    record = json::parse(binary::get_string(in, 1u << 20));
    world.load(in);
    check_grains(world, cfg, record.at("particles").get<std::size_t>());
    return true;
  });
  json m;
  try {
    std::ifstream meta(e.meta);
    if (!meta) throw std::runtime_error("cannot be read");
    m = json::parse(meta);
    if (m.at("bed") != record) throw std::runtime_error("its bed record differs from the .bed's");
    if (m.at("key") != bed_key_json(cfg))
      throw std::runtime_error("its key differs from the config's bed parameters");
  } catch (const std::exception& ex) {
    throw BadFile(e.meta, ex.what());
  }
  return bed_stats_from_json(record);
}

void store_cached_bed(const BedCacheEntry& e, const RunConfig& cfg, const World& world,
                      const BedStats& stats) {
  const json record = bed_stats_json(stats);
  write_sealed(e.bed, [&](std::ostream& o) {
    binary::put(o, kBedCacheMagic);
    binary::put_string(o, record.dump());
    world.save(o);
  });
  const json m = {{"version", kVersion}, {"key", bed_key_json(cfg)}, {"bed", record}};
  write_text_atomically(e.meta, m.dump(2) + "\n");
}

std::vector<RodGeometry> rod_geometry(const World& world, const RunConfig& cfg, const Rods* rods) {
  std::vector<RodGeometry> out;
  if (!rods) return out;
  for (const std::size_t b : rods->body) {
    // Zeroed first: the record is written as raw bytes, padding after the bool included.
    RodGeometry g;
    std::memset(static_cast<void*>(&g), 0, sizeof g);
    g.square = cfg.intruders.shape == IntruderShape::kSquare;
    g.center = world.bodies[b].reference;
    g.width = cfg.intruders.width;
    g.length = cfg.intruders.length;
    out.push_back(g);
  }
  return out;
}

void save_snapshot(const fs::path& dir, const World& world, const RunConfig& cfg, const Rods* rods,
                   double depth, const std::string& label) {
  fs::create_directories(dir);
  const Snapshot s = capture_snapshot(world, depth, label, rod_geometry(world, cfg, rods));
  write_snapshot((dir / (label + ".snap")).string(), s);
  write_particles_vtu((dir / (label + "_particles.vtu")).string(), s);
  write_contacts_vtu((dir / (label + "_contacts.vtu")).string(), s);
  write_rods_vtu((dir / (label + "_rods.vtu")).string(), s);
}

void save_bodies_surface(const fs::path& dir, const World& world, const PlacedBodies& placed,
                         const std::string& label) {
  fs::create_directories(dir);
  SurfaceTriangles surfaces;
  std::vector<std::int32_t> body_of;
  for (std::size_t k = 0; k < placed.body.size(); ++k) {
    tessellate(world.bodies[placed.body[k]], surfaces);
    body_of.resize(surfaces.triangles.size(), static_cast<std::int32_t>(k));
  }
  write_surfaces_vtu((dir / (label + "_bodies.vtu")).string(), world.time(), surfaces, body_of);
}

void write_snapshot_series(const fs::path& dir) {
  if (!fs::exists(dir)) return;
  std::vector<std::pair<double, std::string>> labels;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".snap") continue;
    try {
      labels.push_back({read_snapshot(e.path().string()).time, e.path().stem().string()});
    } catch (const BadFile& bad) {  // e.g. of an earlier run in this directory, older format
      fmt::print(stderr, "intrude: warning: snapshot left out of the series: {}\n", bad.what());
    }
  }
  std::sort(labels.begin(), labels.end());
  for (const char* kind : {"particles", "contacts", "rods", "bodies"}) {
    std::vector<std::pair<double, std::string>> entries;
    for (const auto& [t, label] : labels)
      if (fs::exists(dir / (label + "_" + kind + ".vtu")))
        entries.push_back({t, label + "_" + kind + ".vtu"});
    if (!entries.empty() || std::string(kind) != "bodies")
      write_pvd((dir / (std::string(kind) + ".pvd")).string(), entries);
  }
}

}  // namespace intrude
