// What `intrude run` writes: force.csv, bed.csv, summary.json, the resolved config.toml, the
// bed cache entries (<key>.bed and <key>.json) and the snapshots. The text formats are fixed
// here once; the run command only decides when to write them.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "intrude/analysis/snapshot.hpp"
#include "intrude/core/atomic_file.hpp"
#include "intrude/scene/bed.hpp"
#include "intrude/scene/bodies.hpp"
#include "intrude/scene/intrusion.hpp"

namespace intrude {

nlohmann::json stage_times_json(const StageTimes& t);

// The bed record of summary.json, the bed cache's <key>.json and the intrusion checkpoint.
nlohmann::json bed_stats_json(const BedStats& s);
// Reads what bed_stats_json wrote (stage times are not read back; patch fields default to 0 in
// bed records without replication, which do not carry them).
BedStats bed_stats_from_json(const nlohmann::json& j);

// force.csv: a header line, then one line per sample (%.9g).
std::string force_csv(const std::vector<ForceSample>& samples);
// bed.csv: id,x,y,z,radius,density of every grain in id order (%.17g: exact).
std::string bed_csv(const Particles& p);

// Everything summary.json holds besides what the arguments give directly.
struct RunFigures {
  std::size_t particles = 0;
  std::size_t memory_bytes = 0;
  std::size_t pairs_in_list = 0;
  int threads = 0;
  // Steps this process's world ran at each team size (index 0: 1 thread; sim/thread_governor.hpp),
  // bed preparation included when the run prepared its bed.
  std::vector<std::uint64_t> team_steps;
  std::uint64_t team_switches = 0;  // times the team size was changed (not counting probes)
};
// "2 threads", or when the team size was changed, with the share of the steps that ran on
// fewer: "2 threads (1 for 93 % of the steps: the cores were busy)".
std::string threads_text(const RunFigures& f);
RunFigures run_figures(const World& world, int threads);

// summary.json of a finished run.
nlohmann::json run_summary_json(const RunConfig& cfg, const BedStats& bed, bool bed_cached,
                                const IntrusionResult& res, const RunFigures& figures);

// Writes force.csv, config.toml and then summary.json (last: a run is finished when its
// summary.json exists), each atomically.
void write_run_outputs(const std::filesystem::path& dir, const RunConfig& cfg, const BedStats& bed,
                       bool bed_cached, const IntrusionResult& res, const RunFigures& figures);

// bodies/NAME.csv of a run of [[intruders]]: a comment line with the sign convention, a header,
// one line per sample (%.9g; orientation as a quaternion).
std::string body_csv(const BodyRecord& body);
// summary.json of a run of [[intruders]]: per body its work, peak force, depth; the bed; the
// config.
// The per-body entries of a summary.json: name, work, peak force, depths, final position, file.
nlohmann::json bodies_json(const std::vector<BodyRecord>& bodies);
nlohmann::json bodies_summary_json(const RunConfig& cfg, const BedStats& bed, bool bed_cached,
                                   const BodiesResult& res, const RunFigures& figures);
// Writes bodies/NAME.csv for every body, config.toml and then summary.json, atomically.
void write_bodies_outputs(const std::filesystem::path& dir, const RunConfig& cfg,
                          const BedStats& bed, bool bed_cached, const BodiesResult& res,
                          const RunFigures& figures);

// A bed cache entry: the settled world with its bed record (<key>.bed, sealed by a checksum:
// u64 "BEDCCH01" | string bed record (JSON) | World::save) and its metadata for readers
// (<key>.json: version, the key's material and the same bed record). <key>.lock is held by the
// process that loads or prepares the bed (FileLock, io/files.hpp).
struct BedCacheEntry {
  // <key>.bed, <key>.json, <key>.partial, <key>.lock
  std::filesystem::path bed, meta, partial, lock;
};
BedCacheEntry bed_cache_entry(const RunConfig& cfg);
bool bed_cache_has(const BedCacheEntry& e);
// Loads the world and the bed record. Throws BadFile (core/atomic_file.hpp) naming the file
// that fails: a bad checksum, a damaged state (World::load), grains other than the config's
// (check_grains), a .json that is unreadable or differs from the .bed's record or key.
BedStats load_cached_bed(const BedCacheEntry& e, const RunConfig& cfg, World& world);
void store_cached_bed(const BedCacheEntry& e, const RunConfig& cfg, const World& world,
                      const BedStats& stats);

// The rods of `world` as a snapshot describes them.
std::vector<RodGeometry> rod_geometry(const World& world, const RunConfig& cfg, const Rods* rods);
// <label>.snap and its particles, contacts and rods .vtu files in `dir`.
void save_snapshot(const std::filesystem::path& dir, const World& world, const RunConfig& cfg,
                   const Rods* rods, double depth, const std::string& label);
// <label>_bodies.vtu: the surfaces of the bodies `placed` at their current pose.
void save_bodies_surface(const std::filesystem::path& dir, const World& world,
                         const PlacedBodies& placed, const std::string& label);
// particles.pvd, contacts.pvd, rods.pvd (and bodies.pvd where there are body surfaces) over
// every snapshot in `dir`, ordered by time (a snapshot that fails read_snapshot is left out,
// with a warning on stderr).
void write_snapshot_series(const std::filesystem::path& dir);

}  // namespace intrude
