// Unit quaternions for the orientation of rigid bodies, and the 3x3 matrices of their inertia.
// A body's orientation q maps vectors of the body's own frame to the world: x = q v q*.
#pragma once

#include <array>
#include <cmath>

#include "intrude/core/vec3.hpp"

namespace intrude {

struct Quat {
  double w = 1.0, x = 0.0, y = 0.0, z = 0.0;
  bool is_identity() const { return w == 1.0 && x == 0.0 && y == 0.0 && z == 0.0; }
  friend constexpr bool operator==(const Quat&, const Quat&) = default;
};

constexpr Quat operator*(const Quat& a, const Quat& b) {
  return {
      a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
      a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}
constexpr Quat conjugate(const Quat& q) { return {q.w, -q.x, -q.y, -q.z}; }

inline Quat normalized(const Quat& q) {
  const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  return {q.w / n, q.x / n, q.y / n, q.z / n};
}

// Rotation by `angle` (rad) about `axis` (any non-zero length).
inline Quat from_axis_angle(const Vec3& axis, double angle) {
  const double n = norm(axis);
  if (n == 0.0 || angle == 0.0) return {};
  const double s = std::sin(0.5 * angle) / n;
  return {std::cos(0.5 * angle), s * axis.x, s * axis.y, s * axis.z};
}

// The rotation vector (axis times angle, rad) of q, angle in [0, pi].
inline Vec3 rotation_vector(const Quat& q) {
  const Quat p = q.w < 0.0 ? Quat{-q.w, -q.x, -q.y, -q.z} : q;
  const double s = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
  if (s == 0.0) return {};
  const double angle = 2.0 * std::atan2(s, p.w);
  return (angle / s) * Vec3{p.x, p.y, p.z};
}

// The rotation that takes the unit vector a onto the unit vector b (the shortest one).
inline Quat rotation_between(const Vec3& a, const Vec3& b) {
  const double c = dot(a, b);
  if (c >= 1.0) return {};
  if (c <= -1.0 + 1e-15) {  // opposite: half a turn about any axis normal to a
    const Vec3 t = std::fabs(a.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    return from_axis_angle(cross(a, t), M_PI);
  }
  const Vec3 axis = cross(a, b);
  return normalized(Quat{1.0 + c, axis.x, axis.y, axis.z});
}

// q v q* for a unit q (the Rodrigues form: v + 2 w (u x v) + 2 u x (u x v)).
constexpr Vec3 rotate(const Quat& q, const Vec3& v) {
  const Vec3 u{q.x, q.y, q.z};
  const Vec3 t = 2.0 * cross(u, v);
  return v + q.w * t + cross(u, t);
}
constexpr Vec3 rotate_inverse(const Quat& q, const Vec3& v) { return rotate(conjugate(q), v); }

// The orientation after turning at angular velocity omega (world frame, rad/s) for dt: the
// exact rotation by |omega| dt about omega, applied on the world side, renormalised.
inline Quat advance(const Quat& q, const Vec3& omega, double dt) {
  return normalized(from_axis_angle(omega, norm(omega) * dt) * q);
}

using Mat3 = std::array<std::array<double, 3>, 3>;

constexpr Vec3 operator*(const Mat3& m, const Vec3& v) {
  return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
          m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
          m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
}

// Inverse of a symmetric positive-definite matrix (an inertia tensor) by cofactors.
inline Mat3 inverse(const Mat3& m) {
  const double c00 = m[1][1] * m[2][2] - m[1][2] * m[2][1];
  const double c01 = m[1][2] * m[2][0] - m[1][0] * m[2][2];
  const double c02 = m[1][0] * m[2][1] - m[1][1] * m[2][0];
  const double det = m[0][0] * c00 + m[0][1] * c01 + m[0][2] * c02;
  const double k = 1.0 / det;
  Mat3 r{};
  r[0][0] = c00 * k;
  r[1][0] = c01 * k;
  r[2][0] = c02 * k;
  r[0][1] = (m[0][2] * m[2][1] - m[0][1] * m[2][2]) * k;
  r[1][1] = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) * k;
  r[2][1] = (m[0][1] * m[2][0] - m[0][0] * m[2][1]) * k;
  r[0][2] = (m[0][1] * m[1][2] - m[0][2] * m[1][1]) * k;
  r[1][2] = (m[0][2] * m[1][0] - m[0][0] * m[1][2]) * k;
  r[2][2] = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) * k;
  return r;
}

inline double determinant(const Mat3& m) {
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
         m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

}  // namespace intrude
