// Motion tables (reading, checking, interpolating) and the mass properties of the primitives.
#include "intrude/boundary/motion.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace intrude {

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, ',')) out.push_back(trim(f));
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

// Shortest text that reads back as v (0.06, not 0.059999999999999998).
std::string fmt(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace

MotionTable read_motion_table(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the motion table");
  const auto fail = [&](std::size_t line, const std::string& what) {
    throw std::runtime_error(path + ":" + std::to_string(line) + ": " + what);
  };
  std::string text;
  std::size_t line_no = 0;
  // The header: the first line that is not blank.
  std::vector<std::string> names;
  while (std::getline(in, text)) {
    ++line_no;
    if (!trim(text).empty()) {
      names = split_fields(text);
      break;
    }
  }
  if (names.empty())
    throw std::runtime_error(path + ": empty motion table (needs a header t,x,y,z)");
  const std::size_t header_line = line_no;
  const std::vector<std::string> known{"t",  "x",  "y",  "z",  "rx", "ry",
                                       "rz", "qw", "qx", "qy", "qz"};
  std::vector<int> column(known.size(), -1);  // known name -> field index
  for (std::size_t c = 0; c < names.size(); ++c) {
    const auto it = std::find(known.begin(), known.end(), names[c]);
    if (it == known.end())
      fail(header_line,
           "unknown column '" + names[c] +
               "' (the columns are t, x, y, z and either rx, ry, rz or qw, qx, qy, qz)");
    const auto k = static_cast<std::size_t>(it - known.begin());
    if (column[k] >= 0) fail(header_line, "column '" + names[c] + "' appears twice");
    column[k] = static_cast<int>(c);
  }
  const auto count = [&](std::size_t from, std::size_t n) {
    std::size_t c = 0;
    for (std::size_t k = from; k < from + n; ++k) c += column[k] >= 0;
    return c;
  };
  if (count(0, 4) != 4) fail(header_line, "the columns t, x, y and z are all required");
  const std::size_t nrot = count(4, 3), nquat = count(7, 4);
  if ((nrot != 0 && nrot != 3) || (nquat != 0 && nquat != 4))
    fail(header_line, "an orientation needs all of rx, ry, rz or all of qw, qx, qy, qz");
  if (nrot == 3 && nquat == 4)
    fail(header_line, "give the orientation either as rx, ry, rz or as qw, qx, qy, qz, not both");

  MotionTable t;
  while (std::getline(in, text)) {
    ++line_no;
    if (trim(text).empty()) continue;
    const std::vector<std::string> f = split_fields(text);
    if (f.size() != names.size())
      fail(line_no, "has " + std::to_string(f.size()) + " values, the header names " +
                        std::to_string(names.size()) + " columns");
    std::vector<double> v(known.size(), 0.0);
    for (std::size_t k = 0; k < known.size(); ++k) {
      if (column[k] < 0) continue;
      const std::string& s = f[static_cast<std::size_t>(column[k])];
      char* end = nullptr;
      errno = 0;
      const double d = std::strtod(s.c_str(), &end);
      if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(d))
        fail(line_no, "value '" + s + "' of column '" + known[k] + "' is not a finite number");
      v[k] = d;
    }
    if (!t.time.empty() && !(v[0] > t.time.back()))
      fail(line_no, "time " + fmt(v[0]) + " is not after the time " + fmt(t.time.back()) +
                        " of the row before (times must increase strictly)");
    Quat q;
    if (nrot == 3) {
      const Vec3 r{v[4], v[5], v[6]};
      q = from_axis_angle(r, norm(r));
    } else if (nquat == 4) {
      const Quat raw{v[7], v[8], v[9], v[10]};
      if (raw.w == 0.0 && raw.x == 0.0 && raw.y == 0.0 && raw.z == 0.0)
        fail(line_no, "the quaternion (0, 0, 0, 0) is not a rotation");
      q = normalized(raw);
    }
    t.time.push_back(v[0]);
    t.position.push_back({v[1], v[2], v[3]});
    t.orientation.push_back(q);
  }
  if (t.time.size() < 2)
    throw std::runtime_error(path + ": a motion table needs at least two rows, it has " +
                             std::to_string(t.time.size()));
  return t;
}

void validate_table(const MotionTable& t, const std::string& what) {
  const std::size_t n = t.time.size();
  if (n < 2)
    throw std::invalid_argument(what + ": a motion table needs at least two rows, it has " +
                                std::to_string(n));
  if (t.position.size() != n || t.orientation.size() != n)
    throw std::invalid_argument(what + ": the table's time, position and orientation columns " +
                                "differ in length");
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3& x = t.position[k];
    const Quat& q = t.orientation[k];
    const double qn = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    if (!std::isfinite(t.time[k]) || !std::isfinite(x.x) || !std::isfinite(x.y) ||
        !std::isfinite(x.z) || !(std::fabs(qn - 1.0) < 1e-9))
      throw std::invalid_argument(what + ": row " + std::to_string(k) +
                                  " has a value that is not finite or a quaternion that is not "
                                  "of unit length");
    if (k > 0 && !(t.time[k] > t.time[k - 1]))
      throw std::invalid_argument(what + ": row " + std::to_string(k) + " has time " +
                                  fmt(t.time[k]) + ", not after " + fmt(t.time[k - 1]) +
                                  " (times must increase strictly)");
  }
}

Quat slerp(const Quat& a, const Quat& b0, double s) {
  double c = a.w * b0.w + a.x * b0.x + a.y * b0.y + a.z * b0.z;
  const Quat b = c < 0.0 ? Quat{-b0.w, -b0.x, -b0.y, -b0.z} : b0;  // the shorter arc
  c = std::fabs(c);
  double ka, kb;
  if (c > 1.0 - 1e-12) {  // nearly the same rotation: linear, then normalised
    ka = 1.0 - s;
    kb = s;
  } else {
    const double angle = std::acos(c);
    const double sn = std::sin(angle);
    ka = std::sin((1.0 - s) * angle) / sn;
    kb = std::sin(s * angle) / sn;
  }
  return normalized(
      {ka * a.w + kb * b.w, ka * a.x + kb * b.x, ka * a.y + kb * b.y, ka * a.z + kb * b.z});
}

Pose pose_at(const MotionTable& t, double time, std::uint32_t& row) {
  const std::size_t n = t.time.size();
  if (time <= t.time.front()) {
    row = 0;
    return {t.position.front(), t.orientation.front()};
  }
  if (time >= t.time.back()) {
    row = static_cast<std::uint32_t>(n - 1);
    return {t.position.back(), t.orientation.back()};
  }
  std::size_t k = std::min<std::size_t>(row, n - 2);
  if (t.time[k] > time) k = 0;  // the hint is past the time: search from the start
  while (t.time[k + 1] <= time) ++k;
  row = static_cast<std::uint32_t>(k);
  const double s = (time - t.time[k]) / (t.time[k + 1] - t.time[k]);
  const Vec3 x = t.position[k] + s * (t.position[k + 1] - t.position[k]);
  return {x, slerp(t.orientation[k], t.orientation[k + 1], s)};
}

MassProperties mass_properties(const Shape& shape, double density) {
  if (!(density > 0.0) || !std::isfinite(density))
    throw std::invalid_argument("mass_properties: density " + fmt(density) + " must be > 0");
  MassProperties m;
  const auto diagonal = [&](double a, double b, double c) {
    m.inertia = Mat3{};
    m.inertia[0][0] = a, m.inertia[1][1] = b, m.inertia[2][2] = c;
  };
  std::visit(
      [&](const auto& s) {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, Plane>) {
          throw std::invalid_argument("mass_properties: a plane has no mass (not a solid)");
        } else if constexpr (std::is_same_v<T, Prism>) {
          const Vec3 h = s.half;
          m.mass = density * 8.0 * h.x * h.y * h.z;
          const double k = m.mass / 3.0;
          diagonal(k * (h.y * h.y + h.z * h.z), k * (h.x * h.x + h.z * h.z),
                   k * (h.x * h.x + h.y * h.y));
        } else if constexpr (std::is_same_v<T, Cylinder>) {
          const double r2 = s.radius * s.radius, l = s.half_length;
          m.mass = density * M_PI * r2 * 2.0 * l;
          const double across = m.mass * (0.25 * r2 + l * l / 3.0);
          diagonal(0.5 * m.mass * r2, across, across);
        } else if constexpr (std::is_same_v<T, Sphere>) {
          const double r = s.radius;
          m.mass = density * 4.0 / 3.0 * M_PI * r * r * r;
          const double i = 0.4 * m.mass * r * r;
          diagonal(i, i, i);
        } else if constexpr (std::is_same_v<T, Cone>) {
          // Centre of mass a quarter of the height above the base; the moments about it.
          const double r2 = s.radius * s.radius, h = s.height;
          m.mass = density * M_PI * r2 * h / 3.0;
          m.center_offset = {0.25 * h, 0.0, 0.0};
          const double across = m.mass * (3.0 / 20.0 * r2 + 3.0 / 80.0 * h * h);
          diagonal(0.3 * m.mass * r2, across, across);
        } else if constexpr (std::is_same_v<T, MeshShape>) {
          // The closed surface's volume integrals (throws for an open mesh).
          const MeshMassProperties mp = s.mesh->mass_properties(density);
          m.mass = mp.mass;
          m.center_offset = mp.center;
          m.inertia = mp.inertia;
        } else {
          // A new kind of shape needs its branch here.
          static_assert(sizeof(T) == 0, "mass_properties: a shape without mass properties");
        }
      },
      shape);
  return m;
}

namespace {

// A rotation matrix (columns: images of the basis vectors) as a unit quaternion.
Quat quat_from_matrix(const Mat3& r) {
  const double tr = r[0][0] + r[1][1] + r[2][2];
  Quat q;
  if (tr > 0.0) {
    const double s = 2.0 * std::sqrt(1.0 + tr);
    q = {0.25 * s, (r[2][1] - r[1][2]) / s, (r[0][2] - r[2][0]) / s, (r[1][0] - r[0][1]) / s};
  } else if (r[0][0] > r[1][1] && r[0][0] > r[2][2]) {
    const double s = 2.0 * std::sqrt(1.0 + r[0][0] - r[1][1] - r[2][2]);
    q = {(r[2][1] - r[1][2]) / s, 0.25 * s, (r[0][1] + r[1][0]) / s, (r[0][2] + r[2][0]) / s};
  } else if (r[1][1] > r[2][2]) {
    const double s = 2.0 * std::sqrt(1.0 + r[1][1] - r[0][0] - r[2][2]);
    q = {(r[0][2] - r[2][0]) / s, (r[0][1] + r[1][0]) / s, 0.25 * s, (r[1][2] + r[2][1]) / s};
  } else {
    const double s = 2.0 * std::sqrt(1.0 + r[2][2] - r[0][0] - r[1][1]);
    q = {(r[1][0] - r[0][1]) / s, (r[0][2] + r[2][0]) / s, (r[1][2] + r[2][1]) / s, 0.25 * s};
  }
  return normalized(q);
}

}  // namespace

PrincipalAxes principal_axes(const Mat3& inertia) {
  // Cyclic Jacobi rotations on the symmetric matrix; a diagonal tensor is returned as it is
  // (identity frame), so that primitives keep their exact moments.
  Mat3 a = inertia;
  Mat3 v{};
  v[0][0] = v[1][1] = v[2][2] = 1.0;
  for (int sweep = 0; sweep < 50; ++sweep) {
    const double off = std::fabs(a[0][1]) + std::fabs(a[0][2]) + std::fabs(a[1][2]);
    if (off == 0.0) break;
    for (int p = 0; p < 2; ++p)
      for (int q = p + 1; q < 3; ++q) {
        if (a[p][q] == 0.0) continue;
        const double theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
        const double t =
            (theta >= 0.0 ? 1.0 : -1.0) / (std::fabs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
        for (int k = 0; k < 3; ++k) {  // a <- J^T a J
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < 3; ++k) {
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
        for (int k = 0; k < 3; ++k) {  // v <- v J
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
  }
  if (determinant(v) < 0.0)
    for (int k = 0; k < 3; ++k) v[k][2] = -v[k][2];
  PrincipalAxes out;
  out.moments = {a[0][0], a[1][1], a[2][2]};
  out.frame = quat_from_matrix(v);
  return out;
}

}  // namespace intrude
