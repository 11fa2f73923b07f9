// The World's state on disk and its fingerprint: the binary checkpoint (format "INRPCK05": the
// full state, lists and contact history, so that a restored run continues bit for bit; format
// 04, the same without the motion state of tables, servos and free bodies, and 03, without the
// bodies' orientation and motion state, are still read) and an FNV-1a checksum over every
// evolving array. World::load checks what it reads (every index in range, every state value
// finite) before anything is derived from it; the files around it are sealed by a CRC-32
// (core/atomic_file.hpp).
#include <cmath>
#include <istream>
#include <limits>
#include <ostream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <variant>

#include "intrude/core/binary_io.hpp"
#include "intrude/sim/world.hpp"

namespace intrude {

namespace {

struct Fnv {
  std::uint64_t h = 1469598103934665603ull;
  void bytes(const void* data, std::size_t len) {
    const auto* c = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < len; ++i) {
      h ^= c[i];
      h *= 1099511628211ull;
    }
  }
  template <class T>
  void vec(const std::vector<T>& a) {
    bytes(a.data(), a.size() * sizeof(T));
  }
};

using binary::get;
using binary::get_vec;
using binary::put;
using binary::put_vec;

constexpr std::uint64_t kCheckpointMagic03 = 0x33304b4350524e49ull;  // "INRPCK03"
constexpr std::uint64_t kCheckpointMagic04 = 0x34304b4350524e49ull;  // "INRPCK04"
constexpr std::uint64_t kCheckpointMagic = 0x35304b4350524e49ull;    // "INRPCK05"

// The point a shape is placed by (plane point, centre): kept apart from the body's reference,
// which differs from it for a free cone (its centre of mass) and by round-off after moves.
Vec3 anchor_of(const Shape& s) {
  return std::visit(
      [](const auto& shape) {
        if constexpr (std::is_same_v<std::decay_t<decltype(shape)>, Plane>)
          return shape.point;
        else
          return shape.center;
      },
      s);
}

bool finite(double v) { return std::isfinite(v); }
bool finite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
bool finite(const Quat& q) {
  return std::isfinite(q.w) && std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z);
}

[[noreturn]] void corrupt(const std::string& what) {
  throw std::runtime_error("checkpoint is corrupt (" + what + ")");
}

template <class T>
void check_finite(const std::vector<T>& a, const char* what) {
  for (std::size_t k = 0; k < a.size(); ++k)
    if (!finite(a[k])) corrupt(std::string(what) + " " + std::to_string(k) + " is not finite");
}

// A CSR index: offset of size n + 1 from 0 to m, not decreasing.
void check_offsets(const std::vector<std::uint32_t>& offset, std::size_t n, std::size_t m,
                   const char* what) {
  if (offset.empty() && n == 0 && m == 0) return;
  if (offset.size() != n + 1 || offset.front() != 0 || offset.back() != m)
    corrupt(std::string(what) + " offsets");
  for (std::size_t i = 0; i < n; ++i)
    if (offset[i + 1] < offset[i]) corrupt(std::string(what) + " offsets decrease");
}

}  // namespace

// Everything a loaded state's indices point at exists and every state value is finite, before
// anything is derived from them (a damaged file must not crash or run on).
void World::check_loaded_lists() const {
  const Particles& p = particles;
  const std::size_t n = p.position.size();
  for (const std::size_t size :
       {p.velocity.size(), p.angular_velocity.size(), p.force.size(), p.torque.size(),
        p.radius.size(), p.mass.size(), p.inv_mass.size(), p.inv_inertia.size(), p.material.size(),
        p.id.size(), position_at_build_.size()})
    if (size != n) corrupt("particle arrays of different lengths");
  if (n > std::numeric_limits<std::uint32_t>::max()) corrupt("particle count");
  if (!finite(time_) || time_ < 0.0 || !finite(settings.timestep) || settings.timestep <= 0.0 ||
      !finite(settings.gravity) || !finite(settings.skin) || settings.skin < 0.0)
    corrupt("time or settings");
  std::vector<std::uint8_t> seen(n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    if (p.id[k] >= n || seen[p.id[k]]++) corrupt("grain id " + std::to_string(p.id[k]));
    if (p.material[k] >= materials.size())
      corrupt("material index " + std::to_string(p.material[k]));
    if (!(p.radius[k] > 0.0) || !finite(p.radius[k]) || !(p.mass[k] > 0.0) || !finite(p.mass[k]) ||
        !(p.inv_mass[k] >= 0.0) || !finite(p.inv_mass[k]) || !(p.inv_inertia[k] >= 0.0) ||
        !finite(p.inv_inertia[k]))
      corrupt("radius or mass of grain " + std::to_string(p.id[k]));
  }
  check_finite(p.position, "position of slot");
  check_finite(p.velocity, "velocity of slot");
  check_finite(p.angular_velocity, "angular velocity of slot");
  check_finite(p.force, "force on slot");
  check_finite(p.torque, "torque on slot");
  check_finite(position_at_build_, "position at the last rebuild of slot");
  // Pairs: partners j > i, ascending; the reverse index lists every pair once under its partner.
  const std::size_t m = pairs_.partner.size();
  check_offsets(pairs_.offset, n, m, "pair list");
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t k = pairs_.offset[i]; k < pairs_.offset[i + 1]; ++k)
      if (pairs_.partner[k] <= i || pairs_.partner[k] >= n ||
          (k > pairs_.offset[i] && pairs_.partner[k] <= pairs_.partner[k - 1]))
        corrupt("pair partner " + std::to_string(pairs_.partner[k]) + " of slot " +
                std::to_string(i));
  if (pairs_.spring.size() != m || pairs_.reverse_pair.size() != m) corrupt("pair arrays");
  check_finite(pairs_.spring, "spring of pair");
  check_offsets(pairs_.reverse_offset, n, m, "reverse pair index");
  std::vector<std::uint8_t> listed(m, 0);
  for (std::size_t j = 0; j < n; ++j)
    for (std::uint32_t r = pairs_.reverse_offset[j]; r < pairs_.reverse_offset[j + 1]; ++r) {
      const std::uint32_t k = pairs_.reverse_pair[r];
      if (k >= m || listed[k]++ || pairs_.partner[k] != j) corrupt("reverse pair index");
    }
  const std::size_t nb = boundary_.particle.size();
  if (boundary_.body.size() != nb || boundary_.spring.size() != nb) corrupt("boundary arrays");
  for (std::size_t e = 0; e < nb; ++e)
    if (boundary_.particle[e] >= n || boundary_.body[e] >= bodies.size())
      corrupt("boundary contact " + std::to_string(e));
  check_finite(boundary_.spring, "spring of boundary contact");
}

std::uint64_t World::state_checksum() const {
  require_finished("state_checksum");
  Fnv f;
  f.vec(particles.position);
  f.vec(particles.velocity);
  f.vec(particles.angular_velocity);
  f.vec(particles.force);
  f.vec(particles.torque);
  f.vec(particles.id);
  f.vec(pairs_.partner);
  f.vec(pairs_.spring);
  f.vec(boundary_.spring);
  for (const Body& b : bodies) {
    f.bytes(&b.force, sizeof(Vec3));
    f.bytes(&b.reference, sizeof(Vec3));
    f.bytes(&b.orientation, sizeof(Quat));
    f.bytes(&b.velocity, sizeof(Vec3));
    f.bytes(&b.angular_velocity, sizeof(Vec3));
    if (b.motion.kind == MotionKind::kPrescribed) continue;
    f.bytes(&b.motion.error_integral, sizeof(double));
    f.bytes(&b.motion.angular_momentum, sizeof(Vec3));
  }
  f.bytes(&time_, sizeof(time_));
  return f.h;
}

void World::save(std::ostream& out) const {
  require_finished("save");
  if (is_periodic(settings.period))
    throw std::logic_error("World::save: periodic worlds are not checkpointed");
  put(out, kCheckpointMagic);
  put(out, time_);
  put(out, steps_);
  put(out, rebuilds_);
  put(out, settings.timestep);
  put(out, settings.gravity);
  put(out, settings.skin);
  put(out, settings.sort_every_rebuilds);
  const Particles& p = particles;
  put_vec(out, p.position);
  put_vec(out, p.velocity);
  put_vec(out, p.angular_velocity);
  put_vec(out, p.force);
  put_vec(out, p.torque);
  put_vec(out, p.radius);
  put_vec(out, p.mass);
  put_vec(out, p.inv_mass);
  put_vec(out, p.inv_inertia);
  put_vec(out, p.material);
  put_vec(out, p.id);
  put_vec(out, pairs_.offset);
  put_vec(out, pairs_.partner);
  put_vec(out, pairs_.spring);
  put_vec(out, pairs_.reverse_offset);
  put_vec(out, pairs_.reverse_pair);
  put_vec(out, boundary_.particle);
  put_vec(out, boundary_.body);
  put_vec(out, boundary_.spring);
  put_vec(out, position_at_build_);
  put(out, times_);
  // The last force pass per contact (snapshots and statistics read them right after a load).
  // Per pair k in list order (kept in reverse-list order in memory).
  // The torques on j are those of the cross-block pairs (the others are not kept).
  put_vec(out, contact_force_);
  put_vec(out, std::vector<Vec3>{});  // an empty slot of format 03 (readers skip it)
  std::vector<Vec3> by_pair(cross_torque_j_.size());
  for (std::size_t k = 0; k < by_pair.size(); ++k)
    by_pair[k] = cross_torque_j_[pairs_.reverse_slot[k]];
  put_vec(out, by_pair);
  put_vec(out, boundary_force_);
  put_vec(out, boundary_torque_);
  put_vec(out, boundary_body_torque_);
  const std::uint64_t nb = bodies.size();
  put(out, nb);
  for (const Body& b : bodies) {
    put(out, b.reference);
    put(out, b.velocity);
    put(out, b.force);
    put(out, b.torque);
    put(out, b.moved_since_build);
    put(out, b.orientation);
    put(out, b.angular_velocity);
    put(out, b.motion.segment);
    put(out, static_cast<std::uint32_t>(b.motion.segment_started));
    put(out, b.motion.pivot_now);
    put(out, static_cast<std::uint32_t>(b.motion.kind));
    put(out, anchor_of(b.shape));
    put(out, b.motion.row);
    put(out, b.motion.error_integral);
    put(out, b.motion.angular_momentum);
    put(out, static_cast<std::uint32_t>(b.motion.free_started));
  }
}

void World::load(std::istream& in) {
  if (is_periodic(settings.period))
    throw std::logic_error("World::load: periodic worlds are not checkpointed");
  pending_ = {};  // the loaded state is a finished step
  std::uint64_t magic = 0;
  get(in, magic);
  if (magic != kCheckpointMagic && magic != kCheckpointMagic04 && magic != kCheckpointMagic03)
    throw std::runtime_error("not an intrude checkpoint");
  get(in, time_);
  get(in, steps_);
  get(in, rebuilds_);
  get(in, settings.timestep);
  get(in, settings.gravity);
  get(in, settings.skin);
  get(in, settings.sort_every_rebuilds);
  Particles& p = particles;
  get_vec(in, p.position);
  get_vec(in, p.velocity);
  get_vec(in, p.angular_velocity);
  get_vec(in, p.force);
  get_vec(in, p.torque);
  get_vec(in, p.radius);
  get_vec(in, p.mass);
  get_vec(in, p.inv_mass);
  get_vec(in, p.inv_inertia);
  get_vec(in, p.material);
  get_vec(in, p.id);
  get_vec(in, pairs_.offset);
  get_vec(in, pairs_.partner);
  get_vec(in, pairs_.spring);
  get_vec(in, pairs_.reverse_offset);
  get_vec(in, pairs_.reverse_pair);
  get_vec(in, boundary_.particle);
  get_vec(in, boundary_.body);
  get_vec(in, boundary_.spring);
  get_vec(in, position_at_build_);
  get(in, times_);
  check_loaded_lists();
  fill_reverse_slots(pairs_);
  get_vec(in, contact_force_);
  if (contact_force_.size() != pairs_.pairs())
    throw std::runtime_error("checkpoint is corrupt (pair forces)");
  check_finite(contact_force_, "force of pair");
  std::vector<Vec3> by_pair;
  get_vec(in, by_pair);  // the slot of format 03 that writers leave empty (older files: skipped)
  get_vec(in, by_pair);
  if (by_pair.size() != pairs_.pairs())
    throw std::runtime_error("checkpoint is corrupt (pair torques)");
  check_finite(by_pair, "torque of pair");
  // The reduction reads only entries that the contact loop of the same force pass writes (or
  // clears: every pair counts as touching before the first pass), so the reverse-list buffers need
  // no restoring beyond their size; the forces are restored for the cross pairs all the same.
  cross_force_.resize(by_pair.size());
  cross_torque_j_.resize(by_pair.size());
  for (std::size_t k = 0; k < by_pair.size(); ++k) {
    cross_force_[pairs_.reverse_slot[k]] = contact_force_[k];
    cross_torque_j_[pairs_.reverse_slot[k]] = by_pair[k];
  }
  touched_.assign(pairs_.pairs(), 1);
  index_lists();
  get_vec(in, boundary_force_);
  get_vec(in, boundary_torque_);
  get_vec(in, boundary_body_torque_);
  if (boundary_force_.size() != boundary_.size() || boundary_torque_.size() != boundary_.size() ||
      boundary_body_torque_.size() != boundary_.size())
    corrupt("boundary forces");
  check_finite(boundary_force_, "force of boundary contact");
  check_finite(boundary_torque_, "torque of boundary contact");
  check_finite(boundary_body_torque_, "body torque of boundary contact");
  std::uint64_t nb = 0;
  get(in, nb);
  if (nb != bodies.size())
    throw std::runtime_error("checkpoint has " + std::to_string(nb) + " bodies, the scene has " +
                             std::to_string(bodies.size()));
  for (Body& b : bodies) {
    Vec3 reference;
    get(in, reference);
    place(b.shape, reference);
    b.reference = reference;
    get(in, b.velocity);
    get(in, b.force);
    get(in, b.torque);
    get(in, b.moved_since_build);
    if (magic == kCheckpointMagic03) continue;  // unturned bodies with constant velocity
    get(in, b.orientation);
    get(in, b.angular_velocity);
    std::uint32_t started = 0;
    get(in, b.motion.segment);
    get(in, started);
    b.motion.segment_started = started != 0;
    get(in, b.motion.pivot_now);
    if (!b.motion.segments.empty() && b.motion.segment >= b.motion.segments.size())
      throw std::runtime_error("checkpoint is corrupt (motion segment of body '" + b.name + "')");
    if (magic == kCheckpointMagic04) continue;  // prescribed motion only
    std::uint32_t kind = 0, free_started = 0;
    Vec3 anchor;
    get(in, kind);
    if (kind != static_cast<std::uint32_t>(b.motion.kind))
      throw std::runtime_error("checkpoint has another kind of motion for body '" + b.name + "'");
    get(in, anchor);
    place(b.shape, anchor);
    get(in, b.motion.row);
    get(in, b.motion.error_integral);
    get(in, b.motion.angular_momentum);
    get(in, free_started);
    b.motion.free_started = free_started != 0;
  }
  for (const Body& b : bodies) {
    if (!finite(b.reference) || !finite(b.velocity) || !finite(b.force) || !finite(b.torque) ||
        !finite(b.moved_since_build) || !finite(b.orientation) || !finite(b.angular_velocity) ||
        !finite(b.motion.pivot_now) || !finite(b.motion.error_integral) ||
        !finite(b.motion.angular_momentum) || !finite(anchor_of(b.shape)))
      corrupt("state of body '" + b.name + "' is not finite");
    if (!b.motion.table.time.empty() && b.motion.row >= b.motion.table.time.size())
      corrupt("motion table row of body '" + b.name + "'");
  }
  for (Body& b : bodies) start_body(b);  // checks, extents, mesh indexes
  if (contact_force_.size() != pairs_.pairs() || boundary_force_.size() != boundary_.size())
    throw std::runtime_error("checkpoint is corrupt (contact arrays)");
  ready_ = true;
}

}  // namespace intrude
