// Config reading: defaults reproduce Table I and Sec. II.A; overrides; every bad input is an
// error that names the key, the value and what is allowed.
#include "intrude/io/config.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "intrude/io/config_schema.hpp"

namespace intrude {
namespace {

TEST(Config, DefaultsAreThePapers) {
  const RunConfig c = parse_run_config("", "empty");
  EXPECT_DOUBLE_EQ(c.particles.diameter, 2e-3);
  EXPECT_DOUBLE_EQ(c.particles.density, 1100);
  EXPECT_DOUBLE_EQ(c.particles.youngs_modulus, 5e6);
  EXPECT_DOUBLE_EQ(c.particles.poisson_ratio, 0.3);
  EXPECT_DOUBLE_EQ(c.particles.restitution, 0.2);
  EXPECT_DOUBLE_EQ(c.particles.friction, 0.5);
  EXPECT_DOUBLE_EQ(c.container.size_x, 0.25);
  EXPECT_DOUBLE_EQ(c.container.size_y, 0.25);
  EXPECT_DOUBLE_EQ(c.container.fill_height, 0.10);
  EXPECT_DOUBLE_EQ(c.intruders.width, 5e-3);
  EXPECT_DOUBLE_EQ(c.intruders.length, 0.05);
  EXPECT_DOUBLE_EQ(c.intruders.speed, 1.0);
  EXPECT_DOUBLE_EQ(c.intruders.depth, 0.08);
  EXPECT_DOUBLE_EQ(c.run.timestep, 5e-6);
}

TEST(Config, GapInDiametersAndOverrides) {
  const RunConfig c = parse_run_config(
      "[particles]\ndiameter = 0.004\n", "t",
      {"intruders.gap_over_d=2.5", "intruders.shape=cylinder", "particles.friction=0.8"});
  EXPECT_DOUBLE_EQ(c.intruders.gap, 0.01);
  EXPECT_EQ(c.intruders.shape, IntruderShape::kCylinder);
  EXPECT_DOUBLE_EQ(c.particles.friction, 0.8);
  // Intruder and wall materials default to the particles' (friction included), unless set.
  EXPECT_DOUBLE_EQ(c.intruders.material.friction, 0.8);
  const RunConfig d = parse_run_config("[intruders]\ngap = 0.003\nfriction = 0.3\n", "t");
  EXPECT_DOUBLE_EQ(d.intruders.gap, 0.003);
  EXPECT_DOUBLE_EQ(d.intruders.material.friction, 0.3);
}

TEST(Config, DensifyFrictionFollowsTheTargetUnlessSet) {
  const RunConfig c = parse_run_config("[bed]\npacking_fraction = 0.62\n", "t");
  EXPECT_GT(c.bed.densify_friction, 0.10);  // calibration: 0.6241 at 0.10, 0.6107 at 0.20
  EXPECT_LT(c.bed.densify_friction, 0.20);
  const RunConfig denser = parse_run_config("[bed]\npacking_fraction = 0.63\n", "t");
  EXPECT_LT(denser.bed.densify_friction, c.bed.densify_friction);
  const RunConfig set =
      parse_run_config("[bed]\npacking_fraction = 0.62\ndensify_friction = 0.3\n", "t");
  EXPECT_DOUBLE_EQ(set.bed.densify_friction, 0.3);
}

TEST(Config, ResolvedConfigRoundTrips) {
  const RunConfig c =
      parse_run_config("[particles]\ndiameter_min = 0.0008\ndiameter_max = 0.0016\n", "t",
                       {"intruders.gap_over_d=4"});
  const RunConfig back = parse_run_config(config_to_toml(c), "resolved");
  EXPECT_EQ(config_to_json(back), config_to_json(c));
}

TEST(Config, BedCacheKeyDependsOnlyOnBedParameters) {
  const RunConfig a = parse_run_config("", "t");
  const RunConfig gap = parse_run_config("", "t", {"intruders.gap_over_d=7", "run.threads=1"});
  const RunConfig seed = parse_run_config("", "t", {"bed.seed=2"});
  const RunConfig mu = parse_run_config("", "t", {"particles.friction=0.3"});
  EXPECT_EQ(bed_cache_key(a), bed_cache_key(gap));
  EXPECT_NE(bed_cache_key(a), bed_cache_key(seed));
  EXPECT_NE(bed_cache_key(a), bed_cache_key(mu));
  // Compacting the column makes another bed; leaving the key unset keeps the old keys.
  const RunConfig compact = parse_run_config("", "t", {"bed.compact_packing_fraction=0.55"});
  const RunConfig unset = parse_run_config("", "t", {"bed.compact_packing_fraction=0"});
  EXPECT_NE(bed_cache_key(a), bed_cache_key(compact));
  EXPECT_EQ(bed_cache_key(a), bed_cache_key(unset));
  EXPECT_FALSE(config_to_json(a)["bed"].contains("compact_packing_fraction"));
  // So does depositing; "pour", the default, keeps the old keys.
  EXPECT_NE(bed_cache_key(a), bed_cache_key(parse_run_config("", "t", {"bed.method=deposit"})));
  EXPECT_EQ(bed_cache_key(a), bed_cache_key(parse_run_config("", "t", {"bed.method=pour"})));
  // A replicated bed is another bed; [1, 1] is the plain pour.
  const RunConfig rep = parse_run_config("", "t", {"bed.replicate=[3, 2]"});
  EXPECT_EQ(rep.bed.replicate_x, 3);
  EXPECT_EQ(rep.bed.replicate_y, 2);
  EXPECT_NE(bed_cache_key(a), bed_cache_key(rep));
  EXPECT_EQ(bed_cache_key(a), bed_cache_key(parse_run_config("", "t", {"bed.replicate=[1, 1]"})));
  EXPECT_EQ(config_to_json(parse_run_config(config_to_toml(rep), "resolved")), config_to_json(rep));
}

// Tapping makes another bed (the count and the speed both); without taps the tap keys are not
// written, so untapped beds keep their keys.
TEST(Config, TapKeysChangeTheBedKeyOnlyWhenTapping) {
  const RunConfig a = parse_run_config("", "t");
  const RunConfig tapped = parse_run_config("", "t", {"bed.taps=5"});
  const RunConfig more = parse_run_config("", "t", {"bed.taps=6"});
  const RunConfig faster = parse_run_config("", "t", {"bed.taps=5", "bed.tap_velocity=0.5"});
  const RunConfig off = parse_run_config("", "t", {"bed.taps=0", "bed.tap_velocity=0.5"});
  EXPECT_EQ(tapped.bed.taps, 5);
  EXPECT_DOUBLE_EQ(faster.bed.tap_velocity, 0.5);
  EXPECT_NE(bed_cache_key(a), bed_cache_key(tapped));
  EXPECT_NE(bed_cache_key(tapped), bed_cache_key(more));
  EXPECT_NE(bed_cache_key(tapped), bed_cache_key(faster));
  EXPECT_EQ(bed_cache_key(a), bed_cache_key(off));
  EXPECT_FALSE(config_to_json(off)["bed"].contains("taps"));
  EXPECT_FALSE(config_to_json(off)["bed"].contains("tap_velocity"));
  EXPECT_EQ(config_to_json(parse_run_config(config_to_toml(faster), "resolved")),
            config_to_json(faster));
}

// Taps follow a plain pour only; a bad value names the key.
TEST(Config, TapsNeedAPlainPour) {
  const auto message = [](const std::vector<std::string>& o) {
    try {
      parse_run_config("", "t", o);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message({"bed.taps=3", "bed.packing_fraction=0.62"}).find("bed.taps"),
            std::string::npos);
  EXPECT_NE(message({"bed.taps=3", "bed.method=deposit"}).find("bed.taps"), std::string::npos);
  EXPECT_NE(message({"bed.taps=3", "bed.replicate=[2, 2]"}).find("bed.taps"), std::string::npos);
  EXPECT_NE(message({"bed.taps=-1"}).find("bed.taps"), std::string::npos);
  EXPECT_NE(message({"bed.taps=2", "bed.tap_velocity=0"}).find("bed.tap_velocity"),
            std::string::npos);
  EXPECT_EQ(message({"bed.taps=3"}), "");
}

// The bed-cache key of the quick example as the code before the key table computed it: a
// change here invalidates every cached bed (bump "format" in bed_key_json on purpose instead).
TEST(Config, BedKeyOfTheQuickExampleIsPinned) {
  const RunConfig c = load_run_config(std::string(INTRUDE_SOURCE_DIR) + "/examples/quick.toml");
  EXPECT_EQ(bed_key_json(c).dump(),
            R"({"bed":{"densify_friction":0.1,"insertion_packing_fraction":0.3,)"
            R"("max_settle_time":5.0,"packing_fraction":0.0,"particle_count":0,)"
            R"("pour_packing_fraction":0.6,"seed":1,"settle_check_interval":0.002,)"
            R"("settle_energy_ratio":0.0001},"container":{"fill_height":0.08,"size":[0.12,0.1]},)"
            R"("format":3,"particles":{"density":1100.0,"diameter":0.006,"friction":0.5,)"
            R"("poisson_ratio":0.3,"restitution":0.2,"youngs_modulus":5000000.0},)"
            R"("run":{"skin_over_d":0.25,"timestep":5e-06},"walls":{"friction":0.5,)"
            R"("poisson_ratio":0.3,"restitution":0.2,"youngs_modulus":5000000.0}})");
  EXPECT_EQ(bed_cache_key(c), "06a0b4e0a88e08bf");
  // The cache directory and the thread count are not part of it.
  EXPECT_EQ(bed_cache_key(load_run_config(std::string(INTRUDE_SOURCE_DIR) + "/examples/quick.toml",
                                          {"bed.cache_dir=/elsewhere", "run.threads=2"})),
            "06a0b4e0a88e08bf");
}

std::vector<RunConfig> varied_configs() {
  return {parse_run_config("", "t"),
          load_run_config(std::string(INTRUDE_SOURCE_DIR) + "/examples/quick.toml"),
          load_run_config(std::string(INTRUDE_SOURCE_DIR) + "/examples/paper.toml"),
          parse_run_config("", "t",
                           {"particles.diameter_min=0.0008", "particles.diameter_max=0.0016",
                            "intruders.gap_over_d=4.5", "intruders.shape=cylinder"}),
          parse_run_config("", "t",
                           {"intruders.gap=0.0037", "walls.friction=0.1",
                            "bed.packing_fraction=0.62", "bed.cache=false"}),
          parse_run_config("", "t",
                           {"bed.method=deposit", "output.snapshot_depths=[0.05, 0.01]",
                            "output.snapshots=false", "bed.particle_count=1000"}),
          parse_run_config("", "t",
                           {"bed.replicate=[3, 2]", "bed.compact_packing_fraction=0.55",
                            "bed.cache_dir=/tmp/beds", "run.threads=3", "bed.seed=7"})};
}

TEST(Config, ResolvedConfigRoundTripsExactly) {
  for (const RunConfig& c : varied_configs()) {
    const nlohmann::json j = config_to_json(c);
    EXPECT_EQ(config_from_json(j), c) << j.dump();
    EXPECT_EQ(parse_run_config(config_to_toml(c), "resolved"), c) << config_to_toml(c);
    // Through the text of summary.json too.
    EXPECT_EQ(config_from_json(nlohmann::json::parse(j.dump())), c);
  }
}

TEST(Config, ResolvedConfigCarriesTheGapInDiameters) {
  const RunConfig c =
      parse_run_config("[particles]\ndiameter = 0.004\n", "t", {"intruders.gap_over_d=2.5"});
  EXPECT_EQ(config_to_json(c)["intruders"]["gap_over_d"], 2.5);
  const RunConfig m =
      parse_run_config("[particles]\ndiameter = 0.004\n", "t", {"intruders.gap=0.01"});
  EXPECT_DOUBLE_EQ(m.intruders.gap_over_d, 2.5);
  EXPECT_EQ(config_to_json(m)["intruders"]["gap"], 0.01);
  // A resolved config of a version without gap_over_d: derived from gap.
  nlohmann::json old = config_to_json(m);
  old["intruders"].erase("gap_over_d");
  EXPECT_EQ(config_from_json(old), m);
  // The fingerprint of a run leaves it out, so that such runs compare equal.
  EXPECT_EQ(without_run_environment(old), without_run_environment(config_to_json(m)));
}

TEST(Config, OverrideOfOneAlternativeDropsTheOther) {
  const std::string base = "[intruders]\ngap_over_d = 3\n";
  EXPECT_DOUBLE_EQ(parse_run_config(base, "t", {"intruders.gap=0.01"}).intruders.gap, 0.01);
  const RunConfig resolved = parse_run_config(base, "t");
  const RunConfig again =
      parse_run_config(config_to_toml(resolved), "resolved", {"intruders.gap_over_d=5"});
  EXPECT_DOUBLE_EQ(again.intruders.gap, 5 * 2e-3);
  const RunConfig mono =
      parse_run_config("[particles]\ndiameter_min = 0.001\ndiameter_max = 0.002\n", "t",
                       {"particles.diameter=0.003"});
  EXPECT_FALSE(mono.particles.polydisperse());
  EXPECT_DOUBLE_EQ(mono.particles.diameter, 0.003);
}

TEST(Config, OverridesOfStringsAreText) {
  EXPECT_EQ(parse_run_config("", "t", {"bed.cache_dir=true"}).bed.cache_dir, "true");
  EXPECT_EQ(parse_run_config("", "t", {"bed.cache_dir=\"a b\""}).bed.cache_dir, "a b");
  EXPECT_EQ(parse_run_config("", "t", {"bed.cache_dir="}).bed.cache_dir, "");
  try {
    parse_run_config("", "t", {"particles.diamter=1"});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("particles.diamter = 1: unknown key"), std::string::npos)
        << e.what();
  }
}

// Every key of the table: its default parses back, a value outside its rule is refused with a
// message naming the key, and the resolved config lists it (unless written only when set).
TEST(Config, EveryKeyOfTheTableIsReadAndWritten) {
  const RunConfig defaults;
  for (const KeyDef& k : config_keys()) {
    SCOPED_TRACE(std::string(k.key));
    EXPECT_EQ(find_config_key(k.key), &k);
    EXPECT_FALSE(k.help.empty());
    if (k.is_written(defaults)) {
      EXPECT_TRUE(config_to_json(parse_run_config("", "t"))[std::string(k.section())].contains(
          std::string(k.name())));
    }
    if (k.type == KeyType::kString || k.type == KeyType::kBoolean || k.type == KeyType::kChoice)
      continue;
    const double bad = !std::isinf(k.allowed.lo) ? k.allowed.lo - 1.0 : k.allowed.hi + 1.0;
    std::string text = k.type == KeyType::kInteger || k.type == KeyType::kIntegerPair
                           ? std::to_string(static_cast<long long>(bad))
                           : fmt::format("{:.17g}", bad);
    if (k.type == KeyType::kNumberPair || k.type == KeyType::kIntegerPair)
      text = "[" + text + ", " + text + "]";
    if (k.type == KeyType::kNumberList) text = "[" + text + "]";
    try {
      parse_run_config("", "t", {std::string(k.key) + "=" + text});
      ADD_FAILURE() << "accepted " << text;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string(k.key) + " = "), std::string::npos)
          << e.what();
    }
  }
}

TEST(Config, RulesReadAsTheyCheck) {
  EXPECT_EQ(find_config_key("particles.diameter")->rule(), "a number > 0");
  EXPECT_EQ(find_config_key("particles.restitution")->rule(), "a number in (0, 1]");
  EXPECT_EQ(find_config_key("bed.packing_fraction")->rule(), "0 or a number in [0.3, 0.66]");
  EXPECT_EQ(find_config_key("run.threads")->rule(), "an integer in 0..1024");
  EXPECT_EQ(find_config_key("bed.seed")->rule(), "an integer >= 0");
  EXPECT_EQ(find_config_key("intruders.shape")->rule(), "\"square\" or \"cylinder\"");
  EXPECT_EQ(find_config_key("bed.replicate")->rule(),
            "an array of two integers [x, y], each in 1..64");
  EXPECT_EQ(find_config_key("nonsense.key"), nullptr);
}

// docs/config.md is generated from the table; regenerate it with
// `cmake --build build --target config-doc` when this fails.
TEST(Config, ReferenceDocIsCurrent) {
  std::ifstream in(std::string(INTRUDE_SOURCE_DIR) + "/docs/config.md");
  ASSERT_TRUE(in) << "docs/config.md is missing";
  std::stringstream s;
  s << in.rdbuf();
  EXPECT_TRUE(s.str() == config_reference_markdown())
      << "docs/config.md differs from the key table: run `cmake --build build --target config-doc`";
}

// Each bad input must fail with a message naming the key and the offending value.
struct BadCase {
  const char* toml;
  const char* key;
  const char* value;
};

class BadConfig : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadConfig, ErrorNamesKeyAndValue) {
  const BadCase& b = GetParam();
  try {
    parse_run_config(b.toml, "bad.toml");
    FAIL() << "accepted: " << b.toml;
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(b.key), std::string::npos) << msg;
    EXPECT_NE(msg.find(b.value), std::string::npos) << msg;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadConfig,
    ::testing::Values(
        BadCase{"[particles]\ndiamter = 0.002\n", "particles.diamter", "0.002"},
        BadCase{"[partikles]\ndiameter = 0.002\n", "partikles", "a table"},
        BadCase{"[particles]\ndiameter = \"big\"\n", "particles.diameter", "\"big\""},
        BadCase{"[particles]\ndiameter = -0.002\n", "particles.diameter", "-0.002"},
        BadCase{"[particles]\nrestitution = 1.5\n", "particles.restitution", "1.5"},
        BadCase{"[particles]\nrestitution = 0.0\n", "particles.restitution", "0.0"},
        BadCase{"[particles]\nfriction = -0.1\n", "particles.friction", "-0.1"},
        BadCase{"[particles]\npoisson_ratio = 0.5\n", "particles.poisson_ratio", "0.5"},
        BadCase{"[intruders]\ngap_over_d = 200\n", "intruders.gap_over_d", "200"},
        BadCase{"[intruders]\ngap = 0.01\ngap_over_d = 3\n", "intruders.gap", "0.01"},
        BadCase{"[intruders]\nshape = \"cone\"\n", "intruders.shape", "\"cone\""},
        BadCase{"[intruders]\nlength = 0.3\n", "intruders.length", "0.3"},
        BadCase{"[intruders]\ndepth = 0.2\n", "intruders.depth", "0.2"},
        BadCase{"[run]\ntimestep = 5e-5\n", "run.timestep", "5e-05"},
        BadCase{"[run]\nthreads = 1.5\n", "run.threads", "1.5"},
        BadCase{"[container]\nsize = [0.25]\n", "container.size", "0.25"},
        BadCase{"[particles]\ndiameter_min = 0.001\n", "particles.diameter_max", "missing"},
        BadCase{"[bed]\npacking_fraction = 0.8\n", "bed.packing_fraction", "0.8"},
        BadCase{"[bed]\ncompact_packing_fraction = 0.62\n", "bed.compact_packing_fraction", "0.62"},
        BadCase{"[bed]\ncompact_packing_fraction = 0.2\n", "bed.compact_packing_fraction", "0.2"},
        BadCase{"[bed]\nmethod = \"drop\"\n", "bed.method", "drop"},
        BadCase{"[bed]\nmethod = \"deposit\"\ncompact_packing_fraction = 0.5\n",
                "bed.compact_packing_fraction", "0.5"},
        BadCase{"[bed]\nmethod = \"deposit\"\npacking_fraction = 0.62\n", "bed.packing_fraction",
                "0.62"},
        BadCase{"[bed]\nreplicate = [3, 0.5]\n", "bed.replicate", "0.5"},
        BadCase{"[bed]\nreplicate = 3\n", "bed.replicate", "3"},
        BadCase{"[bed]\nreplicate = [30, 1]\n", "bed.replicate", "30"},
        BadCase{"[bed]\nmethod = \"deposit\"\nreplicate = [2, 2]\n", "bed.replicate", "2"},
        // Non-finite values, every float key and element (the finite rule of the table).
        BadCase{"[output]\nsnapshot_depths = [nan]\n", "output.snapshot_depths", "nan"},
        BadCase{"[output]\nsnapshot_depths = [0.01, inf]\n", "output.snapshot_depths", "inf"},
        BadCase{"[container]\nsize = [inf, 0.05]\n", "container.size", "inf"},
        BadCase{"[intruders]\nspeed = nan\n", "intruders.speed", "nan"},
        BadCase{"[run]\ntimestep = -inf\n", "run.timestep", "-inf"},
        // Limits: the estimate of grains, memory and steps, and the rules of single keys.
        BadCase{"[container]\nsize = [1e308, 1e308]\n", "container", "grains"},
        BadCase{"[container]\nfill_height = 1e308\n", "container", "fill_height 1e+308"},
        BadCase{"[container]\nsize = [6, 5]\n", "run.allow_large", "GiB"},
        BadCase{"[run]\ntimestep = 1e-300\n", "run.allow_large", "steps"},
        BadCase{"[intruders]\nspeed = 1e-9\n", "run.allow_large", "steps"},
        BadCase{"[intruders]\nstart_clearance = 1e6\n", "run.allow_large", "steps"},
        BadCase{"[intruders]\nspeed = 1e6\n", "intruders.speed", "half the Verlet skin"},
        BadCase{"[intruders]\nspeed = 200\n", "intruders.speed", "200"},
        BadCase{"[[intruders]]\nshape = \"sphere\"\nmotion = \"free\"\ndensity = 7800\n"
                "depth = 0.02\n",
                "run.duration", "never reach"},
        BadCase{"[bed]\nsettle_check_interval = 1e6\n", "bed.settle_check_interval", "1000000"},
        BadCase{"[particles]\ndiameter = 0.006\n[container]\nsize = [0.12, 0.10]\n"
                "fill_height = 0.08\n[intruders]\ndepth = 0.05\n[bed]\nwall_margin_over_d = 10\n",
                "bed.wall_margin_over_d", "10"}),
    [](const ::testing::TestParamInfo<BadCase>& param_info) {
      std::string name = param_info.param.key;
      for (char& c : name)
        if (c == '.') c = '_';
      return name + "_" + std::to_string(param_info.index);
    });

TEST(Config, OverrideErrorsAreClear) {
  EXPECT_THROW(parse_run_config("", "t", {"nokeyvalue"}), ConfigError);
  try {
    parse_run_config("", "t", {"intruders.speed=-1"});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("intruders.speed = -1"), std::string::npos) << e.what();
  }
}

TEST(Config, LargeRunsNeedAllowLarge) {
  const RunConfig c = parse_run_config("", "t", {"container.size=[6, 5]", "run.allow_large=true"});
  EXPECT_TRUE(c.run.allow_large);
  const RunEstimate e = estimate_run(c);
  EXPECT_GT(e.grains, 4e8);  // 6 m x 5 m x 0.1 m of 2 mm grains
  EXPECT_GT(e.memory_bytes, kMaxMemoryBytes);
  // The paper's case lies within the limits: 0.6 of 0.25 x 0.25 x 0.1 m^3 in 2 mm grains.
  const RunEstimate paper = estimate_run(parse_run_config("", "t"));
  EXPECT_NEAR(paper.grains, 0.6 * 0.25 * 0.25 * 0.1 / (M_PI / 6 * 8e-9), 1.0);
  EXPECT_NEAR(paper.run_steps, (0.08 + 0.5e-3 + 2e-3) / 5e-6, 1.0);
  EXPECT_DOUBLE_EQ(paper.bed_steps, 5.0 / 5e-6);
  // More grains than 32-bit ids: refused even with run.allow_large.
  EXPECT_THROW(parse_run_config("", "t", {"container.size=[1e308, 1e308]", "run.allow_large=true"}),
               ConfigError);
  // The key is written only when set (fingerprints of other runs stay the same) and leaves
  // the bed-cache key alone.
  EXPECT_EQ(config_to_toml(parse_run_config("", "t")).find("allow_large"), std::string::npos);
  const RunConfig allowed = parse_run_config("", "t", {"run.allow_large=true"});
  EXPECT_EQ(bed_cache_key(allowed), bed_cache_key(parse_run_config("", "t")));
  EXPECT_NE(config_to_toml(allowed).find("allow_large = true"), std::string::npos);
}

TEST(Config, MessagesNameUnknownTablesAndNearestKeys) {
  const auto message = [](const std::string& toml, const std::vector<std::string>& set = {}) {
    try {
      parse_run_config(toml, "t.toml", set);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string typo = message("[intruder]\ndepth = 0.05\n");
  EXPECT_NE(typo.find("unknown table [intruder]"), std::string::npos) << typo;
  EXPECT_NE(typo.find("did you mean [intruders]?"), std::string::npos) << typo;
  const std::string key = message("[particles]\ndiamter = 0.002\n");
  EXPECT_NE(key.find("did you mean diameter?"), std::string::npos) << key;
  // A key that is no dotted name, and a line break inside a --set value.
  const std::string dot = message("", {".diameter=1"});
  EXPECT_NE(dot.find("'.diameter' is not a key"), std::string::npos) << dot;
  const std::string line = message("", {"particles.diameter=0.002\nparticles.density=2"});
  EXPECT_NE(line.find("line break"), std::string::npos) << line;
  // Offending values are echoed cut to 80 characters and their length.
  const std::string big = message("[particles]\ndiameter = \"" + std::string(10000, 'x') + "\"\n");
  EXPECT_LT(big.size(), 600u) << big.substr(0, 600);
  EXPECT_NE(big.find("(10002 bytes)"), std::string::npos) << big.substr(0, 600);
  const std::string big_key = message("", {std::string(100000, 'k') + ".x=1"});
  EXPECT_LT(big_key.size(), 600u);
  // Floats in their shortest round-trip form.
  const std::string speed = message("", {"intruders.speed=0.06", "run.timestep=1e-300"});
  EXPECT_EQ(speed.find("0.0599999"), std::string::npos) << speed;
  // A directory is no config file.
  const std::string dir = [] {
    try {
      load_run_config(INTRUDE_SOURCE_DIR "/examples");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  }();
  EXPECT_NE(dir.find("is a directory"), std::string::npos) << dir;
}

TEST(Config, SyntaxErrorNamesTheFileAndLine) {
  try {
    parse_run_config("[particles]\ndiameter = = 2\n", "broken.toml");
    FAIL();
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("broken.toml"), std::string::npos) << msg;
    EXPECT_NE(msg.find("line 2"), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace intrude
