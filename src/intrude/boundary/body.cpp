// Body motion over a step (prescribed, table, servo, free), the checks of a motion against
// the step, and the boundary candidate list lookup.
#include "intrude/boundary/body.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

namespace intrude {

namespace {

// Prescribed motion: enters the segment in force at `time` (segments end at their end_time) and
// sets the body's velocities from it. Returns the pivot's velocity.
Vec3 apply_segment(Body& b, double time) {
  Motion& m = b.motion;
  while (m.segment + 1 < m.segments.size() && time >= m.segments[m.segment].end_time) {
    ++m.segment;
    m.segment_started = false;
  }
  const MotionSegment& s = m.segments[m.segment];
  if (!m.segment_started) {
    m.pivot_now = s.has_pivot ? s.pivot : b.reference;
    m.segment_started = true;
  }
  b.angular_velocity = s.angular_velocity;
  b.velocity = s.velocity + cross(s.angular_velocity, b.reference - m.pivot_now);
  return s.velocity;
}

// Shortest text that reads back as v.
std::string num(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

bool is_unit(const Vec3& a) { return std::fabs(norm(a) - 1.0) < 1e-9; }

}  // namespace

void Body::advance(double dt, double time) {
  switch (motion.kind) {
    case MotionKind::kPrescribed:
      break;
    case MotionKind::kTable:
      return advance_table(dt, time);
    case MotionKind::kServo:
      return advance_servo(dt);
    case MotionKind::kFree:
      return drift_free(dt);
  }
  Vec3 pivot_velocity = velocity;
  const bool prescribed = !motion.segments.empty();
  if (prescribed) pivot_velocity = apply_segment(*this, time);
  if (angular_velocity == Vec3{}) {
    if (velocity == Vec3{}) return;
    const Vec3 dx = dt * velocity;
    translate(shape, dx);
    reference += dx;
    moved_since_build += norm(dx);
    if (prescribed) motion.pivot_now += dx;
    return;
  }
  // A turn by |w| dt about w through the pivot, which travels with its own velocity; the
  // reference point follows the turn exactly.
  const double angle = norm(angular_velocity) * dt;
  const Quat turn = from_axis_angle(angular_velocity, angle);
  const Vec3 pivot = prescribed ? motion.pivot_now : reference;
  const Vec3 pivot_next = pivot + dt * pivot_velocity;
  const Vec3 next = pivot_next + rotate(turn, reference - pivot);
  const Vec3 dx = next - reference;
  translate(shape, dx);
  reference += dx;  // as the shape: both keep their offset bit for bit
  orientation = normalized(turn * orientation);
  moved_since_build += norm(dx) + angle * extent;
  if (prescribed) {
    motion.pivot_now = pivot_next;
    velocity = pivot_velocity + cross(angular_velocity, reference - pivot_next);
  }
}

// The pose of the table at time + dt, exactly (no accumulation): the velocities are the
// differences of the table's poses over the step, the shape follows by the reference's change.
void Body::advance_table(double dt, double time) {
  const MotionTable& t = motion.table;
  const Pose from = pose_at(t, time, motion.row);
  const Pose to = pose_at(t, time + dt, motion.row);
  velocity = (1.0 / dt) * (to.position - from.position);
  angular_velocity = (1.0 / dt) * rotation_vector(to.orientation * conjugate(from.orientation));
  const Vec3 dx = to.position - reference;
  translate(shape, dx);
  reference += dx;  // as the shape: both keep their offset bit for bit
  const double angle = norm(rotation_vector(to.orientation * conjugate(orientation)));
  orientation = to.orientation;
  moved_since_build += norm(dx) + (angle == 0.0 ? 0.0 : angle * extent);
}

// The speed along the axis from the force error of the last force pass, capped; no rotation.
void Body::advance_servo(double dt) {
  const ServoControl& s = motion.servo;
  const double push = -dot(force, s.axis);
  const double error = (s.target_force - push) / s.target_force;
  const double integral = motion.error_integral + error * dt;
  const double u = s.max_speed * (s.gain * error + s.integral_gain * integral);
  const double capped = std::clamp(u, -s.max_speed, s.max_speed);
  if (capped == u) motion.error_integral = integral;  // no wind-up while at the cap
  velocity = capped * s.axis;
  angular_velocity = {};
  const Vec3 dx = dt * velocity;
  translate(shape, dx);
  reference += dx;
  moved_since_build += norm(dx);
}

Vec3 Body::free_angular_velocity() const {
  const Vec3 body_l = rotate_inverse(orientation, motion.angular_momentum);
  return rotate(orientation, inverse(motion.free.inertia) * body_l);
}

void Body::kick_free(double half_dt, const Vec3& gravity) {
  const FreeBodyProperties& f = motion.free;
  Vec3 a = (1.0 / f.mass) * force + gravity;
  if (f.translation_axis != Vec3{}) a = dot(a, f.translation_axis) * f.translation_axis;
  velocity += half_dt * a;
  if (f.fixed_orientation) return;
  motion.angular_momentum += half_dt * torque;
  angular_velocity = free_angular_velocity();
}

// x += dt v; the orientation by the symmetric splitting of the free rotor of Miller et al.
// (NO_SQUISH, J. Chem. Phys. 116, 8649 (2002)) in the principal frame: turns about the
// principal axes 3, 2, 1, 2, 3 for dt/2, dt/2, dt, dt/2, dt/2, each exact (the body-frame
// angular momentum turns back by the same angle). L in the world frame is unchanged by the
// drift; the splitting is time-reversible and symplectic, so the rotational energy does not
// drift.
void Body::drift_free(double dt) {
  const Vec3 dx = dt * velocity;
  translate(shape, dx);
  reference += dx;
  double angle = 0.0;
  if (!motion.free.fixed_orientation && motion.angular_momentum != Vec3{}) {
    const PrincipalAxes pa = principal_axes(motion.free.inertia);
    Quat q = orientation * pa.frame;
    Vec3 l = rotate_inverse(q, motion.angular_momentum);
    const auto turn = [&](int k, double tau) {
      const Vec3 e{k == 0 ? 1.0 : 0.0, k == 1 ? 1.0 : 0.0, k == 2 ? 1.0 : 0.0};
      const double phi = tau * l[k] / pa.moments[k];
      q = q * from_axis_angle(e, phi);
      l = rotate(from_axis_angle(e, -phi), l);
    };
    turn(2, 0.5 * dt);
    turn(1, 0.5 * dt);
    turn(0, dt);
    turn(1, 0.5 * dt);
    turn(2, 0.5 * dt);
    const Quat next = normalized(q * conjugate(pa.frame));
    angle = norm(rotation_vector(next * conjugate(orientation)));
    orientation = next;
    angular_velocity = free_angular_velocity();
  }
  moved_since_build += norm(dx) + angle * extent;
}

void Body::start(double dt, double skin) {
  const std::string who = "body '" + name + "': ";
  const auto fail = [&](const std::string& what) { throw std::invalid_argument(who + what); };
  // The lists stay valid while no surface point moves more than half the skin between
  // rebuilds; a body that moves that far in one step would pass through grains unseen.
  const auto per_step = [&](const Vec3& v, const Vec3& w) {
    return (norm(v) + (w == Vec3{} ? 0.0 : norm(w) * extent)) * dt;
  };
  const auto check_move = [&](double move, const std::string& where) {
    if (!(move <= 0.5 * skin))
      fail("moves up to " + num(move) + " m per step of " + num(dt) + " s" + where +
           ", more than half the skin (" + num(0.5 * skin) +
           " m): its speed must be <= skin / (2 dt) = " + num(0.5 * skin / dt) + " m/s");
  };
  if (motion.kind == MotionKind::kPrescribed) {
    double move = motion.segments.empty() ? per_step(velocity, angular_velocity) : 0.0;
    for (const MotionSegment& s : motion.segments)
      move = std::max(move, per_step(s.velocity, s.angular_velocity));
    check_move(move, "");
    return;
  }
  if (motion.kind == MotionKind::kTable) {
    const MotionTable& t = motion.table;
    validate_table(t, who + "motion table");
    // Between rows the pose moves at a constant speed and turns at a constant rate: the
    // fastest pair of rows bounds every step.
    double move = 0.0;
    std::size_t fastest = 0;
    if (extent == 0.0) extent = extent_about(shape, reference);
    for (std::size_t k = 0; k + 1 < t.time.size(); ++k) {
      const double angle =
          norm(rotation_vector(t.orientation[k + 1] * conjugate(t.orientation[k])));
      const double path = norm(t.position[k + 1] - t.position[k]) + angle * extent;
      const double m = path / (t.time[k + 1] - t.time[k]) * dt;
      if (k == 0 || m > move) move = m, fastest = k;
    }
    const std::size_t k = fastest;
    check_move(move, " between rows " + std::to_string(k + 1) + " and " + std::to_string(k + 2) +
                         " of its motion table (" + num(norm(t.position[k + 1] - t.position[k])) +
                         " m in " + num(t.time[k + 1] - t.time[k]) + " s)");
  } else if (motion.kind == MotionKind::kServo) {
    const ServoControl& s = motion.servo;
    if (!is_unit(s.axis))
      fail("servo axis of length " + num(norm(s.axis)) + ": the axis must be a unit vector");
    if (!(s.target_force > 0.0) || !std::isfinite(s.target_force))
      fail("servo target force " + num(s.target_force) +
           " N: must be > 0 (the force the body presses on the grains with, along its axis)");
    if (!(s.max_speed > 0.0) || !std::isfinite(s.max_speed))
      fail("servo max speed " + num(s.max_speed) + " m/s: a servo needs a speed cap > 0");
    if (s.max_speed * dt > 0.5 * skin)
      fail("servo max speed " + num(s.max_speed) + " m/s moves the body " + num(s.max_speed * dt) +
           " m per step of " + num(dt) + " s, more than half the skin (" + num(0.5 * skin) +
           " m): the cap must be <= skin / (2 dt) = " + num(0.5 * skin / dt) + " m/s");
    if (!(s.gain >= 0.0) || !std::isfinite(s.gain) || !(s.integral_gain >= 0.0) ||
        !std::isfinite(s.integral_gain))
      fail("servo gains " + num(s.gain) + ", " + num(s.integral_gain) +
           ": must be finite and >= 0");
  } else if (motion.kind == MotionKind::kFree) {
    FreeBodyProperties& f = motion.free;
    if (std::holds_alternative<Plane>(shape)) fail("a plane cannot be a free body");
    if (!(f.mass > 0.0) || !std::isfinite(f.mass))
      fail("free body mass " + num(f.mass) + " kg: must be > 0");
    const Mat3& i = f.inertia;
    const bool symmetric = i[0][1] == i[1][0] && i[0][2] == i[2][0] && i[1][2] == i[2][1];
    const double minor2 = i[0][0] * i[1][1] - i[0][1] * i[1][0];
    if (!f.fixed_orientation &&
        (!symmetric || !(i[0][0] > 0.0) || !(minor2 > 0.0) || !(determinant(i) > 0.0)))
      fail(
          "free body inertia tensor: must be symmetric and positive definite (or the "
          "orientation fixed)");
    if (f.translation_axis != Vec3{} && !is_unit(f.translation_axis))
      fail("free body translation axis of length " + num(norm(f.translation_axis)) +
           ": must be a unit vector (or zero for no constraint)");
    if (!motion.free_started) {
      if (f.translation_axis != Vec3{})
        velocity = dot(velocity, f.translation_axis) * f.translation_axis;
      if (f.fixed_orientation) {
        angular_velocity = {};
        motion.angular_momentum = {};
      } else {
        const Vec3 body_w = rotate_inverse(orientation, angular_velocity);
        motion.angular_momentum = rotate(orientation, f.inertia * body_w);
      }
      motion.free_started = true;
    }
  }
  if (extent == 0.0) extent = extent_about(shape, reference);
}

long BoundaryList::find(std::uint32_t p, std::uint32_t b) const {
  std::size_t lo = 0, hi = particle.size();
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (particle[mid] < p || (particle[mid] == p && body[mid] < b))
      lo = mid + 1;
    else
      hi = mid;
  }
  if (lo < particle.size() && particle[lo] == p && body[lo] == b) return static_cast<long>(lo);
  return -1;
}

}  // namespace intrude
