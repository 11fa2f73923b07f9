// How a body moves. A body carries its instantaneous kinematics (the velocity of its reference
// point and its angular velocity); its Motion decides them:
//   prescribed  a sequence of segments, each a constant velocity and a constant angular
//               velocity about a pivot that travels with that velocity, until an end time
//               (the last segment lasts for ever); a body with no segments keeps the
//               velocity and angular velocity it was given (walls, the paper's rods).
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "intrude/core/quat.hpp"

namespace intrude {

struct MotionSegment {
  double end_time = std::numeric_limits<double>::infinity();  // s of simulated time
  Vec3 velocity;                                              // of the pivot, m/s
  Vec3 angular_velocity;                                      // rad/s, world frame
  // The point the rotation is about, in world coordinates when the segment begins; it
  // travels with `velocity`. Without one the rotation is about the body's reference point.
  bool has_pivot = false;
  Vec3 pivot;
};

enum class MotionKind : std::uint32_t { kPrescribed = 0 };

struct Motion {
  MotionKind kind = MotionKind::kPrescribed;
  std::vector<MotionSegment> segments;  // prescribed: empty = keep the body's velocities
  // State (checkpointed with the body): the segment in force and the pivot's position now.
  std::uint32_t segment = 0;
  bool segment_started = false;
  Vec3 pivot_now;
};

}  // namespace intrude
