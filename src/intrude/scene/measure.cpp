// Packing-fraction profile and free-surface height of a settled bed.
#include "intrude/scene/measure.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace intrude {

double sphere_slab_volume(double cz, double r, double a, double b) {
  const double lo = std::max(a, cz - r) - cz;
  const double hi = std::min(b, cz + r) - cz;
  if (hi <= lo) return 0.0;
  auto f = [r](double u) { return std::numbers::pi * (r * r * u - u * u * u / 3.0); };
  return f(hi) - f(lo);
}

BedMeasurement measure_bed(const Particles& p, const ContainerSpec& c, double mean_diameter,
                           double margin) {
  BedMeasurement m;
  const double x0 = margin, x1 = c.size_x - margin, y0 = margin, y1 = c.size_y - margin;
  const double area = (x1 - x0) * (y1 - y0);
  double ztop = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) ztop = std::max(ztop, p.position[i].z + p.radius[i]);
  const double bin = 0.25 * mean_diameter;
  const std::size_t nbins = static_cast<std::size_t>(std::ceil(ztop / bin)) + 1;
  std::vector<double> vol(nbins, 0.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3& x = p.position[i];
    if (x.x < x0 || x.x > x1 || x.y < y0 || x.y > y1) continue;
    const double r = p.radius[i];
    const auto b0 = static_cast<std::size_t>(std::max(0.0, std::floor((x.z - r) / bin)));
    const auto b1 = std::min(nbins - 1, static_cast<std::size_t>(std::floor((x.z + r) / bin)));
    for (std::size_t b = b0; b <= b1; ++b)
      vol[b] += sphere_slab_volume(x.z, r, b * bin, (b + 1) * bin);
  }
  m.profile_z.resize(nbins);
  m.profile_phi.resize(nbins);
  for (std::size_t b = 0; b < nbins; ++b) {
    m.profile_z[b] = (b + 0.5) * bin;
    m.profile_phi[b] = vol[b] / (area * bin);
  }
  // First estimate of the bulk: the lower half of the filled height, above the floor layer.
  auto mean_between = [&](double za, double zb) {
    double s = 0.0;
    int n = 0;
    for (std::size_t b = 0; b < nbins; ++b)
      if (m.profile_z[b] >= za && m.profile_z[b] <= zb) {
        s += m.profile_phi[b];
        ++n;
      }
    return n ? s / n : 0.0;
  };
  double bulk = mean_between(margin, std::max(margin + bin, 0.5 * ztop));
  // Surface: scanning down from the top, the first height where phi reaches bulk/2 (linear
  // interpolation between bin centres). Bulk and surface are refined together a few times.
  double surface = 0.0;
  for (int iteration = 0; iteration < 4; ++iteration) {
    for (std::size_t b = nbins; b-- > 1;) {
      if (m.profile_phi[b - 1] >= 0.5 * bulk) {
        const double pa = m.profile_phi[b - 1], pb = m.profile_phi[b];
        const double t = (pa - 0.5 * bulk) / std::max(pa - pb, 1e-300);
        surface = m.profile_z[b - 1] + t * bin;
        break;
      }
    }
    const double refined = mean_between(margin, surface - margin);
    if (refined <= 0.0 || refined == bulk) break;
    bulk = refined;
  }
  m.packing_fraction = bulk;
  m.surface_height = surface;
  return m;
}

double highest_grain_top(const Particles& p, double x0, double x1, double y0, double y1) {
  double top = -std::numeric_limits<double>::max();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3& x = p.position[i];
    if (x.x >= x0 && x.x <= x1 && x.y >= y0 && x.y <= y1) top = std::max(top, x.z + p.radius[i]);
  }
  return top;
}

}  // namespace intrude
