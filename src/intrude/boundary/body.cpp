// Body motion over a step, and the boundary candidate list lookup.
#include "intrude/boundary/body.hpp"

#include <algorithm>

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

}  // namespace

void Body::advance(double dt, double time) {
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
