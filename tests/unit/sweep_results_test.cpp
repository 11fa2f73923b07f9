// Sweep results without running anything: rows from summary.json, per-gap mean and spread over
// seeds, seed peaks, curves grouped by the other varied keys, and the sweep.csv text.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

#include "intrude/sweep/results.hpp"

namespace intrude {
namespace {

using nlohmann::json;

json summary(double gap, double d, double work, const char* shape = "square") {
  return {{"work_J", work},
          {"particles", 500},
          {"wall_time_s", 12.5},
          {"config",
           {{"particles", {{"diameter", d}}},
            {"intruders", {{"gap", gap}, {"shape", shape}, {"width", 0.005}, {"length", 0.05}}}}}};
}

SweepCase make_case(const std::string& name, std::map<std::string, std::string> varied) {
  SweepCase c;
  c.name = name;
  c.varied = std::move(varied);
  return c;
}

TEST(SweepResults, GapOverDFromTheResolvedConfig) {
  EXPECT_DOUBLE_EQ(gap_over_d_of(summary(0.012, 0.004, 1)["config"]), 3.0);
  const json range = {{"particles", {{"diameter_min", 0.003}, {"diameter_max", 0.005}}},
                      {"intruders", {{"gap", 0.008}}}};
  EXPECT_DOUBLE_EQ(gap_over_d_of(range), 2.0);
}

TEST(SweepResults, CaseRowSplitsCurveAndSeed) {
  const CaseResult r = case_result(make_case("c", {{"intruders.gap_over_d", "2"},
                                                   {"bed.seed", "7"},
                                                   {"intruders.shape", "cylinder"},
                                                   {"intruders.speed", "2"}}),
                                   summary(0.008, 0.004, 0.5, "cylinder"));
  EXPECT_EQ(r.seed, "7");
  EXPECT_EQ(r.curve, "intruders.shape=cylinder,intruders.speed=2");
  EXPECT_DOUBLE_EQ(r.gap_over_d, 2.0);
  EXPECT_EQ(r.work, 0.5);
  EXPECT_DOUBLE_EQ(r.area, rod_reference_area(false, 0.005, 0.05));
  EXPECT_EQ(r.particles, 500u);
  EXPECT_EQ(r.wall_time, 12.5);
}

// A case that is a run of [[intruders]] (a "bodies" array, no work_J): its W is the sum of its
// bodies' work, and it has no rods' reference area (its W/A column stays empty).
TEST(SweepResults, BodiesRunRowSumsTheBodiesWork) {
  const json s = {{"bodies", {{{"name", "a"}, {"work_J", 0.25}}, {{"name", "b"}, {"work_J", 0.5}}}},
                  {"particles", 500},
                  {"wall_time_s", 3.0},
                  {"config",
                   {{"particles", {{"diameter", 0.006}}},
                    {"run", {{"duration", 0.1}}},
                    {"intruders", {{{"name", "a"}, {"shape", "plate"}}}}}}};
  const CaseResult r = case_result(make_case("p", {{"bed.seed", "1"}}), s);
  EXPECT_DOUBLE_EQ(r.work, 0.75);
  EXPECT_EQ(r.area, 0.0);
  const auto curves = analyze_curves({r});
  const std::string csv = sweep_csv({"bed.seed"}, {r}, curves);
  EXPECT_NE(csv.find(",0.75,1,1,,500,"), std::string::npos) << csv;
}

TEST(SweepResults, MeanAndSpreadOverSeedsAtEachGap) {
  // Gaps equal up to rounding (3 written as 0.012 / 0.004) are one point.
  const std::vector<CurvePoint> p =
      mean_over_seeds({{2.0, 1.0}, {0.012 / 0.004, 4.0}, {3.0, 6.0}, {1.0, 2.0}, {2.0, 3.0}});
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0].gap_over_d, 1.0);
  EXPECT_EQ(p[0].seeds, 1);
  EXPECT_EQ(p[0].spread, 0.0);
  EXPECT_EQ(p[1].gap_over_d, 2.0);
  EXPECT_EQ(p[1].work, 2.0);
  EXPECT_DOUBLE_EQ(p[1].spread, std::sqrt(2.0));  // sample standard deviation of {1, 3}
  EXPECT_EQ(p[2].gap_over_d, 3.0);
  EXPECT_EQ(p[2].work, 5.0);
  EXPECT_EQ(p[2].seeds, 2);
}

TEST(SweepResults, SeedPeaksNeedTwoSeeds) {
  EXPECT_TRUE(seed_peaks({{"", {{1.0, 2.0}, {2.0, 3.0}}}}).empty());
  const std::vector<double> peaks =
      seed_peaks({{"2", {{1.0, 5.0}, {2.0, 3.0}}}, {"1", {{1.0, 2.0}, {3.0, 3.0}, {4.0, 3.0}}}});
  EXPECT_EQ(peaks, (std::vector<double>{3.0, 1.0}));  // seeds in name order; first of equal maxima
}

TEST(SweepResults, CurvesAndCsv) {
  std::vector<CaseResult> rows;
  const double gaps[] = {0, 1, 3};
  const double works[] = {0.2, 0.5, 0.4};
  for (const char* shape : {"square", "cylinder"})
    for (int k = 0; k < 3; ++k) {
      const std::string g = fmt::format("{}", gaps[k]);
      rows.push_back(case_result(
          make_case(std::string(shape) + g,
                    {{"intruders.gap_over_d", g}, {"intruders.shape", shape}}),
          summary(gaps[k] * 0.004, 0.004, works[k] * (shape[0] == 's' ? 1.0 : 2.0), shape)));
    }
  const auto curves = analyze_curves(rows);
  ASSERT_EQ(curves.size(), 2u);
  const CurveResult& sq = curves.at("intruders.shape=square");
  EXPECT_EQ(sq.summary.w_star, 0.5);
  EXPECT_EQ(sq.summary.peak_gap_over_d, 1.0);
  EXPECT_EQ(curves.at("intruders.shape=cylinder").summary.w_star, 1.0);
  EXPECT_DOUBLE_EQ(sq.area, rod_reference_area(true, 0.005, 0.05));

  const std::string csv = sweep_csv({"intruders.gap_over_d", "intruders.shape"}, rows, curves);
  const std::string header =
      "case,intruders.gap_over_d,intruders.shape,gap_over_d,work_J,W_over_Wstar,is_peak,"
      "W_over_A_J_per_m2,particles,wall_time_s\n";
  ASSERT_EQ(csv.substr(0, header.size()), header);
  EXPECT_NE(csv.find("\nsquare1,1,square,1,0.5,1,1,2000,500,12.5\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\nsquare3,3,square,3,0.4,0.8,0,1600,500,12.5\n"), std::string::npos) << csv;

  const json j = curves_json(curves);
  EXPECT_EQ(j.at("intruders.shape=square").at("points").size(), 3u);
  EXPECT_EQ(j.at("intruders.shape=square").at("W_star_J"), 0.5);
  EXPECT_EQ(j.at("intruders.shape=square").at("plateau_from_gap_over_d"), 11.0);
}

TEST(SweepResults, NoGapBeyondThePlateauStartIsNoPlateau) {
  std::vector<CaseResult> rows;
  for (int g : {1, 3, 5})
    rows.push_back(case_result(
        make_case(fmt::format("g{}", g), {{"intruders.gap_over_d", fmt::format("{}", g)}}),
        summary(g * 0.004, 0.004, 0.1 * g)));
  const json all = curves_json(analyze_curves(rows)).at("all");
  EXPECT_TRUE(all.at("plateau_J").is_null()) << all.dump();
  EXPECT_TRUE(all.at("peak_over_plateau").is_null()) << all.dump();
  EXPECT_EQ(all.at("plateau_points"), 0);
  EXPECT_NE(all.at("plateau_note").get<std::string>().find("no plateau"), std::string::npos);
}

TEST(SweepResults, OneUnnamedCurveIsAll) {
  const std::vector<CaseResult> rows{
      case_result(make_case("a", {{"intruders.gap_over_d", "1"}}), summary(0.004, 0.004, 0.3))};
  const json j = curves_json(analyze_curves(rows));
  EXPECT_TRUE(j.contains("all"));
}

}  // namespace
}  // namespace intrude
