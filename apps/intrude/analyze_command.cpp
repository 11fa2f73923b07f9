// `intrude analyze DIR`: for a run directory (or every case of a sweep directory) reads the
// snapshots and writes DIR/analysis/: velocity profiles below the rods per snapshot, the
// shear-strain-rate map at the snapshot nearest z = 4 cm, normal-force PDFs and very-strong-force
// counts per snapshot, and the strong force-chain segments under the rods (y-z projection).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "intrude/analysis/fields.hpp"
#include "intrude/io/config.hpp"
#include "intrude/io/files.hpp"

namespace intrude::app {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct RunInfo {
  double d, speed, width, length, lx, ly;
};

RunInfo run_info(const fs::path& run) {
  std::ifstream in(run / "summary.json");
  if (!in)
    throw std::runtime_error("no summary.json in '" + run.string() + "': not a finished run");
  const json s = json::parse(in);
  const json& c = s.at("config");
  RunInfo r;
  r.d = config_from_json(c).particles.mean_diameter();
  r.speed = c["intruders"]["speed"].get<double>();
  r.width = c["intruders"]["width"].get<double>();
  r.length = c["intruders"]["length"].get<double>();
  r.lx = c["container"]["size"][0].get<double>();
  r.ly = c["container"]["size"][1].get<double>();
  return r;
}

void analyze_run(const fs::path& run, bool quiet) {
  const RunInfo info = run_info(run);
  const fs::path snaps = run / "snapshots", out = run / "analysis";
  if (!fs::exists(snaps))
    throw std::runtime_error("no snapshots in '" + run.string() + "' (output.snapshots = false?)");
  std::vector<Snapshot> all;
  for (const auto& e : fs::directory_iterator(snaps))
    if (e.path().extension() == ".snap") all.push_back(read_snapshot(e.path().string()));
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.time < b.time; });
  fs::create_directories(out);

  const double d = info.d;
  std::string counts = "label,depth_m,contacts,mean_fn_N,very_strong\n";
  std::string pdf = "label,fn_over_mean,probability_density\n";
  std::string profiles = "label,depth_m,y_over_d,vy_over_U0,vz_over_U0,count\n";
  const Snapshot* at4 = nullptr;
  for (const Snapshot& s : all) {
    const ForceStatistics st = normal_force_statistics(s);
    counts += fmt::format("{},{:.6g},{},{:.6g},{}\n", s.label, s.depth, st.contacts, st.mean,
                          st.very_strong);
    for (std::size_t b = 0; b < st.bin_center.size(); ++b)
      pdf += fmt::format("{},{:.6g},{:.6g}\n", s.label, st.bin_center[b], st.density[b]);
    if (s.rods.size() != 2) continue;  // the bed at rest has no rods
    const double bottom = s.rods[0].center.z - 0.5 * s.rods[0].width;
    ProfileRegion region{s.rods[0].center.x, 0.5 * (s.rods[0].center.y + s.rods[1].center.y),
                         bottom, d};
    for (const ProfileBin& b : velocity_profile(s, region, info.speed))
      if (b.count > 0)
        profiles += fmt::format("{},{:.6g},{:.6g},{:.6g},{:.6g},{}\n", s.label, s.depth, b.y_over_d,
                                b.vy, b.vz, b.count);
    if (!at4 || std::fabs(s.depth - 0.04) < std::fabs(at4->depth - 0.04)) at4 = &s;
  }
  write_text_atomically(out / "force_counts.csv", counts);
  write_text_atomically(out / "force_pdf.csv", pdf);
  write_text_atomically(out / "velocity_profiles.csv", profiles);

  if (at4) {
    // Strain-rate map: grid of spacing d/2 over the rods' length in x, +-(half gap + 12 d) in y,
    // from 12 d below the rods to the top of the grains; kernel width d/2 (Weinhart et al. 2012
    // use w ~ d/2 for DEM coarse graining); averaged along x over the rod length.
    const Snapshot& s = *at4;
    const double h = 0.5 * d, w = 0.5 * d;
    const double xc = s.rods[0].center.x, yc = 0.5 * (s.rods[0].center.y + s.rods[1].center.y);
    const double half_y =
        0.5 * std::fabs(s.rods[1].center.y - s.rods[0].center.y) + s.rods[0].width + 12 * d;
    const double bottom = s.rods[0].center.z - 0.5 * s.rods[0].width;
    double ztop = bottom;
    for (std::size_t i = 0; i < s.position.size(); ++i)
      ztop = std::max(ztop, s.position[i].z + s.radius[i]);
    const Vec3 origin{xc - 0.5 * info.length, yc - half_y, std::max(0.0, bottom - 12 * d)};
    const int nx = static_cast<int>(info.length / h) + 1, ny = static_cast<int>(2 * half_y / h) + 1,
              nz = static_cast<int>((ztop - origin.z) / h) + 1;
    std::vector<double> mass(s.position.size());
    const double rho = 1.0;  // mass-weighted: a common density cancels in velocity = p / rho
    for (std::size_t i = 0; i < mass.size(); ++i)
      mass[i] = rho * s.radius[i] * s.radius[i] * s.radius[i];
    const double mean_mass = rho * std::pow(0.5 * d, 3);
    // Nodes with less than 10 % of the bulk mass density are treated as empty.
    const double bulk_density = 0.6 * mean_mass / (3.14159265358979 / 6.0 * d * d * d) * 1.0;
    const GridField f =
        coarse_grain(s.position, s.velocity, mass, origin, h, nx, ny, nz, w, 0.1 * bulk_density);
    const std::vector<double> eps = strain_rate_magnitude(f);
    // With the strain rate, the coarse-grained velocity (same nodes, same average along x): the
    // stagnation zones are where the grains move down with the rods (V_z / U0 near -1).
    std::string map = "label,y_over_d,z_over_d,strain_rate_per_s,vy_over_U0,vz_over_U0\n";
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j) {
        double sum = 0.0, vy = 0.0, vz = 0.0;
        int n = 0;
        for (int i = 0; i < nx; ++i) {
          const std::size_t node = f.index(i, j, k);
          if (f.density[node] <= f.min_density) continue;
          sum += eps[node];
          vy += f.velocity[node].y;
          vz += f.velocity[node].z;
          ++n;
        }
        const double y = origin.y + j * h - yc, z = origin.z + k * h - bottom;
        const double inv = n ? 1.0 / n : 0.0, u0 = info.speed;
        map += fmt::format("{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g}\n", s.label, y / d, z / d,
                           sum * inv, vy * inv / u0, vz * inv / u0);
      }
    write_text_atomically(out / "strain_rate.csv", map);

    // Force chains: particle pairs with f_n > <f_n> whose centres lie along the rods (|x - xc| <
    // L/2), projected on the y-z plane.
    const ForceStatistics st = normal_force_statistics(s);
    std::string chains = "label,y0_over_d,z0_over_d,y1_over_d,z1_over_d,fn_over_mean\n";
    for (const ContactRecord& c : s.contacts) {
      if (c.b < 0 || c.normal_force <= st.mean) continue;
      const Vec3& a = s.position[c.a];
      const Vec3& b = s.position[static_cast<std::size_t>(c.b)];
      if (std::fabs(a.x - xc) > 0.5 * info.length || std::fabs(b.x - xc) > 0.5 * info.length)
        continue;
      chains += fmt::format("{},{:.5g},{:.5g},{:.5g},{:.5g},{:.5g}\n", s.label, (a.y - yc) / d,
                            (a.z - bottom) / d, (b.y - yc) / d, (b.z - bottom) / d,
                            c.normal_force / st.mean);
    }
    write_text_atomically(out / "force_chains.csv", chains);
  }
  if (!quiet)
    fmt::print("analysed {} ({} snapshots) -> {}\n", run.string(), all.size(), out.string());
}

}  // namespace

int analyze_command(const AnalyzeOptions& o) {
  const fs::path dir = o.dir;
  if (fs::exists(dir / "summary.json")) {
    analyze_run(dir, o.quiet);
    return 0;
  }
  if (fs::exists(dir / "cases")) {
    int n = 0;
    for (const auto& e : fs::directory_iterator(dir / "cases"))
      if (fs::exists(e.path() / "summary.json")) {
        analyze_run(e.path(), o.quiet);
        ++n;
      }
    fmt::print("analysed {} cases of {}\n", n, dir.string());
    return 0;
  }
  // Bad input, as a config error (exit code 2).
  std::error_code ec;
  const std::string why = !fs::exists(dir, ec)         ? "it does not exist"
                          : !fs::is_directory(dir, ec) ? "it is a file"
                                                       : "it has no summary.json and no cases/";
  throw ConfigError("'" + dir.string() + "' is neither a run directory nor a sweep directory (" +
                    why + "): give the --out directory of intrude run or of intrude sweep");
}

}  // namespace intrude::app
