// Sweep files, their expansion into cases, and W(s/d) curve analysis.
#include "intrude/sweep/sweep.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "intrude/io/config.hpp"
#include "intrude/io/toml_reader.hpp"

namespace intrude {

namespace {

std::string value_text(const toml::node& n) {
  if (const toml::array* a = n.as_array()) {  // as toml++ writes arrays, floats shortest
    std::string s = "[ ";
    for (std::size_t i = 0; i < a->size(); ++i) s += (i ? ", " : "") + value_text((*a)[i]);
    return s + " ]";
  }
  std::ostringstream s;
  n.visit([&](const auto& v) {
    if constexpr (toml::is_string<decltype(v)>)
      s << v.get();  // bare word: --set reads it back as a string
    else if constexpr (toml::is_floating_point<decltype(v)>)
      s << fmt::format("{}", v.get());
    else
      s << v;
  });
  return s.str();
}

// The short name of a key for directory names: the part after the last dot.
std::string short_key(const std::string& key) {
  const auto dot = key.rfind('.');
  return dot == std::string::npos ? key : key.substr(dot + 1);
}

}  // namespace

SweepSpec parse_sweep(const std::string& toml_text, const std::string& source,
                      const std::string& sweep_dir) {
  toml::table root = parse_toml(toml_text, source, "sweep");
  SweepSpec spec;
  Reader r(root);
  r.string("base", spec.base);
  if (spec.base.empty()) fail("base", "missing", "is required: the path of the base run config");
  if (std::filesystem::path(spec.base).is_relative())
    spec.base = (std::filesystem::path(sweep_dir) / spec.base).string();
  std::string mode = "product";
  r.string("mode", mode);
  if (mode != "product" && mode != "zip")
    fail("mode", "\"" + mode + "\"", "must be \"product\" or \"zip\"");
  spec.zip = mode == "zip";
  std::int64_t threads = 0, per_case = 1;
  r.integer("threads", threads, 0, 1024, "must be 0 (all cores) or 1..1024");
  r.integer("threads_per_case", per_case, 1, 1024, "must be 1..1024");
  spec.threads = static_cast<int>(threads);
  spec.threads_per_case = static_cast<int>(per_case);
  // [vary] and [set] hold dotted config keys as quoted names: "intruders.gap_over_d" = [...]
  const toml::node* vary = r.get("vary");
  const toml::node* set = r.get("set");
  for (const auto& [k, v] : root)
    if (k.str() != "base" && k.str() != "mode" && k.str() != "threads" &&
        k.str() != "threads_per_case" && k.str() != "vary" && k.str() != "set")
      fail(std::string(k.str()), describe(v),
           "unknown key; a sweep has base, mode, threads, threads_per_case, [vary] and [set]");
  if (!vary || !vary->is_table() || vary->as_table()->empty())
    fail("vary", vary ? describe(*vary) : "missing",
         "must be a table of config keys to lists of values, e.g. \"intruders.gap_over_d\" = [0, "
         "1, 2]");
  for (const auto& [k, v] : *vary->as_table()) {
    const std::string key(k.str());
    if (v.is_table())
      fail("vary." + key, "a table",
           "write dotted config keys in quotes: \"" + key + ".name\" = [...]");
    const toml::array* a = v.as_array();
    if (!a) fail("vary.\"" + key + "\"", describe(v), "must be a list of values");
    if (a->empty()) fail("vary.\"" + key + "\"", "[]", "must not be empty");
    spec.keys.push_back(key);
    std::vector<std::string> vals;
    for (const auto& item : *a) vals.push_back(value_text(item));
    spec.values.push_back(vals);
  }
  if (spec.zip)
    for (std::size_t k = 1; k < spec.keys.size(); ++k)
      if (spec.values[k].size() != spec.values[0].size())
        fail("vary.\"" + spec.keys[k] + "\"", fmt::format("{} values", spec.values[k].size()),
             fmt::format("mode = \"zip\" needs lists of equal length ({} has {})", spec.keys[0],
                         spec.values[0].size()));
  if (set) {
    if (!set->is_table()) fail("set", describe(*set), "must be a table of config keys to values");
    for (const auto& [k, v] : *set->as_table()) {
      if (v.is_table())
        fail("set." + std::string(k.str()), "a table", "write dotted config keys in quotes");
      spec.fixed.push_back(std::string(k.str()) + "=" + value_text(v));
    }
  }
  // Every case must be a valid config: check each key and value against the base now.
  std::ifstream base_in(spec.base);
  if (!base_in || std::filesystem::is_directory(spec.base))
    fail("base", "\"" + spec.base + "\"", "cannot be read as a config file");
  std::stringstream base_text;
  base_text << base_in.rdbuf();
  const std::vector<SweepCase> cases = expand_sweep(spec);
  for (const SweepCase& c : cases) {
    try {
      (void)parse_run_config(base_text.str(), spec.base, c.overrides);
    } catch (const ConfigError& e) {
      throw ConfigError(fmt::format("sweep error: case {}: {}", c.name, e.what()));
    }
  }
  // Each case is a directory: two cases of one name would write one directory and two rows.
  std::map<std::string, const SweepCase*> by_name;
  for (const SweepCase& c : cases) {
    const auto [it, fresh] = by_name.emplace(c.name, &c);
    if (fresh) continue;
    const auto values = [](const SweepCase& x) {
      std::string v;
      for (const auto& [k, text] : x.varied) v += (v.empty() ? "" : ", ") + k + " = " + text;
      return v;
    };
    throw ConfigError(fmt::format(
        "sweep error: two cases get the directory name '{}' ({} and {}): a value is listed "
        "twice (1 and 1.0 are one number) or differs only in a '/', ' ', '\"', '[' or ']', "
        "which names write as '_'",
        c.name, values(*it->second), values(c)));
  }
  return spec;
}

SweepSpec load_sweep(const std::string& path) {
  if (std::filesystem::is_directory(path))
    throw ConfigError("sweep error: '" + path + "' is a directory; give a sweep file");
  std::ifstream in(path);
  if (!in) throw ConfigError("sweep error: cannot read sweep file '" + path + "'");
  std::stringstream s;
  s << in.rdbuf();
  return parse_sweep(s.str(), path, std::filesystem::path(path).parent_path().string());
}

std::vector<SweepCase> expand_sweep(const SweepSpec& spec) {
  std::vector<SweepCase> cases;
  const std::size_t nk = spec.keys.size();
  std::size_t total = spec.zip ? spec.values[0].size() : 1;
  if (!spec.zip)
    for (const auto& v : spec.values) total *= v.size();
  for (std::size_t c = 0; c < total; ++c) {
    SweepCase sc;
    sc.overrides = spec.fixed;
    std::size_t rest = c;
    // Product: the last key varies fastest.
    std::vector<std::size_t> idx(nk);
    for (std::size_t k = nk; k-- > 0;) {
      if (spec.zip) {
        idx[k] = c;
      } else {
        idx[k] = rest % spec.values[k].size();
        rest /= spec.values[k].size();
      }
    }
    for (std::size_t k = 0; k < nk; ++k) {
      const std::string& v = spec.values[k][idx[k]];
      sc.overrides.push_back(spec.keys[k] + "=" + v);
      sc.varied[spec.keys[k]] = v;
      if (k) sc.name.push_back(',');
      sc.name.append(short_key(spec.keys[k])).append("=").append(v);
    }
    for (char& ch : sc.name)
      if (ch == '/' || ch == ' ' || ch == '"' || ch == '[' || ch == ']') ch = '_';
    cases.push_back(sc);
  }
  return cases;
}

CurveSummary summarize_curve(const std::vector<CurvePoint>& points_in, double plateau_from,
                             const std::vector<double>& seed_peaks) {
  CurveSummary s;
  if (points_in.empty()) return s;
  std::vector<CurvePoint> p = points_in;
  std::sort(p.begin(), p.end(),
            [](const auto& a, const auto& b) { return a.gap_over_d < b.gap_over_d; });
  std::size_t best = 0;
  for (std::size_t k = 1; k < p.size(); ++k)
    if (p[k].work > p[best].work) best = k;
  s.w_star = p[best].work;
  s.peak_gap_over_d = p[best].gap_over_d;
  // Resolution: half the spacing to the neighbouring sampled gaps (the larger side).
  double resolution = 0.0;
  if (best > 0)
    resolution = std::max(resolution, 0.5 * (p[best].gap_over_d - p[best - 1].gap_over_d));
  if (best + 1 < p.size())
    resolution = std::max(resolution, 0.5 * (p[best + 1].gap_over_d - p[best].gap_over_d));
  // Bed-to-bed: standard deviation of the seeds' own peak locations.
  double spread = 0.0;
  if (seed_peaks.size() > 1) {
    double m = 0.0;
    for (double x : seed_peaks) m += x;
    m /= static_cast<double>(seed_peaks.size());
    for (double x : seed_peaks) spread += (x - m) * (x - m);
    spread = std::sqrt(spread / static_cast<double>(seed_peaks.size() - 1));
  }
  s.peak_uncertainty = std::hypot(resolution, spread);
  double sum = 0.0;
  for (const auto& q : p)
    if (q.gap_over_d > plateau_from) {
      sum += q.work;
      ++s.plateau_points;
    }
  if (s.plateau_points > 0) {
    s.plateau = sum / s.plateau_points;
    s.peak_over_plateau = s.w_star / s.plateau;
  }
  return s;
}

double rod_reference_area(bool square, double width, double length) {
  const double r = 0.5 * width;
  return square ? 2.0 * r * length : std::numbers::pi * r * length / 2.0;
}

}  // namespace intrude
