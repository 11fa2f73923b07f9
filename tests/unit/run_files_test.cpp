// The files of `intrude run` without the binary: the bed and intrusion checkpoints (written,
// read back into an equal world, refused for another config, an error when truncated), the
// checkpoint layout on disk, force.csv and bed.csv text, summary.json and the bed cache entry.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "../support/tiny_bed.hpp"
#include "intrude/core/binary_io.hpp"
#include "intrude/io/config.hpp"
#include "intrude/run/checkpoint.hpp"
#include "intrude/run/outputs.hpp"

namespace intrude {
namespace {

namespace fs = std::filesystem;

using testing::poured;
using testing::tiny_config;

// A resume as a densifying preparation (2 phases) would write it, in its second phase; the reads
// below allow phases up to 2.
BedResume some_bed_resume() {
  BedResume r;
  r.phase = 1;
  r.phase_start_time = 0.25;
  r.fall_time = 0.125;
  r.wall_time_before = 3.5;
  r.patch_steps = 7;
  r.patch_particles = 11;
  r.patch_time = 0.5;
  return r;
}

BedStats some_bed_stats() {
  BedStats s;
  s.steps = 1234;
  s.simulated_time = 0.5;
  s.wall_time = 2.0;
  s.energy_ratio = 1e-5;
  s.packing_fraction = 0.61;
  s.surface_height = 0.0395;
  s.particles = 300;
  s.patch_steps = 99;
  s.patch_particles = 42;
  return s;
}

void expect_same_bed_stats(const BedStats& a, const BedStats& b) {
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.simulated_time, b.simulated_time);
  EXPECT_EQ(a.wall_time, b.wall_time);
  EXPECT_EQ(a.energy_ratio, b.energy_ratio);
  EXPECT_EQ(a.packing_fraction, b.packing_fraction);
  EXPECT_EQ(a.surface_height, b.surface_height);
  EXPECT_EQ(a.particles, b.particles);
  EXPECT_EQ(a.patch_steps, b.patch_steps);
  EXPECT_EQ(a.patch_particles, b.patch_particles);
}

// An intrusion checkpoint of a world with rods, a few samples and a state.
struct IntrusionFixture {
  RunConfig cfg = tiny_config();
  World world = poured(cfg, 200);
  Rods rods;
  IntrusionState state;
  std::vector<ForceSample> samples;
  CheckpointedBed bed{some_bed_stats(), true};
  IntrusionFixture() {
    rods = add_rods(world, cfg);
    world.run(50);
    state.step = 50;
    state.steps = 4000;
    state.depth0 = -1e-3;
    state.start_bottom_z = rods.bottom_z;
    state.work = 0.125;
    state.peak_force = 2.5;
    for (int k = 0; k < 3; ++k)
      samples.push_back({1e-5 * k,
                         -1e-3 + 1e-5 * k,
                         0.5 * k,
                         {Vec3{0.1 * k, 0.2, 0.3}, Vec3{0.4, 0.5 * k, 0.6}}});
    state.prev = samples.back();
  }
  std::string bytes(const std::string& fingerprint) const {
    std::stringstream out;
    write_intrusion_checkpoint(out, fingerprint, world, state, samples, bed);
    return out.str();
  }
};

TEST(BedCheckpoint, ReadsBackTheWorldAndWhereThePreparationStood) {
  const RunConfig cfg = tiny_config();
  const World a = poured(cfg, 300);
  const std::string fp = run_fingerprint(cfg);
  std::stringstream buf;
  write_bed_checkpoint(buf, fp, a, some_bed_resume());

  World b = make_container(cfg);
  BedResume r;
  ASSERT_TRUE(read_bed_checkpoint(buf, fp, b, r, 2));
  EXPECT_EQ(a.state_checksum(), b.state_checksum());
  EXPECT_EQ(r.phase, 1);
  EXPECT_EQ(r.phase_start_time, 0.25);
  EXPECT_EQ(r.fall_time, 0.125);
  EXPECT_EQ(r.wall_time_before, 3.5);
  EXPECT_EQ(r.patch_steps, 7u);
  EXPECT_EQ(r.patch_particles, 11u);
  EXPECT_EQ(r.patch_time, 0.5);
}

TEST(BedCheckpoint, AnotherConfigOrKindIsNotResumed) {
  const RunConfig cfg = tiny_config();
  const World a = poured(cfg, 10);
  std::stringstream buf;
  write_bed_checkpoint(buf, run_fingerprint(cfg), a, some_bed_resume());
  const std::string bytes = buf.str();

  World b = make_container(cfg);
  BedResume r;
  std::stringstream other(bytes);
  EXPECT_FALSE(read_bed_checkpoint(other, run_fingerprint(tiny_config({"bed.seed=2"})), b, r, 2));
  EXPECT_EQ(b.particles.size(), 0u);
  std::stringstream intrusion(bytes);
  IntrusionResume ir;
  CheckpointedBed bed;
  EXPECT_FALSE(read_intrusion_checkpoint(intrusion, run_fingerprint(cfg), b, ir, bed));
}

TEST(BedCheckpoint, EveryTruncationIsAnError) {
  const RunConfig cfg = tiny_config();
  const World a = poured(cfg, 10);
  const std::string fp = run_fingerprint(cfg);
  std::stringstream buf;
  write_bed_checkpoint(buf, fp, a, some_bed_resume());
  const std::string bytes = buf.str();
  // Every cut inside the header and the resume record, then cuts spread over the world.
  const std::size_t head = 8 + 8 + fp.size() + sizeof(BedResume);
  std::vector<std::size_t> cuts{bytes.size() - 1};
  for (std::size_t n = 0; n < bytes.size(); n += n < head + 16 ? 1 : 97) cuts.push_back(n);
  for (const std::size_t n : cuts) {
    std::stringstream cut(bytes.substr(0, n));
    World b = make_container(cfg);
    BedResume r;
    EXPECT_THROW(read_bed_checkpoint(cut, fp, b, r, 2), std::runtime_error)
        << n << " of " << bytes.size();
  }
}

// The layout of the file is fixed (existing checkpoints must stay readable): read it by hand.
TEST(BedCheckpoint, LayoutOnDisk) {
  const RunConfig cfg = tiny_config();
  const World a = poured(cfg, 10);
  std::stringstream buf;
  write_bed_checkpoint(buf, "fp", a, some_bed_resume());
  std::uint64_t magic = 0;
  binary::get(buf, magic);
  EXPECT_EQ(magic, 0x32304c5452415042ull);
  char text[9] = {};
  std::memcpy(text, &magic, 8);
  EXPECT_STREQ(text, "BPARTL02");
  EXPECT_EQ(binary::get_string(buf), "fp");
  BedResume r;
  binary::get(buf, r);
  EXPECT_EQ(r.patch_time, 0.5);
  std::stringstream world_only;
  a.save(world_only);
  EXPECT_EQ(buf.str().substr(static_cast<std::size_t>(buf.tellg())), world_only.str());
}

TEST(IntrusionCheckpoint, ReadsBackStateSamplesBedAndWorld) {
  const IntrusionFixture f;
  const std::string fp = run_fingerprint(f.cfg);
  std::stringstream in(f.bytes(fp));
  World b = make_container(f.cfg);
  add_rods(b, f.cfg);  // placeholders
  IntrusionResume r;
  CheckpointedBed bed;
  ASSERT_TRUE(read_intrusion_checkpoint(in, fp, b, r, bed));
  EXPECT_EQ(f.world.state_checksum(), b.state_checksum());
  EXPECT_EQ(std::memcmp(&r.state, &f.state, sizeof(IntrusionState)), 0);
  ASSERT_EQ(r.samples.size(), f.samples.size());
  EXPECT_EQ(std::memcmp(r.samples.data(), f.samples.data(), f.samples.size() * sizeof(ForceSample)),
            0);
  expect_same_bed_stats(bed.stats, f.bed.stats);
  EXPECT_TRUE(bed.cached);
  // A resumed world steps on exactly as the original.
  World a = f.world;
  a.run(100);
  b.run(100);
  EXPECT_EQ(a.state_checksum(), b.state_checksum());
}

TEST(IntrusionCheckpoint, AnotherConfigIsNotResumedAndTruncationIsAnError) {
  const IntrusionFixture f;
  const std::string fp = run_fingerprint(f.cfg);
  const std::string bytes = f.bytes(fp);
  {
    std::stringstream in(bytes);
    World b = make_container(f.cfg);
    IntrusionResume r;
    CheckpointedBed bed;
    EXPECT_FALSE(read_intrusion_checkpoint(in, run_fingerprint(tiny_config({"intruders.speed=2"})),
                                           b, r, bed));
    EXPECT_EQ(b.particles.size(), 0u);
  }
  const std::size_t head =
      8 + 8 + fp.size() + sizeof(IntrusionState) + 8 + f.samples.size() * sizeof(ForceSample) + 64;
  std::vector<std::size_t> cuts{bytes.size() - 1};
  for (std::size_t n = 0; n < bytes.size(); n += n < head ? 1 : 97) cuts.push_back(n);
  for (const std::size_t n : cuts) {
    std::stringstream cut(bytes.substr(0, n));
    World b = make_container(f.cfg);
    add_rods(b, f.cfg);
    IntrusionResume r;
    CheckpointedBed bed;
    EXPECT_THROW(read_intrusion_checkpoint(cut, fp, b, r, bed), std::runtime_error)
        << n << " of " << bytes.size();
  }
}

TEST(IntrusionCheckpoint, LayoutOnDisk) {
  const IntrusionFixture f;
  std::stringstream in(f.bytes("fp"));
  std::uint64_t magic = 0, n = 0;
  binary::get(in, magic);
  char text[9] = {};
  std::memcpy(text, &magic, 8);
  EXPECT_STREQ(text, "ITNRCK01");
  EXPECT_EQ(binary::get_string(in), "fp");
  IntrusionState st;
  binary::get(in, st);
  EXPECT_EQ(std::memcmp(&st, &f.state, sizeof st), 0);
  binary::get(in, n);
  ASSERT_EQ(n, 3u);
  std::vector<ForceSample> s(n);
  in.read(reinterpret_cast<char*>(s.data()), static_cast<std::streamsize>(n * sizeof(ForceSample)));
  EXPECT_EQ(s[2].fz_total, 1.0);
  const nlohmann::json bed = nlohmann::json::parse(binary::get_string(in));
  EXPECT_EQ(bed.at("cached"), true);
  EXPECT_EQ(bed.at("steps"), 1234);
  std::stringstream world_only;
  f.world.save(world_only);
  EXPECT_EQ(in.str().substr(static_cast<std::size_t>(in.tellg())), world_only.str());
}

TEST(RunFingerprint, IgnoresTheRunEnvironmentAndOutputsOnly) {
  const std::string fp = run_fingerprint(tiny_config());
  EXPECT_EQ(fp, run_fingerprint(tiny_config(
                    {"run.threads=2", "run.checkpoint_interval=5", "output.snapshots=true"})));
  EXPECT_NE(fp, run_fingerprint(tiny_config({"intruders.speed=2"})));
  EXPECT_NE(fp, run_fingerprint(tiny_config({"bed.seed=3"})));
}

TEST(RunOutputs, ForceCsvText) {
  const std::vector<ForceSample> s{
      {0.0, -0.001, 0.0, {Vec3{}, Vec3{}}},
      {1.23456789e-5, 0.25, 1.0 / 3.0, {Vec3{1, 2, 3}, Vec3{-4, 5e-7, 6}}}};
  EXPECT_EQ(
      force_csv(s),
      "time_s,depth_m,fz_total_N,fx_rod0_N,fy_rod0_N,fz_rod0_N,fx_rod1_N,fy_rod1_N,fz_rod1_N\n"
      "0,-0.001,0,0,0,0,0,0,0\n"
      "1.23456789e-05,0.25,0.333333333,1,2,3,-4,5e-07,6\n");
}

TEST(RunOutputs, BedCsvInIdOrderWithExactValues) {
  Particles p;
  p.add({0.1, 0.2, 0.3}, {}, {}, 0.5, 1000.0, 0);
  p.add({1.0 / 3.0, 0, 0}, {}, {}, 0.25, 2500.0, 0);
  std::swap(p.id[0], p.id[1]);  // slots out of id order, as after a spatial sort
  const std::string csv = bed_csv(p);
  std::istringstream in(csv);
  std::string header, first, second;
  std::getline(in, header);
  std::getline(in, first);
  std::getline(in, second);
  EXPECT_EQ(header, "id,x,y,z,radius,density");
  EXPECT_EQ(first.substr(0, first.find(',', 2)), "0,0.33333333333333331");
  EXPECT_EQ(second.substr(0, 25), "1,0.10000000000000001,0.2");
  EXPECT_NE(first.find(",0.25,2500"), std::string::npos) << first;
}

TEST(RunOutputs, BedStatsRoundTripAndOldCacheEntries) {
  const BedStats s = some_bed_stats();
  expect_same_bed_stats(bed_stats_from_json(bed_stats_json(s)), s);
  nlohmann::json old = bed_stats_json(s);
  old.erase("patch_steps");
  old.erase("patch_particles");
  const BedStats o = bed_stats_from_json(old);
  EXPECT_EQ(o.patch_steps, 0u);
  EXPECT_EQ(o.steps, s.steps);
  EXPECT_THROW(bed_stats_from_json(nlohmann::json::object()), nlohmann::json::exception);
}

// The thread count as printed: with the share of the steps on fewer threads only when the
// team size was changed (probes alone are not news).
TEST(RunOutputs, ThreadsTextNamesAReducedTeam) {
  EXPECT_EQ(threads_text({0, 0, 0, 1, {500}, 0}), "1 thread");
  EXPECT_EQ(threads_text({0, 0, 0, 2, {12, 988}, 0}), "2 threads");
  EXPECT_EQ(threads_text({0, 0, 0, 2, {930, 70}, 1}),
            "2 threads (1 for 93 % of the steps: the cores were busy)");
}

TEST(RunOutputs, SummaryHoldsResultsBedAndResolvedConfig) {
  const RunConfig cfg = tiny_config();
  IntrusionResult res;
  res.work = 0.02;
  res.work_above_surface = 1e-5;
  res.peak_force = 3.0;
  res.steps = 1000;
  res.wall_time = 2.0;
  res.final_depth = 0.02;
  const nlohmann::json j =
      run_summary_json(cfg, some_bed_stats(), true, res, {300, 3000, 900, 2, {930, 70}, 1});
  EXPECT_EQ(j.at("work_J"), 0.02);
  EXPECT_EQ(j.at("particles"), 300);
  EXPECT_EQ(j.at("threads"), 2);
  EXPECT_EQ(j.at("team_steps").at("1"), 930);
  EXPECT_EQ(j.at("team_steps").at("2"), 70);
  EXPECT_EQ(j.at("team_switches"), 1);
  EXPECT_EQ(j.at("memory_bytes_per_particle"), 10.0);
  EXPECT_EQ(j.at("particle_steps_per_second"), 300.0 * 1000 / 2.0);
  EXPECT_EQ(j.at("bed").at("cached"), true);
  EXPECT_EQ(j.at("bed").at("cache_key"), bed_cache_key(cfg));
  EXPECT_EQ(j.at("config"), config_to_json(cfg));
  EXPECT_EQ(j.at("intrusion").at("final_depth_m"), 0.02);
}

TEST(RunOutputs, BedCacheEntryStoresAndLoads) {
  const fs::path dir =
      fs::temp_directory_path() / ("intrude_run_files_" + std::to_string(getpid()));
  fs::remove_all(dir);
  const RunConfig cfg = tiny_config({"bed.cache=true", "bed.cache_dir=\"" + dir.string() + "\""});
  const BedCacheEntry e = bed_cache_entry(cfg);
  EXPECT_EQ(e.bed, dir / (bed_cache_key(cfg) + ".bed"));
  EXPECT_EQ(e.meta.extension(), ".json");
  EXPECT_EQ(e.partial.extension(), ".partial");
  EXPECT_FALSE(bed_cache_has(e));
  const World a = poured(cfg, 20);
  fs::create_directories(dir);
  BedStats stats = some_bed_stats();
  stats.particles = a.particles.size();  // the record must match the bed
  store_cached_bed(e, cfg, a, stats);
  EXPECT_TRUE(bed_cache_has(e));
  World b = make_container(cfg);
  expect_same_bed_stats(load_cached_bed(e, cfg, b), stats);
  EXPECT_EQ(a.state_checksum(), b.state_checksum());
  std::ifstream meta(e.meta);
  const nlohmann::json m = nlohmann::json::parse(meta);
  EXPECT_EQ(m.at("key"), bed_key_json(cfg));
  // A cut bed file is an error, not a world.
  fs::resize_file(e.bed, fs::file_size(e.bed) / 2);
  World c = make_container(cfg);
  EXPECT_THROW(load_cached_bed(e, cfg, c), BadFile);
  fs::remove_all(dir);
}

TEST(RunOutputs, RodGeometryFollowsTheRodBodies) {
  const RunConfig cfg = tiny_config({"intruders.shape=\"cylinder\""});
  World w = make_container(cfg);
  EXPECT_TRUE(rod_geometry(w, cfg, nullptr).empty());
  const Rods rods = add_rods(w, cfg);
  EXPECT_EQ(rods.body[0], 5u);  // after the floor and four side walls
  EXPECT_EQ(rods.body[1], 6u);
  const std::vector<RodGeometry> g = rod_geometry(w, cfg, &rods);
  ASSERT_EQ(g.size(), 2u);
  EXPECT_FALSE(g[0].square);
  EXPECT_EQ(g[0].center, w.bodies[5].reference);
  EXPECT_EQ(g[1].center, w.bodies[6].reference);
  EXPECT_LT(g[0].center.y, g[1].center.y);
  EXPECT_EQ(g[1].width, cfg.intruders.width);
}

}  // namespace
}  // namespace intrude
