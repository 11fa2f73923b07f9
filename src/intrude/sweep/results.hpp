// The results of a sweep: one row per finished case (from its summary.json), the rows grouped
// into W(s/d) curves by the varied keys other than the gap and the bed seed, the mean and
// spread of W over bed seeds at each gap, each seed's own peak, and the sweep.csv and
// sweep.json tables.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "intrude/sweep/sweep.hpp"

namespace intrude {

// W at or beyond this s/d is averaged as the plateau (the paper: ~11).
inline constexpr double kPlateauFromGapOverD = 11.0;

// One finished case.
struct CaseResult {
  std::string name;                           // the case's directory name
  std::map<std::string, std::string> varied;  // varied key -> value text
  std::string curve;  // "key=value,..." of the varied keys but the gap and bed.seed ("" if none)
  std::string seed;   // value text of bed.seed if it is varied, else ""
  double gap_over_d = 0.0;
  double work = 0.0;  // J
  double area = 0.0;  // m^2, rod_reference_area (0: a run of [[intruders]], no rods)
  std::size_t particles = 0;
  double wall_time = 0.0;  // s
};

// s/d of a run from its resolved config (summary.json's "config"): intruders.gap_over_d as
// config_from_json resolves it (configs written without the key: the gap over the mean diameter).
double gap_over_d_of(const nlohmann::json& resolved_config);

// A case's row from its summary.json.
CaseResult case_result(const SweepCase& c, const nlohmann::json& summary);

// W at one gap over several bed seeds.
struct GapWork {
  double gap_over_d;
  double work;  // J
};

// The points of a curve: one per gap (gaps within rounding to 1e-9 merged), in increasing gap,
// with the mean of W over the cases at that gap and its sample standard deviation (0 with one).
std::vector<CurvePoint> mean_over_seeds(const std::vector<GapWork>& cases);

// The gap of largest W of each seed's own curve, seeds in name order; empty unless there are
// at least two seeds.
std::vector<double> seed_peaks(const std::map<std::string, std::vector<GapWork>>& by_seed);

struct CurveResult {
  std::vector<CurvePoint> points;
  std::vector<double> seed_peaks;
  CurveSummary summary;
  double area = 0.0;  // m^2, of the curve's first case
};

// The curves of the rows, by curve name.
std::map<std::string, CurveResult> analyze_curves(const std::vector<CaseResult>& rows);

// sweep.csv: case, the varied keys (in `keys` order), gap_over_d, work_J, W_over_Wstar, is_peak,
// W_over_A_J_per_m2, particles, wall_time_s.
std::string sweep_csv(const std::vector<std::string>& keys, const std::vector<CaseResult>& rows,
                      const std::map<std::string, CurveResult>& curves);

// The "curves" object of sweep.json (the curve without a name is "all").
nlohmann::json curves_json(const std::map<std::string, CurveResult>& curves);

}  // namespace intrude
