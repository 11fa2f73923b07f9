// Files intrude reads back are verified before use: the checksum seal (every flipped byte and
// every truncation found, files without a seal refused), atomic writes that leave no temporary
// behind, bad files set aside, World::load refusing out-of-range indices and non-finite values
// (a damaged state is rejected or harmless, never a crash), bed cache entries checked against
// the config and their metadata, checkpoints' records and snapshots checked; the locks and the
// writability check of the output locations.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "../support/scratch_dir.hpp"
#include "../support/tiny_bed.hpp"
#include "intrude/analysis/snapshot.hpp"
#include "intrude/core/atomic_file.hpp"
#include "intrude/core/binary_io.hpp"
#include "intrude/io/config.hpp"
#include "intrude/io/files.hpp"
#include "intrude/run/checkpoint.hpp"
#include "intrude/run/outputs.hpp"

namespace intrude {
namespace {

namespace fs = std::filesystem;

using testing::poured;
using testing::tiny_config;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
}

std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> n;
  for (const auto& e : fs::directory_iterator(dir)) n.push_back(e.path().filename().string());
  std::sort(n.begin(), n.end());
  return n;
}

std::string read_blob(const fs::path& p) {
  std::string got;
  read_sealed(p, [&](std::istream& in) {
    got = binary::get_string(in);
    return true;
  });
  return got;
}

TEST(SealedFile, ReadsBackAndFindsEveryFlippedByteAndEveryCut) {
  const fs::path dir = testing::scratch_dir("trusted_seal");
  const fs::path f = dir / "blob";
  std::string blob;
  for (int k = 0; k < 200; ++k) blob.push_back(static_cast<char>(k * 7));
  write_sealed(f, [&](std::ostream& o) { binary::put_string(o, blob); });
  EXPECT_EQ(read_blob(f), blob);
  const std::string good = slurp(f);
  EXPECT_EQ(good.size(), 8 + blob.size() + kSealTrailerBytes);
  for (std::size_t k = 0; k < good.size(); ++k) {
    std::string bad = good;
    bad[k] = static_cast<char>(bad[k] ^ 0x10);
    spit(f, bad);
    EXPECT_THROW(read_blob(f), BadFile) << "byte " << k;
  }
  for (std::size_t n = 0; n < good.size(); ++n) {
    spit(f, good.substr(0, n));
    EXPECT_THROW(read_blob(f), BadFile) << "cut at " << n;
  }
  fs::remove_all(dir);
}

TEST(SealedFile, AFileWithoutSealIsRefusedNamingPathAndReason) {
  const fs::path dir = testing::scratch_dir("trusted_unsealed");
  const fs::path f = dir / "old.bed";
  std::stringstream plain;
  binary::put_string(plain, std::string(100, 'x'));
  spit(f, plain.str());
  try {
    read_blob(f);
    FAIL() << "read an unsealed file";
  } catch (const BadFile& e) {
    EXPECT_EQ(e.path, f);
    EXPECT_NE(e.reason.find("older intrude"), std::string::npos) << e.reason;
    EXPECT_NE(std::string(e.what()).find(f.string()), std::string::npos);
  }
  fs::remove_all(dir);
}

TEST(SealedFile, ParseErrorsAndUnreadContentAreBadFiles) {
  const fs::path dir = testing::scratch_dir("trusted_parse");
  const fs::path f = dir / "two";
  write_sealed(f, [&](std::ostream& o) {
    binary::put_string(o, "first");
    binary::put_string(o, "second");
  });
  // Stopping after the first record: the content does not end where the records do.
  EXPECT_THROW(read_blob(f), BadFile);
  // Stopping early on purpose is allowed.
  EXPECT_NO_THROW(read_sealed(f, [](std::istream&) { return false; }));
  try {
    read_sealed(f, [](std::istream&) -> bool { throw std::runtime_error("no good"); });
    FAIL();
  } catch (const BadFile& e) {
    EXPECT_EQ(e.reason, "no good");
  }
  fs::remove_all(dir);
}

TEST(AtomicWrite, AFailedWriteLeavesTheOldFileAndNoTemporary) {
  const fs::path dir = testing::scratch_dir("trusted_atomic");
  const fs::path f = dir / "summary.json";
  write_text_atomically(f, "old\n");
  EXPECT_THROW(write_atomically(f,
                                [](std::ostream& o) {
                                  o << "half";
                                  throw std::runtime_error("disk full");
                                }),
               std::runtime_error);
  EXPECT_EQ(slurp(f), "old\n");
  EXPECT_EQ(names_in(dir), std::vector<std::string>{"summary.json"});
  // A rename that fails (the target is a non-empty directory): no temporary either.
  fs::create_directories(dir / "taken" / "inside");
  EXPECT_THROW(write_sealed(dir / "taken", [](std::ostream& o) { o << "x"; }), std::runtime_error);
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"summary.json", "taken"}));
  fs::remove_all(dir);
}

TEST(SetAside, RenamesNeverDeletes) {
  const fs::path dir = testing::scratch_dir("trusted_aside");
  const fs::path f = dir / "intrusion.checkpoint";
  spit(f, "one");
  const fs::path a = set_aside(f);
  spit(f, "two");
  const fs::path b = set_aside(f);
  EXPECT_FALSE(fs::exists(f));
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  EXPECT_NE(a, b);
  EXPECT_TRUE(a.filename().string().starts_with("intrusion.checkpoint.bad-"));
  EXPECT_EQ(slurp(a), "one");
  EXPECT_EQ(slurp(b), "two");
  EXPECT_TRUE(set_aside(dir / "missing").empty());
  fs::remove_all(dir);
}

// The byte offset of `pattern` in `bytes` (which must hold it once).
std::size_t offset_of(const std::string& bytes, const std::string& pattern) {
  const std::size_t at = bytes.find(pattern);
  EXPECT_NE(at, std::string::npos);
  EXPECT_EQ(bytes.find(pattern, at + 1), std::string::npos) << "pattern not unique";
  return at;
}

template <class T>
std::string bytes_of(const T& v) {
  return std::string(reinterpret_cast<const char*>(&v), sizeof v);
}

template <class T>
void poke(std::string& bytes, std::size_t at, const T& v) {
  std::memcpy(bytes.data() + at, &v, sizeof v);
}

bool loads(const RunConfig& cfg, const std::string& bytes, World& w) {
  w = make_container(cfg);
  std::stringstream in(bytes);
  try {
    w.load(in);
    return true;
  } catch (const std::runtime_error&) {
    return false;
  }
}

struct SavedWorld {
  RunConfig cfg = tiny_config();
  World world = poured(cfg, 300);
  std::string bytes;
  SavedWorld() {
    std::stringstream out;
    world.save(out);
    bytes = out.str();
  }
};

TEST(WorldLoad, RefusesOutOfRangeIndicesAndNonFiniteValues) {
  const SavedWorld s;
  const Particles& p = s.world.particles;
  const std::size_t n = p.size();
  World w;
  ASSERT_TRUE(loads(s.cfg, s.bytes, w));
  // A grain's z set to NaN.
  {
    std::string bad = s.bytes;
    const std::size_t at = offset_of(bad, bytes_of(p.position[5]));
    poke(bad, at + 16, std::numeric_limits<double>::quiet_NaN());
    EXPECT_FALSE(loads(s.cfg, bad, w));
  }
  // A grain id of 0xFFFFFFFF; a material index past the table.
  const std::string ids = bytes_of(std::uint64_t{n}) + bytes_of(p.id[0]) + bytes_of(p.id[1]) +
                          bytes_of(p.id[2]) + bytes_of(p.id[3]);
  const std::size_t id_at = offset_of(s.bytes, ids) + 8;
  {
    std::string bad = s.bytes;
    poke(bad, id_at + 4 * 2, std::uint32_t{0xFFFFFFFF});
    EXPECT_FALSE(loads(s.cfg, bad, w));
    bad = s.bytes;
    poke(bad, id_at + 4 * 2, p.id[3]);  // two grains of one id
    EXPECT_FALSE(loads(s.cfg, bad, w));
  }
  {
    std::string bad = s.bytes;
    poke(bad, id_at - 8 - 4 * n + 4 * 7, std::uint32_t{3});  // material of slot 7
    EXPECT_FALSE(loads(s.cfg, bad, w));
  }
  // A pair partner of 0xFFFFFFFF.
  const PairList& pl = s.world.pair_list();
  ASSERT_GT(pl.pairs(), 4u);
  const std::string partners = bytes_of(std::uint64_t{pl.pairs()}) + bytes_of(pl.partner[0]) +
                               bytes_of(pl.partner[1]) + bytes_of(pl.partner[2]);
  {
    std::string bad = s.bytes;
    poke(bad, offset_of(bad, partners) + 8 + 4, std::uint32_t{0xFFFFFFFF});
    EXPECT_FALSE(loads(s.cfg, bad, w));
  }
}

// 4-byte words of a saved world set to 0xFFFFFFFF (an index out of range, half of a NaN, a
// huge count): the load refuses it, or what it loaded is in range and finite and steps on.
TEST(WorldLoad, EveryDamagedWordIsRefusedOrHarmless) {
  const SavedWorld s;
  int refused = 0, loaded = 0;
  // About 500 words spread over the file (every array is hit), at offsets 0 and 4 mod 8.
  const std::size_t stride = std::max<std::size_t>(12, s.bytes.size() / 500 / 8 * 8 + 4);
  for (std::size_t at = 8; at + 4 <= s.bytes.size(); at += stride) {
    std::string bad = s.bytes;
    poke(bad, at, std::uint32_t{0xFFFFFFFF});
    World w;
    if (!loads(s.cfg, bad, w)) {
      ++refused;
      continue;
    }
    ++loaded;
    const Particles& p = w.particles;
    ASSERT_EQ(p.size(), s.world.particles.size()) << "offset " << at;
    for (std::size_t k = 0; k < p.size(); ++k) {
      ASSERT_LT(p.id[k], p.size()) << "offset " << at;
      ASSERT_TRUE(std::isfinite(p.position[k].z) && std::isfinite(p.velocity[k].z))
          << "offset " << at;
    }
    w.run(2);
    for (const Vec3& x : p.position) ASSERT_TRUE(std::isfinite(x.x + x.y + x.z)) << "offset " << at;
  }
  EXPECT_GT(refused, 0);
  EXPECT_GT(loaded, 0);
}

TEST(BedCache, EntriesAreCheckedAgainstTheConfigAndTheirMetadata) {
  const fs::path dir = testing::scratch_dir("trusted_cache");
  const RunConfig cfg = tiny_config({"bed.cache=true", "bed.cache_dir=\"" + dir.string() + "\""});
  const BedCacheEntry e = bed_cache_entry(cfg);
  const World a = poured(cfg, 50);
  BedStats stats;
  stats.particles = a.particles.size();
  stats.packing_fraction = 0.6;
  store_cached_bed(e, cfg, a, stats);
  World b = make_container(cfg);
  EXPECT_EQ(load_cached_bed(e, cfg, b).particles, a.particles.size());
  const auto fails_on = [&](const fs::path& which, const std::string& reason) {
    World c = make_container(cfg);
    try {
      load_cached_bed(e, cfg, c);
      ADD_FAILURE() << "loaded; expected: " << reason;
    } catch (const BadFile& x) {
      EXPECT_EQ(x.path, which);
      EXPECT_NE(x.reason.find(reason), std::string::npos) << x.reason;
    }
  };
  // The .json's record differs from the .bed's (particles = 5).
  const std::string meta = slurp(e.meta);
  nlohmann::json m = nlohmann::json::parse(meta);
  m["bed"]["particles"] = 5;
  spit(e.meta, m.dump(2));
  fails_on(e.meta, "differs");
  spit(e.meta, meta);
  // Another key: the entry of other bed parameters.
  m = nlohmann::json::parse(meta);
  m["key"]["seed"] = 99;
  spit(e.meta, m.dump(2));
  fails_on(e.meta, "key");
  spit(e.meta, meta);
  // A grain of 3 cm radius, a grain of another material, a grain outside the container: sealed
  // as they are, found by the check against the config.
  World big = a;
  big.particles.radius[3] = 0.03;
  store_cached_bed(e, cfg, big, stats);
  fails_on(e.bed, "radius");
  World stone = a;
  stone.particles.material[3] = kWallMaterial;
  store_cached_bed(e, cfg, stone, stats);
  fails_on(e.bed, "material");
  World away = a;
  away.particles.position[3].x = 2.0;
  store_cached_bed(e, cfg, away, stats);
  fails_on(e.bed, "outside");
  // A .bed of the format before the seal (World::save alone).
  std::stringstream old;
  a.save(old);
  spit(e.bed, old.str());
  fails_on(e.bed, "older intrude");
  fs::remove_all(dir);
}

TEST(Checkpoints, NonFiniteRecordsAreCorrupt) {
  const RunConfig cfg = tiny_config();
  World world = poured(cfg, 100);
  add_rods(world, cfg);
  world.run(5);
  IntrusionState st;
  st.steps = 100;
  std::vector<ForceSample> samples(3, ForceSample{0.0, 0.0, 1.0, {}});
  CheckpointedBed bed;
  bed.stats.particles = world.particles.size();
  const auto reads = [&](const IntrusionState& s, const std::vector<ForceSample>& f) {
    std::stringstream buf;
    write_intrusion_checkpoint(buf, "fp", world, s, f, bed);
    World w = make_container(cfg);
    add_rods(w, cfg);
    IntrusionResume r;
    CheckpointedBed b;
    return read_intrusion_checkpoint(buf, "fp", w, r, b);
  };
  EXPECT_TRUE(reads(st, samples));
  IntrusionState bad = st;
  bad.work = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(reads(bad, samples), std::runtime_error);
  bad = st;
  bad.step = 101;  // past the end
  EXPECT_THROW(reads(bad, samples), std::runtime_error);
  std::vector<ForceSample> bad_samples = samples;
  bad_samples[1].rod[1].z = std::numeric_limits<double>::infinity();
  EXPECT_THROW(reads(st, bad_samples), std::runtime_error);
  // The grains against the config and the bed record.
  EXPECT_NO_THROW(check_grains(world, cfg, world.particles.size()));
  EXPECT_THROW(check_grains(world, cfg, 5), std::runtime_error);
  EXPECT_THROW(
      check_grains(world, tiny_config({"particles.diameter=0.004"}), world.particles.size()),
      std::runtime_error);
}

TEST(SnapshotFile, DamageAndOutOfRangeContactsAreBadFiles) {
  const fs::path dir = testing::scratch_dir("trusted_snap");
  const fs::path f = dir / "rest.snap";
  Snapshot s;
  s.label = "rest";
  s.id = {0, 1};
  s.position = {Vec3{0, 0, 0.003}, Vec3{0.006, 0, 0.003}};
  s.velocity = s.angular_velocity = {Vec3{}, Vec3{}};
  s.radius = {0.003, 0.003};
  s.body_names = {"floor"};
  ContactRecord c;
  c.a = 1;
  c.b = -1;  // the floor
  c.normal_force = 0.5;
  s.contacts = {c};
  write_snapshot(f.string(), s);
  EXPECT_EQ(read_snapshot(f.string()).contacts.size(), 1u);
  std::string bytes = slurp(f);
  bytes[bytes.size() / 2] ^= 0x01;
  spit(f, bytes);
  EXPECT_THROW(read_snapshot(f.string()), BadFile);
  s.contacts[0].b = -2;  // a body that is not there
  write_snapshot(f.string(), s);
  EXPECT_THROW(read_snapshot(f.string()), BadFile);
  s.contacts[0].b = 0;
  s.position[1].z = std::nan("");
  write_snapshot(f.string(), s);
  EXPECT_THROW(read_snapshot(f.string()), BadFile);
  fs::remove_all(dir);
}

TEST(FileLock, OneHolderAtATimeWhoWritesItsPid) {
  const fs::path dir = testing::scratch_dir("trusted_lock");
  FileLock a, b;
  ASSERT_TRUE(a.try_lock(dir / ".lock"));
  EXPECT_FALSE(b.try_lock(dir / ".lock"));
  EXPECT_EQ(lock_holder(dir / ".lock"), std::to_string(getpid()));
  a.unlock();
  EXPECT_TRUE(b.try_lock(dir / ".lock"));
  FileLock c = std::move(b);
  EXPECT_TRUE(c.held());
  EXPECT_FALSE(a.try_lock(dir / ".lock"));
  fs::remove_all(dir);
}

TEST(WritableDirectory, FoundBeforeAnythingIsMade) {
  const fs::path dir = testing::scratch_dir("trusted_writable");
  EXPECT_EQ(writable_directory_problem(dir), "");
  EXPECT_EQ(writable_directory_problem(dir / "a" / "b"), "");
  EXPECT_FALSE(fs::exists(dir / "a"));  // nothing made
  spit(dir / "file", "x");
  EXPECT_NE(writable_directory_problem(dir / "file"), "");
  EXPECT_NE(writable_directory_problem(dir / "file" / "out"), "");
  EXPECT_EQ(names_in(dir), std::vector<std::string>{"file"});  // no probe left
  fs::remove_all(dir);
}

}  // namespace
}  // namespace intrude
