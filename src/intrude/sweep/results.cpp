// Sweep results: rows from summary.json, per-gap statistics over seeds, curves and tables.
#include "intrude/sweep/results.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "intrude/io/config.hpp"

namespace intrude {

using nlohmann::json;

double gap_over_d_of(const json& resolved_config) {
  return config_from_json(resolved_config).intruders.gap_over_d;
}

CaseResult case_result(const SweepCase& c, const json& summary) {
  CaseResult r;
  r.name = c.name;
  r.varied = c.varied;
  const json& cfg = summary.at("config");
  r.gap_over_d = gap_over_d_of(cfg);
  if (summary.contains("bodies")) {
    // A run of [[intruders]]: the work of all its bodies; no rods, so no reference area (0).
    r.work = 0.0;
    for (const json& b : summary.at("bodies")) r.work += b.at("work_J").get<double>();
  } else {
    r.work = summary.at("work_J").get<double>();
    const json& in = cfg.at("intruders");
    r.area = rod_reference_area(in.at("shape") == "square", in.at("width").get<double>(),
                                in.at("length").get<double>());
  }
  r.particles = summary.at("particles").get<std::size_t>();
  r.wall_time = summary.at("wall_time_s").get<double>();
  for (const auto& [k, v] : c.varied) {
    if (k == "intruders.gap_over_d" || k == "intruders.gap") continue;
    if (k == "bed.seed") {
      r.seed = v;
      continue;
    }
    r.curve += (r.curve.empty() ? "" : ",") + k + "=" + v;
  }
  return r;
}

std::vector<CurvePoint> mean_over_seeds(const std::vector<GapWork>& cases) {
  std::map<double, std::vector<double>> at_gap;
  for (const GapWork& c : cases) at_gap[std::round(c.gap_over_d * 1e9) / 1e9].push_back(c.work);
  std::vector<CurvePoint> pts;
  for (const auto& [g, ws] : at_gap) {
    double m = 0, v = 0;
    for (double w : ws) m += w;
    m /= ws.size();
    for (double w : ws) v += (w - m) * (w - m);
    pts.push_back({g, m, ws.size() > 1 ? std::sqrt(v / (ws.size() - 1)) : 0.0, int(ws.size())});
  }
  return pts;
}

std::vector<double> seed_peaks(const std::map<std::string, std::vector<GapWork>>& by_seed) {
  std::vector<double> peaks;
  if (by_seed.size() < 2) return peaks;
  for (const auto& [seed, gw] : by_seed)
    peaks.push_back(std::max_element(gw.begin(), gw.end(), [](const GapWork& a, const GapWork& b) {
                      return a.work < b.work;
                    })->gap_over_d);
  return peaks;
}

std::map<std::string, CurveResult> analyze_curves(const std::vector<CaseResult>& rows) {
  std::map<std::string, std::vector<const CaseResult*>> by_curve;
  for (const CaseResult& r : rows) by_curve[r.curve].push_back(&r);
  std::map<std::string, CurveResult> curves;
  for (const auto& [name, members] : by_curve) {
    std::vector<GapWork> all;
    std::map<std::string, std::vector<GapWork>> by_seed;
    for (const CaseResult* r : members) {
      all.push_back({r->gap_over_d, r->work});
      by_seed[r->seed].push_back({r->gap_over_d, r->work});
    }
    CurveResult& c = curves[name];
    c.points = mean_over_seeds(all);
    c.seed_peaks = seed_peaks(by_seed);
    c.summary = summarize_curve(c.points, kPlateauFromGapOverD, c.seed_peaks);
    c.area = members.front()->area;
  }
  return curves;
}

std::string sweep_csv(const std::vector<std::string>& keys, const std::vector<CaseResult>& rows,
                      const std::map<std::string, CurveResult>& curves) {
  std::string csv = "case";
  for (const auto& k : keys) csv += "," + k;
  csv += ",gap_over_d,work_J,W_over_Wstar,is_peak,W_over_A_J_per_m2,particles,wall_time_s\n";
  for (const CaseResult& r : rows) {
    const CurveSummary& cs = curves.at(r.curve).summary;
    csv += r.name;
    for (const auto& k : keys) csv += "," + r.varied.at(k);
    const bool peak = std::fabs(r.gap_over_d - cs.peak_gap_over_d) < 1e-9;
    const std::string per_area = r.area > 0.0 ? fmt::format("{:.6g}", r.work / r.area) : "";
    csv += fmt::format(",{:.6g},{:.9g},{:.6g},{},{},{},{:.4g}\n", r.gap_over_d, r.work,
                       r.work / cs.w_star, peak ? 1 : 0, per_area, r.particles, r.wall_time);
  }
  return csv;
}

json curves_json(const std::map<std::string, CurveResult>& curves) {
  json out = json::object();
  for (const auto& [name, c] : curves) {
    const CurveSummary& cs = c.summary;
    json points = json::array();
    for (const auto& p : c.points)
      points.push_back(
          {{"gap_over_d", p.gap_over_d},
           {"work_J", p.work},
           {"work_std_J", p.spread},
           {"seeds", p.seeds},
           {"W_over_Wstar", p.work / cs.w_star},
           {"W_over_A_J_per_m2", c.area > 0.0 ? json(p.work / c.area) : json(nullptr)}});
    // No gap beyond the plateau's start: no plateau (null), not a plateau of 0 J.
    const bool plateau = cs.plateau_points > 0;
    json& curve = out[name.empty() ? "all" : name];
    curve = {{"W_star_J", cs.w_star},
             {"peak_gap_over_d", cs.peak_gap_over_d},
             {"peak_gap_over_d_uncertainty", cs.peak_uncertainty},
             {"plateau_J", plateau ? json(cs.plateau) : json(nullptr)},
             {"plateau_points", cs.plateau_points},
             {"plateau_from_gap_over_d", kPlateauFromGapOverD},
             {"peak_over_plateau", plateau ? json(cs.peak_over_plateau) : json(nullptr)},
             {"W_star_over_A_J_per_m2", c.area > 0.0 ? json(cs.w_star / c.area) : json(nullptr)},
             {"reference_area_m2", c.area},
             {"seed_peaks_gap_over_d", c.seed_peaks},
             {"points", points}};
    if (!plateau)
      curve["plateau_note"] = fmt::format("no plateau: no gap of this curve lies beyond s/d = {}",
                                          kPlateauFromGapOverD);
  }
  return out;
}

}  // namespace intrude
