// Snapshot capture from a World, and the compact binary snapshot format.
#include "intrude/analysis/snapshot.hpp"

#include <cmath>
#include <stdexcept>

#include "intrude/core/atomic_file.hpp"
#include "intrude/core/binary_io.hpp"
#include "intrude/sim/world.hpp"

namespace intrude {

Snapshot capture_snapshot(const World& w, double depth, const std::string& label,
                          const std::vector<RodGeometry>& rods) {
  Snapshot s;
  s.time = w.time();
  s.depth = depth;
  s.label = label;
  s.rods = rods;
  const Particles& p = w.particles;
  const std::size_t n = p.size();
  std::vector<std::uint32_t> slot(n);
  for (std::size_t k = 0; k < n; ++k) slot[p.id[k]] = static_cast<std::uint32_t>(k);
  s.id.resize(n);
  s.position.resize(n);
  s.velocity.resize(n);
  s.angular_velocity.resize(n);
  s.radius.resize(n);
  for (std::uint32_t id = 0; id < n; ++id) {
    const std::size_t k = slot[id];
    s.id[id] = id;
    s.position[id] = p.position[k];
    s.velocity[id] = p.velocity[k];
    s.angular_velocity[id] = p.angular_velocity[k];
    s.radius[id] = p.radius[k];
  }
  for (const Body& b : w.bodies) s.body_names.push_back(b.name);
  // Particle pairs in contact: the per-pair forces of the last force pass.
  for_each_overlap(w.pair_list(), p.position, p.radius,
                   [&](std::size_t i, std::uint32_t j, std::uint32_t k, const Vec3& d, double dist,
                       double overlap) {
                     const Vec3 nrm = (1.0 / dist) * d;
                     const Vec3 pk = w.pair_force(k);
                     const double fn = dot(pk, nrm);
                     ContactRecord c;
                     c.a = p.id[i];
                     c.b = p.id[j];
                     c.point = p.position[j] + (p.radius[j] - 0.5 * overlap) * nrm;
                     c.normal_force = std::fabs(fn);
                     c.tangential_force = pk - fn * nrm;
                     s.contacts.push_back(c);
                   });
  const BoundaryList& bl = w.boundary_list();
  const auto& bf = w.boundary_forces();
  for (std::size_t e = 0; e < bl.size(); ++e) {
    const std::uint32_t k = bl.particle[e];
    const SurfacePoint sp = closest_point(w.bodies[bl.body[e]].shape, p.position[k]);
    const double overlap = p.radius[k] - sp.distance;
    if (overlap <= 0.0) continue;
    const double fn = dot(bf[e], sp.normal);
    ContactRecord c;
    c.a = p.id[k];
    c.b = -static_cast<std::int64_t>(bl.body[e]) - 1;
    c.point = p.position[k] - (p.radius[k] - 0.5 * overlap) * sp.normal;
    c.normal_force = std::fabs(fn);
    c.tangential_force = bf[e] - fn * sp.normal;
    s.contacts.push_back(c);
  }
  return s;
}

namespace {

constexpr std::uint64_t kSnapshotMagic01 = 0x3130504e53525449ull;  // "ITRSNP01": no seal
constexpr std::uint64_t kSnapshotMagic = 0x3230504e53525449ull;    // "ITRSNP02", sealed

bool finite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

[[noreturn]] void corrupt(const std::string& what) {
  throw std::runtime_error("snapshot is corrupt (" + what + ")");
}

// Every index of a snapshot read back points at a particle or body, every value is finite.
void check_snapshot(const Snapshot& s) {
  const std::size_t n = s.id.size();
  if (s.position.size() != n || s.velocity.size() != n || s.angular_velocity.size() != n ||
      s.radius.size() != n)
    corrupt("particle arrays of different lengths");
  if (!std::isfinite(s.time) || !std::isfinite(s.depth)) corrupt("time or depth");
  for (std::size_t k = 0; k < n; ++k) {
    if (s.id[k] != k)
      corrupt("particle " + std::to_string(k) + " has id " + std::to_string(s.id[k]));
    if (!finite(s.position[k]) || !finite(s.velocity[k]) || !finite(s.angular_velocity[k]) ||
        !std::isfinite(s.radius[k]) || !(s.radius[k] > 0.0))
      corrupt("particle " + std::to_string(k) + " is not finite");
  }
  for (const ContactRecord& c : s.contacts) {
    const bool b_ok = c.b >= 0 ? static_cast<std::uint64_t>(c.b) < n
                               : static_cast<std::uint64_t>(-(c.b + 1)) < s.body_names.size();
    if (c.a >= n || !b_ok) corrupt("a contact names a particle or body that is not there");
    if (!finite(c.point) || !std::isfinite(c.normal_force) || !finite(c.tangential_force))
      corrupt("a contact is not finite");
  }
  for (const RodGeometry& r : s.rods)
    if (!finite(r.center) || !std::isfinite(r.width) || !std::isfinite(r.length))
      corrupt("a rod is not finite");
}

using binary::get;
using binary::get_string;
using binary::get_vec;
using binary::put;
using binary::put_string;
using binary::put_vec;

}  // namespace

void write_snapshot(const std::string& path, const Snapshot& s) {
  write_sealed(path, [&](std::ostream& o) {
    put(o, kSnapshotMagic);
    put(o, s.time);
    put(o, s.depth);
    put_string(o, s.label);
    put_vec(o, s.id);
    put_vec(o, s.position);
    put_vec(o, s.velocity);
    put_vec(o, s.angular_velocity);
    put_vec(o, s.radius);
    put_vec(o, s.contacts);
    put_vec(o, s.rods);
    put(o, static_cast<std::uint64_t>(s.body_names.size()));
    for (const auto& b : s.body_names) put_string(o, b);
  });
}

Snapshot read_snapshot(const std::string& path) {
  Snapshot s;
  read_sealed(path, [&](std::istream& i) {
    std::uint64_t magic = 0;
    get(i, magic);
    if (magic == kSnapshotMagic01)
      throw std::runtime_error(
          "a snapshot of an older intrude without a checksum: run the case again to rewrite it");
    if (magic != kSnapshotMagic) throw std::runtime_error("not an intrude snapshot");
    get(i, s.time);
    get(i, s.depth);
    s.label = get_string(i, 4096);
    get_vec(i, s.id);
    get_vec(i, s.position);
    get_vec(i, s.velocity);
    get_vec(i, s.angular_velocity);
    get_vec(i, s.radius);
    get_vec(i, s.contacts);
    get_vec(i, s.rods);
    std::uint64_t nb = 0;
    get(i, nb);
    if (nb > 1024) throw std::runtime_error("snapshot is corrupt (body count)");
    for (std::uint64_t k = 0; k < nb; ++k) s.body_names.push_back(get_string(i, 4096));
    check_snapshot(s);
    return true;
  });
  return s;
}

}  // namespace intrude
