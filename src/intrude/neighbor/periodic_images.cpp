// Periodic images: wrapping and the ghost copies near the faces.
#include "intrude/neighbor/periodic_images.hpp"

#include <algorithm>
#include <cmath>

namespace intrude {

namespace {

double wrap(double x, double period) {
  if (period <= 0.0) return x;
  x -= period * std::floor(x / period);
  return x < period ? x : 0.0;  // x just below 0 can round up to period
}

}  // namespace

void wrap_positions(std::vector<Vec3>& position, const Vec3& period) {
  for (Vec3& x : position) x = {wrap(x.x, period.x), wrap(x.y, period.y), wrap(x.z, period.z)};
}

void build_images(const std::vector<Vec3>& position, const Vec3& period, double margin,
                  PeriodicImages& out) {
  const std::size_t n = position.size();
  out.owner.clear();
  out.shift.clear();
  out.offset.assign(n + 1, 0);
  const double per[3] = {period.x, period.y, period.z};
  for (std::size_t i = 0; i < n; ++i) {
    const double x[3] = {position[i].x, position[i].y, position[i].z};
    // Per direction: the shift that brings the grain next to the opposite face, or 0.
    double s[3] = {0.0, 0.0, 0.0};
    for (int a = 0; a < 3; ++a) {
      if (per[a] <= 0.0) continue;
      if (x[a] < margin)
        s[a] = per[a];
      else if (x[a] >= per[a] - margin)
        s[a] = -per[a];
    }
    // Every non-empty combination of the shifted directions: faces, edges, corner.
    for (int mask = 1; mask < 8; ++mask) {
      bool ok = true;
      for (int a = 0; a < 3; ++a) ok = ok && (!(mask >> a & 1) || s[a] != 0.0);
      if (!ok) continue;
      out.owner.push_back(static_cast<std::uint32_t>(i));
      out.shift.push_back({mask & 1 ? s[0] : 0.0, mask & 2 ? s[1] : 0.0, mask & 4 ? s[2] : 0.0});
    }
    out.offset[i + 1] = static_cast<std::uint32_t>(out.owner.size());
  }
}

void append_images(const std::vector<Vec3>& position, const PeriodicImages& images,
                   std::vector<Vec3>& out) {
  out.resize(position.size() + images.size());
  std::copy(position.begin(), position.end(), out.begin());
  for (std::size_t g = 0; g < images.size(); ++g)
    out[position.size() + g] = position[images.owner[g]] + images.shift[g];
}

}  // namespace intrude
