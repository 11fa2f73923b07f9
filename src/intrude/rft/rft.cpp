// Resistive force theory (rft.hpp; equations, coefficients and their sources in docs/rft.md).
#include "intrude/rft/rft.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace intrude::rft {

Alpha2 li2013_generic(double beta, double gamma) {
  constexpr Li2013Coefficients k;
  const double b2 = 2.0 * beta;
  return {.x = k.c11 * std::cos(b2 + gamma) + k.c01 * std::cos(gamma) +
               k.c_11 * std::cos(-b2 + gamma) + k.d10 * std::sin(b2),
          .z = k.a00 + k.a10 * std::cos(b2) + k.b11 * std::sin(b2 + gamma) +
               k.b01 * std::sin(gamma) + k.b_11 * std::sin(-b2 + gamma)};
}

// Rows f1, f2, f3. Entries c2^17 and c3^16 differ between public copies of the table
// (0.18519 / 0.18589 and -0.02730 / -0.20770); docs/rft.md gives the choice and its effect.
const double kAgarwal2023Fit[3][20] = {
    {0.00212,  -0.02320, -0.20890, -0.43083, -0.00259, 0.48872, -0.00415,
     0.07204,  -0.02750, -0.08772, 0.01992,  -0.45961, 0.40799, -0.10107,
     -0.06576, 0.05664,  -0.09269, 0.01892,  0.01033,  0.15120},
    {-0.06796, -0.10941, 0.04725, -0.06914, -0.05835, -0.65880, -0.11985,
     -0.25739, -0.26834, 0.02692, -0.00736, 0.63758,  0.08997,  0.21069,
     0.04748,  0.20406,  0.18519, 0.04934,  0.13527,  -0.33207},
    {-0.02634, -0.03436, 0.45256, 0.00835,  0.02553, -1.31290, -0.05532,
     0.06790,  -0.16404, 0.02287, 0.02927,  0.95406, -0.00131, -0.11028,
     0.01487,  -0.02730, 0.10911, -0.04097, 0.07881, -0.27519},
};

Fits3 agarwal2023_fits(double x1, double x2, double x3) {
  const double t[20] = {1.0,          x1,           x2,           x3,           x1 * x1,
                        x2 * x2,      x3 * x3,      x1 * x2,      x2 * x3,      x3 * x1,
                        x1 * x1 * x1, x2 * x2 * x2, x3 * x3 * x3, x1 * x2 * x2, x2 * x1 * x1,
                        x2 * x3 * x3, x3 * x2 * x2, x3 * x1 * x1, x1 * x3 * x3, x1 * x2 * x3};
  double f[3] = {0.0, 0.0, 0.0};
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 20; ++k) f[i] += kAgarwal2023Fit[i][k] * t[k];
  return {f[0], f[1], f[2]};
}

// With n = (sin b cos p, sin b sin p, -cos b) and v = (cos g, 0, -sin g) in the frame of the
// horizontal direction of motion: x1 = sin g = -v_z, x2 = cos b = -n_z, x3 = n.v, and the
// generic stress f1 n + f2 v - f3 z needs no frame at all.
Vec3 agarwal2023_generic(const Vec3& n_down, const Vec3& v_hat) {
  const Fits3 f = agarwal2023_fits(-v_hat.z, -n_down.z, dot(n_down, v_hat));
  return f.f1 * n_down + f.f2 * v_hat - Vec3{0.0, 0.0, f.f3};
}

double agarwal2023_xi_n(double mu, double rho_c, double g) {
  return rho_c * g * (894.0 * mu * mu * mu - 386.0 * mu * mu + 89.0 * mu);
}

std::string_view model_name(Model m) { return m == Model::kLi2013 ? "li2013" : "agarwal2023"; }

Vec3 element_stress(const Medium& m, const Vec3& n, const Vec3& v) {
  const double speed = norm(v);
  if (!(speed > 0.0)) return {};
  const Vec3 vh = (1.0 / speed) * v;
  if (dot(n, vh) <= 1e-12) return {};  // trailing, or sliding in its own plane
  // The element as a plate: its downward-facing normal (a vertical element keeps its own).
  const Vec3 nd = n.z > 0.0 ? -1.0 * n : n;
  if (m.model == Model::kAgarwal2023) {
    const Vec3 a = agarwal2023_generic(nd, vh);
    const double an = dot(a, n);
    if (an >= 0.0) return {};  // the fit would pull on the surface: no stress
    const Vec3 a_n = an * n;
    Vec3 a_t = a - a_n;
    if (dot(a_t, vh) > 0.0) a_t = -1.0 * a_t;  // friction resists the motion
    const double t = norm(a_t), cap = m.surface_friction * -an;
    if (t > cap) a_t = (cap / t) * a_t;
    return m.scale * (a_n + a_t);
  }
  // 2D RFT in the vertical plane (r, z) of the motion; r along the horizontal motion, or along
  // the normal's horizontal part when the motion is vertical.
  const double vh_len = std::hypot(vh.x, vh.y);
  Vec3 r{1.0, 0.0, 0.0};
  if (vh_len > 1e-12) {
    r = Vec3{vh.x / vh_len, vh.y / vh_len, 0.0};
  } else {
    const double nh = std::hypot(nd.x, nd.y);
    if (nh > 1e-12) r = Vec3{nd.x / nh, nd.y / nh, 0.0};
  }
  const double nr = dot(nd, r);
  const double proj = std::hypot(nr, nd.z);
  if (proj <= 1e-12) return {};
  const Alpha2 a = li2013_generic(std::atan2(nr, -nd.z), std::atan2(-vh.z, vh_len));
  return (m.scale * proj) * (Vec3{0.0, 0.0, a.z} - a.x * r);
}

namespace {

void split(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& normal, double max_edge2,
           int level, std::vector<Element>& out) {
  const double longest = std::max({norm2(b - a), norm2(c - b), norm2(a - c)});
  if (longest <= max_edge2 || level >= 16) {
    const double area = 0.5 * norm(cross(b - a, c - a));
    if (area > 0.0) out.push_back({(1.0 / 3.0) * (a + b + c), normal, area});
    return;
  }
  const Vec3 ab = 0.5 * (a + b), bc = 0.5 * (b + c), ca = 0.5 * (c + a);
  split(a, ab, ca, normal, max_edge2, level + 1, out);
  split(ab, b, bc, normal, max_edge2, level + 1, out);
  split(ca, bc, c, normal, max_edge2, level + 1, out);
  split(ab, bc, ca, normal, max_edge2, level + 1, out);
}

}  // namespace

void submerged_elements(const Vec3& a, const Vec3& b, const Vec3& c, double top, double max_edge,
                        std::vector<Element>& out) {
  const Vec3 n = cross(b - a, c - a);
  const double len = norm(n);
  if (!(len > 0.0)) return;
  const Vec3 normal = (1.0 / len) * n;
  // The polygon below z = top (Sutherland-Hodgman against one plane): at most four corners.
  const Vec3 in[3] = {a, b, c};
  Vec3 poly[4];
  int k = 0;
  for (int i = 0; i < 3; ++i) {
    const Vec3& p = in[i];
    const Vec3& q = in[(i + 1) % 3];
    const bool p_in = p.z < top, q_in = q.z < top;
    if (p_in) poly[k++] = p;
    if (p_in != q_in) poly[k++] = p + ((top - p.z) / (q.z - p.z)) * (q - p);
  }
  const double max_edge2 = max_edge * max_edge;
  for (int i = 1; i + 1 < k; ++i) split(poly[0], poly[i], poly[i + 1], normal, max_edge2, 0, out);
}

Wrench body_wrench(const Medium& m, const Body& b, double max_edge, int sides, std::size_t* count,
                   RftScratch* scratch) {
  RftScratch local;
  RftScratch& buf = scratch ? *scratch : local;
  SurfaceTriangles& s = buf.surface;
  s.points.clear();
  s.triangles.clear();
  tessellate(b, s, sides);
  // A body that only translates: every point of a triangle has the same velocity, the stress
  // is the same over it and the cut at the surface alone makes the centroid rule exact; trailing
  // triangles are left out at once.
  // A turning body: n.v is linear over a triangle, so one that trails at its three corners
  // trails everywhere.
  const bool turning = !(b.angular_velocity == Vec3{});
  const auto velocity = [&](const Vec3& x) {
    return b.velocity + cross(b.angular_velocity, x - b.reference);
  };
  std::vector<Element>& elements = buf.elements;
  elements.clear();
  for (const auto& t : s.triangles) {
    const Vec3 &p0 = s.points[t[0]], &p1 = s.points[t[1]], &p2 = s.points[t[2]];
    const Vec3 n = cross(p1 - p0, p2 - p0);
    if (!turning && dot(n, b.velocity) <= 0.0) continue;
    if (turning && dot(n, velocity(p0)) <= 0.0 && dot(n, velocity(p1)) <= 0.0 &&
        dot(n, velocity(p2)) <= 0.0)
      continue;
    if (p0.z >= m.surface_height && p1.z >= m.surface_height && p2.z >= m.surface_height) continue;
    submerged_elements(p0, p1, p2, m.surface_height,
                       turning ? max_edge : std::numeric_limits<double>::infinity(), elements);
  }
  if (count) *count = elements.size();
  Wrench w;
  for (const Element& e : elements) {
    const Vec3 r = e.centre - b.reference;
    const Vec3 f = (e.area * (m.surface_height - e.centre.z)) *
                   element_stress(m, e.normal, velocity(e.centre));
    w.force += f;
    w.torque += cross(r, f);
  }
  return w;
}

}  // namespace intrude::rft
