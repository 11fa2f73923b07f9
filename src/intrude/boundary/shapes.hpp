// Rigid boundary shapes as "distance and outward normal at the closest point" queries:
// infinite planes (container walls) and finite rods with axis along x (square prisms and
// cylinders with flat end caps). Closest points cover faces, edges, corners and end caps.
#pragma once

#include <algorithm>
#include <cmath>
#include <variant>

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

using Shape = std::variant<Plane, Prism, Cylinder>;

inline SurfacePoint closest_point(const Shape& s, const Vec3& x) {
  return std::visit([&](const auto& shape) { return shape.closest(x); }, s);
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
