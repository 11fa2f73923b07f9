// Rigid boundary shapes as "distance and outward normal at the closest point" queries:
// infinite planes (container walls), boxes (the square rods, plates), cylinders with axis along
// x and flat end caps, spheres and cones with axis along x. Closest points cover faces, edges,
// corners, end caps, rims and tips; a body's orientation turns any of them (body.hpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <type_traits>
#include <variant>

#include "intrude/boundary/mesh.hpp"
#include "intrude/core/vec3.hpp"

namespace intrude {

struct SurfacePoint {
  double distance;  // signed distance of the query point from the surface (negative inside), m
  Vec3 normal;      // unit outward normal of the surface at the closest point
};

// Half-space boundary: particles live on the side the normal points to.
struct Plane {
  Vec3 point;
  Vec3 normal;  // unit
  SurfacePoint closest(const Vec3& x) const { return {dot(x - point, normal), normal}; }
};

// Square (or rectangular) prism, axis-aligned: centre and half extents.
struct Prism {
  Vec3 center;
  Vec3 half;  // half extents along x (half length), y and z (half width)
  SurfacePoint closest(const Vec3& x) const {
    const Vec3 d = x - center;
    const Vec3 q{std::clamp(d.x, -half.x, half.x), std::clamp(d.y, -half.y, half.y),
                 std::clamp(d.z, -half.z, half.z)};
    const Vec3 out = d - q;
    const double dist2 = norm2(out);
    if (dist2 > 0.0) {
      // Outside: face, edge or corner, all by the same clamp.
      const double dist = std::sqrt(dist2);
      return {dist, (1.0 / dist) * out};
    }
    // Centre inside the prism (deep penetration): leave through the nearest face.
    const double gx = half.x - std::fabs(d.x), gy = half.y - std::fabs(d.y),
                 gz = half.z - std::fabs(d.z);
    if (gx <= gy && gx <= gz) return {-gx, {d.x >= 0 ? 1.0 : -1.0, 0, 0}};
    if (gy <= gz) return {-gy, {0, d.y >= 0 ? 1.0 : -1.0, 0}};
    return {-gz, {0, 0, d.z >= 0 ? 1.0 : -1.0}};
  }
};

// Finite cylinder with its axis along x and flat end caps.
struct Cylinder {
  Vec3 center;
  double radius;
  double half_length;
  SurfacePoint closest(const Vec3& x) const {
    const Vec3 d = x - center;
    const double rho = std::sqrt(d.y * d.y + d.z * d.z);
    const double ax = std::fabs(d.x) - half_length;  // > 0 beyond an end cap
    const double rad = rho - radius;                 // > 0 outside the mantle
    const double sx = d.x >= 0 ? 1.0 : -1.0;
    if (ax > 0.0 && rad > 0.0) {
      // Rim edge: closest point on the circle at the end of the mantle.
      const Vec3 out{sx * ax, d.y / rho * rad, d.z / rho * rad};
      const double dist = norm(out);
      return {dist, (1.0 / dist) * out};
    }
    if (ax > 0.0 || (ax > rad)) {
      // End cap (outside), or inside and nearer the cap than the mantle.
      return {ax, {sx, 0.0, 0.0}};
    }
    if (rho > 0.0) return {rad, {0.0, d.y / rho, d.z / rho}};
    return {rad, {0.0, 0.0, 1.0}};  // on the axis: any radial direction
  }
};

struct Sphere {
  Vec3 center;
  double radius;
  SurfacePoint closest(const Vec3& x) const {
    const Vec3 d = x - center;
    const double rho = norm(d);
    if (rho > 0.0) return {rho - radius, (1.0 / rho) * d};
    return {-radius, {0.0, 0.0, 1.0}};  // at the centre: any direction
  }
};

// Solid cone with its axis along x: base disc of `radius` centred at `center`, tip at
// center + height x. The closest point is found in the half plane through the axis and x
// (axial coordinate u, radial rho >= 0), on the base segment or the slant.
struct Cone {
  Vec3 center;
  double radius;
  double height;
  SurfacePoint closest(const Vec3& x) const {
    const Vec3 d = x - center;
    const double u = d.x, rho = std::sqrt(d.y * d.y + d.z * d.z);
    const double ey = rho > 0.0 ? d.y / rho : 0.0, ez = rho > 0.0 ? d.z / rho : 1.0;
    // Base segment (u = 0, 0 <= rho <= R).
    const double rb = std::clamp(rho, 0.0, radius);
    double bu = u, br = rho - rb;
    double best2 = bu * bu + br * br;
    double cu = 0.0, cr = rb;  // closest point (u, rho)
    // Slant from (0, R) to (H, 0).
    const double L2 = radius * radius + height * height;
    const double t = std::clamp((u * height - (rho - radius) * radius) / L2, 0.0, 1.0);
    const double su = t * height, sr = radius * (1.0 - t);
    const double s2 = (u - su) * (u - su) + (rho - sr) * (rho - sr);
    if (s2 < best2) best2 = s2, cu = su, cr = sr;
    const double dist = std::sqrt(best2);
    const bool inside = u > 0.0 && u < height && rho < radius * (1.0 - u / height);
    if (dist > 0.0) {
      const double s = inside ? -1.0 : 1.0;
      const double nu = s * (u - cu) / dist, nr = s * (rho - cr) / dist;
      return {s * dist, {nu, nr * ey, nr * ez}};
    }
    // On the surface: the face's normal (base or slant).
    if (cu == 0.0 && cr < radius) return {0.0, {-1.0, 0.0, 0.0}};
    const double l = std::sqrt(L2);
    return {0.0, {radius / l, height / l * ey, height / l * ez}};
  }
};

// A triangle mesh (mesh.hpp) with its own frame's origin at `center` in the stored placement.
// Copies of a body share the mesh.
struct MeshShape {
  Vec3 center;
  std::shared_ptr<TriangleMesh> mesh;
  SurfacePoint closest(const Vec3& x) const { return mesh->closest(x - center); }
};

using Shape = std::variant<Plane, Prism, Cylinder, Sphere, Cone, MeshShape>;

// Builds what a shape needs to answer queries up to `reach` from its surface (a mesh's index);
// nothing for the analytic shapes.
inline void prepare_shape(Shape& s, double reach) {
  if (auto* m = std::get_if<MeshShape>(&s))
    if (!m->mesh->prepared() || m->mesh->reach() < reach) m->mesh->prepare(reach);
}

// By the variant's index, so that the analytic shapes inline into the contact loops (std::visit
// over six alternatives, one of them holding a pointer, became an out-of-line call).
static_assert(std::variant_size_v<Shape> == 6, "closest_point: one case per alternative");
[[gnu::always_inline]] inline SurfacePoint closest_point(const Shape& s, const Vec3& x) {
  switch (s.index()) {
    case 0:
      return std::get_if<0>(&s)->closest(x);
    case 1:
      return std::get_if<1>(&s)->closest(x);
    case 2:
      return std::get_if<2>(&s)->closest(x);
    case 3:
      return std::get_if<3>(&s)->closest(x);
    case 4:
      return std::get_if<4>(&s)->closest(x);
    default:
      return std::get_if<5>(&s)->closest(x);
  }
}

// closest_point with a mesh's warm start (TriangleMesh::closest(x, hint): the same result);
// the analytic shapes ignore the hint.
inline SurfacePoint closest_point(const Shape& s, const Vec3& x, std::uint32_t& hint) {
  if (const auto* m = std::get_if<MeshShape>(&s)) return m->mesh->closest(x - m->center, hint);
  return closest_point(s, x);
}

// The largest distance of a point of the shape from `p` (an upper bound; infinite for a plane).
inline double extent_about(const Shape& s, const Vec3& p) {
  return std::visit(
      [&](const auto& shape) -> double {
        using T = std::decay_t<decltype(shape)>;
        if constexpr (std::is_same_v<T, Plane>) {
          return std::numeric_limits<double>::infinity();
        } else {
          const double c = norm(shape.center - p);
          if constexpr (std::is_same_v<T, Prism>) return c + norm(shape.half);
          if constexpr (std::is_same_v<T, Cylinder>)
            return c + std::hypot(shape.radius, shape.half_length);
          if constexpr (std::is_same_v<T, Sphere>) return c + shape.radius;
          if constexpr (std::is_same_v<T, Cone>) return c + std::hypot(shape.radius, shape.height);
          if constexpr (std::is_same_v<T, MeshShape>) {
            double r = 0.0;
            for (const Vec3& v : shape.mesh->vertices()) r = std::max(r, norm(v));
            return c + r;
          }
        }
      },
      s);
}

// The point of the shape farthest along the unit direction u (its support point).
inline Vec3 support(const Shape& s, const Vec3& u) {
  const auto radial = [](const Vec3& d) {  // the unit part of d normal to x (any if none)
    const double r = std::hypot(d.y, d.z);
    return r > 0.0 ? Vec3{0.0, d.y / r, d.z / r} : Vec3{0.0, 0.0, 1.0};
  };
  return std::visit(
      [&](const auto& shape) -> Vec3 {
        using T = std::decay_t<decltype(shape)>;
        const auto sgn = [](double v) { return v >= 0.0 ? 1.0 : -1.0; };
        if constexpr (std::is_same_v<T, Plane>) {
          return shape.point - std::numeric_limits<double>::infinity() * shape.normal;
        } else if constexpr (std::is_same_v<T, Prism>) {
          return shape.center +
                 Vec3{sgn(u.x) * shape.half.x, sgn(u.y) * shape.half.y, sgn(u.z) * shape.half.z};
        } else if constexpr (std::is_same_v<T, Cylinder>) {
          return shape.center + Vec3{sgn(u.x) * shape.half_length, 0.0, 0.0} +
                 shape.radius * radial(u);
        } else if constexpr (std::is_same_v<T, Sphere>) {
          return shape.center + shape.radius * u;
        } else if constexpr (std::is_same_v<T, MeshShape>) {
          const auto& v = shape.mesh->vertices();
          std::size_t best = 0;
          for (std::size_t k = 1; k < v.size(); ++k)
            if (dot(v[k], u) > dot(v[best], u)) best = k;
          return shape.center + v[best];
        } else {  // Cone: the tip or a point of the base rim
          const Vec3 tip = shape.center + Vec3{shape.height, 0.0, 0.0};
          const Vec3 rim = shape.center + shape.radius * radial(u);
          return dot(tip, u) >= dot(rim, u) ? tip : rim;
        }
      },
      s);
}

// Moves a shape rigidly by dx (planes, prisms and cylinders translate their reference point).
inline void translate(Shape& s, const Vec3& dx) {
  std::visit(
      [&](auto& shape) {
        if constexpr (std::is_same_v<std::decay_t<decltype(shape)>, Plane>)
          shape.point += dx;
        else
          shape.center += dx;
      },
      s);
}

// Puts a shape's reference point (plane point, prism or cylinder centre) at `at`; exact, unlike
// translating by a difference (bodies keep `reference` equal to this point).
inline void place(Shape& s, const Vec3& at) {
  std::visit(
      [&](auto& shape) {
        if constexpr (std::is_same_v<std::decay_t<decltype(shape)>, Plane>)
          shape.point = at;
        else
          shape.center = at;
      },
      s);
}

}  // namespace intrude
