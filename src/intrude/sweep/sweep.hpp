// Sweeps: a base config plus keys to vary (Cartesian product or zipped lists), expanded into
// cases with their `--set` overrides; and the analysis of W over a curve of gaps (W*, the peak
// and its uncertainty, the plateau for s/d > 11, W/A as in Pravin et al. 2021 Sec. III.A).
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace intrude {

struct SweepSpec {
  std::string base;               // path of the base run config
  bool zip = false;               // false: Cartesian product of the lists
  std::vector<std::string> keys;  // varied keys, sorted by name (TOML tables are unordered)
  std::vector<std::vector<std::string>> values;  // TOML value text per key
  std::vector<std::string> fixed;                // "key=value" applied to every case
  int threads = 0;                               // total thread budget (0: all cores)
  int threads_per_case = 1;
};

struct SweepCase {
  std::string name;                           // directory name, e.g. "gap_over_d=3,seed=1"
  std::vector<std::string> overrides;         // fixed + varied, as --set arguments
  std::map<std::string, std::string> varied;  // key -> value text
};

// Parses a sweep TOML (base path resolved relative to the sweep file's directory).
SweepSpec parse_sweep(const std::string& toml_text, const std::string& source,
                      const std::string& sweep_dir);
SweepSpec load_sweep(const std::string& path);
std::vector<SweepCase> expand_sweep(const SweepSpec& spec);

// One point of a W(s/d) curve.
struct CurvePoint {
  double gap_over_d;
  double work;    // J, mean over bed seeds
  double spread;  // J, standard deviation over bed seeds (0 with one seed)
  int seeds;
};

struct CurveSummary {
  double w_star = 0.0;  // largest mean W, J
  double peak_gap_over_d = 0.0;
  double peak_uncertainty = 0.0;  // in s/d: spacing resolution and bed-to-bed spread
  double plateau = 0.0;           // mean W over s/d > plateau_from, J (0 if no such points)
  int plateau_points = 0;
  double peak_over_plateau = 0.0;
};

// plateau_from: s/d beyond which W is averaged as the plateau (the paper: ~11).
// seed_peaks: the peak location of each bed seed's own curve (may be empty).
CurveSummary summarize_curve(const std::vector<CurvePoint>& points, double plateau_from,
                             const std::vector<double>& seed_peaks);

// Area over which force chains originate (Sec. III.A): A_s = 2 R L for squares (R = D/2),
// A_c = pi R L / 2 for cylinders.
double rod_reference_area(bool square, double width, double length);

}  // namespace intrude
