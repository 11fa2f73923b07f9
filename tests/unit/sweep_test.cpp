// Sweep expansion (product, zip, errors) and W(s/d) curve analysis on synthetic curves.
#include "intrude/sweep/sweep.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "intrude/io/config.hpp"

namespace intrude {
namespace {

namespace fs = std::filesystem;

class SweepFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("intrude_sweep_unit_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    std::ofstream(dir_ / "base.toml") << "[particles]\ndiameter = 0.004\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  SweepSpec parse(const std::string& text) { return parse_sweep(text, "s.toml", dir_.string()); }
  fs::path dir_;
};

TEST_F(SweepFile, ProductExpandsEveryCombination) {
  const SweepSpec s = parse(R"(base = "base.toml"
[vary]
"intruders.gap_over_d" = [0, 1.5, 3]
"intruders.shape" = ["square", "cylinder"]
[set]
"particles.friction" = 0.8
)");
  const auto cases = expand_sweep(s);
  ASSERT_EQ(cases.size(), 6u);
  std::set<std::string> names;
  for (const auto& c : cases) {
    names.insert(c.name);
    EXPECT_EQ(c.overrides.front(), "particles.friction=0.8");
    const RunConfig cfg = parse_run_config("[particles]\ndiameter = 0.004\n", "base", c.overrides);
    EXPECT_DOUBLE_EQ(cfg.particles.friction, 0.8);
  }
  EXPECT_EQ(names.size(), 6u);  // distinct run directories
  EXPECT_TRUE(names.count("gap_over_d=1.5,shape=cylinder")) << *names.begin();
}

TEST_F(SweepFile, ArrayValuesNameCasesInShortestFloats) {
  const SweepSpec s = parse(R"(base = "base.toml"
[vary]
"container.size" = [[0.12, 0.06], [0.1, 0.1]]
)");
  const auto cases = expand_sweep(s);
  ASSERT_EQ(cases.size(), 2u);
  EXPECT_EQ(cases[0].varied.at("container.size"), "[ 0.12, 0.06 ]");
  EXPECT_EQ(cases[1].overrides.back(), "container.size=[ 0.1, 0.1 ]");
}

TEST_F(SweepFile, ZipPairsListsElementwise) {
  const SweepSpec s = parse(R"(base = "base.toml"
mode = "zip"
[vary]
"intruders.gap_over_d" = [0, 2]
"bed.seed" = [5, 6]
)");
  const auto cases = expand_sweep(s);
  ASSERT_EQ(cases.size(), 2u);
  EXPECT_EQ(cases[0].varied.at("bed.seed"), "5");
  EXPECT_EQ(cases[0].varied.at("intruders.gap_over_d"), "0");
  EXPECT_EQ(cases[1].varied.at("bed.seed"), "6");
}

TEST_F(SweepFile, ErrorsNameTheProblem) {
  auto message = [&](const std::string& text) {
    try {
      parse(text);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("base = \"base.toml\"\n[vary]\n\"intruders.gap_over_d\" = []\n")
                .find("must not be empty"),
            std::string::npos);
  EXPECT_NE(message("base = \"base.toml\"\n[vary]\n\"intruders.gap_ovr_d\" = [1]\n")
                .find("intruders.gap_ovr_d"),
            std::string::npos);
  EXPECT_NE(message("base = \"base.toml\"\nmode = \"zip\"\n[vary]\n\"bed.seed\" = [1, "
                    "2]\n\"intruders.gap_over_d\" = [1]\n")
                .find("equal length"),
            std::string::npos);
  EXPECT_NE(message("[vary]\n\"bed.seed\" = [1]\n").find("base"), std::string::npos);
  EXPECT_NE(message("base = \"base.toml\"\n[vary]\n\"particles.restitution\" = [0.5, 2.0]\n")
                .find("particles.restitution = 2"),
            std::string::npos);
  EXPECT_NE(message("base = \"missing.toml\"\n[vary]\n\"bed.seed\" = [1]\n").find("missing.toml"),
            std::string::npos);
  EXPECT_NE(message("base = \"base.toml\"\nbogus = 1\n[vary]\n\"bed.seed\" = [1]\n").find("bogus"),
            std::string::npos);
}

// Each case is a directory and a row: two cases of one name are refused, naming both.
TEST_F(SweepFile, CasesOfOneNameAreRefused) {
  auto message = [&](const std::string& vary) {
    try {
      parse("base = \"base.toml\"\n[vary]\n" + vary);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string same_number = message("\"intruders.gap_over_d\" = [1, 1.0]\n");
  EXPECT_NE(same_number.find("get the directory name 'gap_over_d=1'"), std::string::npos)
      << same_number;
  const std::string slash = message("\"bed.cache_dir\" = [\"/tmp/x/beds\", \"/tmp/x_beds\"]\n");
  EXPECT_NE(slash.find("get the directory name"), std::string::npos) << slash;
  EXPECT_NE(slash.find("bed.cache_dir = /tmp/x/beds"), std::string::npos) << slash;
  EXPECT_NE(slash.find("bed.cache_dir = /tmp/x_beds"), std::string::npos) << slash;
  EXPECT_EQ(message("\"intruders.gap_over_d\" = [1, 1.5]\n"), "accepted");
}

TEST(SweepExamples, EveryShippedSweepIsValid) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(fs::path(INTRUDE_SOURCE_DIR) / "examples/paper")) {
    if (e.path().extension() != ".toml" || e.path().filename() == "reduced.toml") continue;
    EXPECT_NO_THROW({
      const SweepSpec s = load_sweep(e.path().string());
      EXPECT_GT(expand_sweep(s).size(), 1u);
    }) << e.path();
    ++n;
  }
  EXPECT_GE(n, 6);
}

TEST(Curve, PeakPlateauAndUncertaintyOfASyntheticCurve) {
  // W = plateau + bump at s/d = 3: peak 25 % above the plateau.
  std::vector<CurvePoint> pts;
  for (double g : {0.0, 1.0, 2.0, 3.0, 4.0, 6.0, 10.0, 12.0, 15.0, 20.0})
    pts.push_back(
        {g, 0.4 * (1.0 + 0.25 * std::exp(-std::pow(g - 3.0, 2) / 2.0)) - (g == 0 ? 0.1 : 0.0), 0.0,
         1});
  const CurveSummary s = summarize_curve(pts, 11.0, {});
  EXPECT_DOUBLE_EQ(s.peak_gap_over_d, 3.0);
  EXPECT_NEAR(s.w_star, 0.5, 1e-12);
  EXPECT_EQ(s.plateau_points, 3);  // 12, 15, 20
  EXPECT_NEAR(s.plateau, 0.4, 1e-6);
  EXPECT_NEAR(s.peak_over_plateau, 1.25, 1e-5);
  EXPECT_DOUBLE_EQ(s.peak_uncertainty, 0.5);  // half the spacing to the neighbours
  // Bed-to-bed spread of the peak adds in quadrature.
  const CurveSummary t = summarize_curve(pts, 11.0, {2.0, 3.0, 4.0});
  EXPECT_NEAR(t.peak_uncertainty, std::hypot(0.5, 1.0), 1e-12);
}

TEST(Curve, ReferenceAreasFollowTheQuarterPerimeter) {
  // Sec. III.A: A_s = 2 R L, A_c = pi R L / 2, ratio 4 / pi.
  EXPECT_NEAR(rod_reference_area(true, 0.005, 0.05) / rod_reference_area(false, 0.005, 0.05),
              4.0 / 3.141592653589793, 1e-12);
  EXPECT_DOUBLE_EQ(rod_reference_area(true, 0.005, 0.05), 2 * 0.0025 * 0.05);
}

}  // namespace
}  // namespace intrude
