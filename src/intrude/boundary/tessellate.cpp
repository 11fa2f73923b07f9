// Body surfaces as triangles (tessellate.hpp).
#include "intrude/boundary/tessellate.hpp"

#include <cmath>
#include <numbers>

namespace intrude {

namespace {

struct Builder {
  SurfaceTriangles& out;
  const Body& b;
  std::uint32_t base;
  // A point of the shape as stored, placed at the body's pose.
  std::uint32_t point(const Vec3& stored) {
    const Vec3 p = b.orientation.is_identity()
                       ? stored
                       : b.reference + rotate(b.orientation, stored - b.reference);
    out.points.push_back(p);
    return static_cast<std::uint32_t>(out.points.size() - 1);
  }
  void tri(std::uint32_t i, std::uint32_t j, std::uint32_t k) {
    out.triangles.push_back({i, j, k});
  }
  void quad(std::uint32_t a, std::uint32_t b2, std::uint32_t c, std::uint32_t d) {
    tri(a, b2, c);
    tri(a, c, d);
  }
};

// A surface of revolution about the stored x axis through c: rings of (axial u, radius r),
// each with `sides` points (r = 0: one point), joined in order.
void revolve(Builder& bld, const Vec3& c, const std::vector<std::array<double, 2>>& profile,
             int sides) {
  std::vector<std::vector<std::uint32_t>> rings;
  for (const auto& [u, r] : profile) {
    std::vector<std::uint32_t> ring;
    if (r == 0.0) {
      ring.push_back(bld.point(c + Vec3{u, 0.0, 0.0}));
    } else {
      for (int k = 0; k < sides; ++k) {
        const double a = 2.0 * std::numbers::pi * k / sides;
        ring.push_back(bld.point(c + Vec3{u, r * std::cos(a), r * std::sin(a)}));
      }
    }
    rings.push_back(ring);
  }
  for (std::size_t q = 0; q + 1 < rings.size(); ++q) {
    const auto &lo = rings[q], &hi = rings[q + 1];
    for (int k = 0; k < sides; ++k) {
      const int k1 = (k + 1) % sides;
      if (lo.size() == 1)
        bld.tri(lo[0], hi[k1], hi[k]);
      else if (hi.size() == 1)
        bld.tri(lo[k], lo[k1], hi[0]);
      else
        bld.quad(lo[k], lo[k1], hi[k1], hi[k]);
    }
  }
}

}  // namespace

void tessellate(const Body& b, SurfaceTriangles& out, int sides) {
  Builder bld{out, b, static_cast<std::uint32_t>(out.points.size())};
  if (const auto* p = std::get_if<Prism>(&b.shape)) {
    std::uint32_t c[8];
    for (int k = 0; k < 8; ++k)
      c[k] =
          bld.point(p->center + Vec3{k & 1 ? p->half.x : -p->half.x, k & 2 ? p->half.y : -p->half.y,
                                     k & 4 ? p->half.z : -p->half.z});
    bld.quad(c[0], c[4], c[6], c[2]);  // x-
    bld.quad(c[1], c[3], c[7], c[5]);  // x+
    bld.quad(c[0], c[1], c[5], c[4]);  // y-
    bld.quad(c[2], c[6], c[7], c[3]);  // y+
    bld.quad(c[0], c[2], c[3], c[1]);  // z-
    bld.quad(c[4], c[5], c[7], c[6]);  // z+
  } else if (const auto* cy = std::get_if<Cylinder>(&b.shape)) {
    const double h = cy->half_length, r = cy->radius;
    revolve(bld, cy->center, {{-h, 0.0}, {-h, r}, {h, r}, {h, 0.0}}, sides);
  } else if (const auto* co = std::get_if<Cone>(&b.shape)) {
    revolve(bld, co->center, {{0.0, 0.0}, {0.0, co->radius}, {co->height, 0.0}}, sides);
  } else if (const auto* m = std::get_if<MeshShape>(&b.shape)) {
    const std::uint32_t first = static_cast<std::uint32_t>(out.points.size());
    for (const Vec3& v : m->mesh->vertices()) bld.point(m->center + v);
    for (const auto& f : m->mesh->faces()) bld.tri(first + f[0], first + f[1], first + f[2]);
  } else if (const auto* s = std::get_if<Sphere>(&b.shape)) {
    std::vector<std::array<double, 2>> profile;
    const int bands = sides / 2;
    for (int k = 0; k <= bands; ++k) {
      const double a = std::numbers::pi * (1.0 - double(k) / bands);  // from -x to +x
      profile.push_back(
          {s->radius * std::cos(a), k == 0 || k == bands ? 0.0 : s->radius * std::sin(a)});
    }
    revolve(bld, s->center, profile, sides);
  }
}

}  // namespace intrude
