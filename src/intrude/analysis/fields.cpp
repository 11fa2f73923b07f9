// Velocity profiles, coarse graining, strain rate and force statistics of snapshots.
#include "intrude/analysis/fields.hpp"

#include <algorithm>
#include <cmath>

namespace intrude {

std::vector<ProfileBin> velocity_profile(const Snapshot& s, const ProfileRegion& r, double speed) {
  const int nbins = static_cast<int>(std::round(2.0 * r.half_width_d / r.bin_d));
  std::vector<ProfileBin> bins(nbins);
  std::vector<double> sy(nbins, 0.0), sz(nbins, 0.0);
  for (int b = 0; b < nbins; ++b) bins[b] = {-r.half_width_d + (b + 0.5) * r.bin_d, 0, 0, 0};
  const double d = r.diameter;
  for (std::size_t i = 0; i < s.position.size(); ++i) {
    const Vec3& x = s.position[i];
    if (std::fabs(x.x - r.x_center) > r.half_length_d * d) continue;
    if (x.z > r.rod_bottom || x.z < r.rod_bottom - r.depth_d * d) continue;
    const double yd = (x.y - r.y_center) / d;
    const int b = static_cast<int>(std::floor((yd + r.half_width_d) / r.bin_d));
    if (b < 0 || b >= nbins) continue;
    sy[b] += s.velocity[i].y;
    sz[b] += s.velocity[i].z;
    ++bins[b].count;
  }
  for (int b = 0; b < nbins; ++b)
    if (bins[b].count > 0) {
      bins[b].vy = sy[b] / bins[b].count / speed;
      bins[b].vz = sz[b] / bins[b].count / speed;
    }
  return bins;
}

GridField coarse_grain(const std::vector<Vec3>& position, const std::vector<Vec3>& velocity,
                       const std::vector<double>& mass, Vec3 origin, double h, int nx, int ny,
                       int nz, double width, double min_density) {
  GridField f;
  f.origin = origin;
  f.h = h;
  f.nx = nx;
  f.ny = ny;
  f.nz = nz;
  const std::size_t nodes = static_cast<std::size_t>(nx) * ny * nz;
  f.density.assign(nodes, 0.0);
  f.momentum.assign(nodes, Vec3{});
  const double cut = 3.0 * width;
  const int reach = static_cast<int>(std::ceil(cut / h));
  const double inv_2w2 = 1.0 / (2.0 * width * width);
  const double kTail = std::exp(-4.5);  // the Gaussian at r = 3 w
  const double cell_volume = h * h * h;
  std::vector<std::pair<std::size_t, double>> weights;
  for (std::size_t p = 0; p < position.size(); ++p) {
    const Vec3 rel = position[p] - origin;
    const int ci = static_cast<int>(std::round(rel.x / h)),
              cj = static_cast<int>(std::round(rel.y / h)),
              ck = static_cast<int>(std::round(rel.z / h));
    weights.clear();
    double total = 0.0;
    for (int k = std::max(0, ck - reach); k <= std::min(nz - 1, ck + reach); ++k)
      for (int j = std::max(0, cj - reach); j <= std::min(ny - 1, cj + reach); ++j)
        for (int i = std::max(0, ci - reach); i <= std::min(nx - 1, ci + reach); ++i) {
          const Vec3 node{origin.x + i * h, origin.y + j * h, origin.z + k * h};
          const double r2 = norm2(position[p] - node);
          if (r2 > cut * cut) continue;
          // Shifted so the kernel reaches zero continuously at the cut-off: nodes exactly at
          // 3 w (common on lattices) then weigh nothing either way, whatever the round-off.
          const double wgt = std::exp(-r2 * inv_2w2) - kTail;
          if (wgt <= 0.0) continue;
          weights.push_back({f.index(i, j, k), wgt});
          total += wgt;
        }
    if (total <= 0.0) continue;
    // Normalised over the nodes reached: sum_nodes density * h^3 = m exactly.
    const double scale = mass[p] / (total * cell_volume);
    for (const auto& [node, wgt] : weights) {
      f.density[node] += scale * wgt;
      f.momentum[node] += (scale * wgt) * velocity[p];
    }
  }
  f.min_density = min_density;
  f.velocity.assign(nodes, Vec3{});
  for (std::size_t n = 0; n < nodes; ++n)
    if (f.density[n] > min_density) f.velocity[n] = (1.0 / f.density[n]) * f.momentum[n];
  return f;
}

std::vector<double> strain_rate_magnitude(const GridField& f) {
  std::vector<double> out(f.density.size(), 0.0);
  auto has = [&](int i, int j, int k) { return f.density[f.index(i, j, k)] > f.min_density; };
  for (int k = 0; k < f.nz; ++k)
    for (int j = 0; j < f.ny; ++j)
      for (int i = 0; i < f.nx; ++i) {
        if (!has(i, j, k)) continue;
        // grad[a][b] = d u_a / d x_b
        double grad[3][3];
        bool ok = true;
        const int idx[3] = {i, j, k};
        const int size[3] = {f.nx, f.ny, f.nz};
        for (int b = 0; b < 3 && ok; ++b) {
          int lo[3] = {i, j, k}, hi[3] = {i, j, k};
          lo[b] = std::max(0, idx[b] - 1);
          hi[b] = std::min(size[b] - 1, idx[b] + 1);
          if (hi[b] == lo[b] || !has(lo[0], lo[1], lo[2]) || !has(hi[0], hi[1], hi[2])) {
            ok = false;
            break;
          }
          const Vec3 du =
              f.velocity[f.index(hi[0], hi[1], hi[2])] - f.velocity[f.index(lo[0], lo[1], lo[2])];
          const double dx = (hi[b] - lo[b]) * f.h;
          grad[0][b] = du.x / dx;
          grad[1][b] = du.y / dx;
          grad[2][b] = du.z / dx;
        }
        if (!ok) continue;
        double sum = 0.0;
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) {
            const double e = 0.5 * (grad[a][b] + grad[b][a]);
            sum += e * e;
          }
        out[f.index(i, j, k)] = std::sqrt(sum);
      }
  return out;
}

ForceStatistics normal_force_statistics(const Snapshot& s, double bin_width, double max_ratio,
                                        double strong_factor) {
  ForceStatistics st;
  double sum = 0.0;
  for (const ContactRecord& c : s.contacts)
    if (c.b >= 0) {
      sum += c.normal_force;
      ++st.contacts;
    }
  if (st.contacts == 0 || !(sum > 0.0)) return st;
  st.mean = sum / static_cast<double>(st.contacts);
  const int nbins = static_cast<int>(std::ceil(max_ratio / bin_width));
  std::vector<double> counts(nbins, 0.0);
  std::size_t beyond = 0;
  for (const ContactRecord& c : s.contacts) {
    if (c.b < 0) continue;
    const double ratio = c.normal_force / st.mean;
    if (ratio > strong_factor) ++st.very_strong;
    const int b = static_cast<int>(ratio / bin_width);
    if (b >= 0 && b < nbins)
      counts[b] += 1.0;
    else
      ++beyond;
  }
  (void)beyond;  // forces beyond max_ratio count in the normalisation but have no bin
  st.bin_center.resize(nbins);
  st.density.resize(nbins);
  for (int b = 0; b < nbins; ++b) {
    st.bin_center[b] = (b + 0.5) * bin_width;
    st.density[b] = counts[b] / (static_cast<double>(st.contacts) * bin_width);
  }
  return st;
}

}  // namespace intrude
