// How a body moves. A body carries its instantaneous kinematics (the velocity of its reference
// point and its angular velocity); its Motion decides them:
//   prescribed  a sequence of segments, each a constant velocity and a constant angular
//               velocity about a pivot that travels with that velocity, until an end time
//               (the last segment lasts for ever); a body with no segments keeps the
//               velocity and angular velocity it was given (walls, the paper's rods).
//   table       the pose (position of the reference, orientation) tabulated against time,
//               linear in position and slerp in orientation between rows; at rest at the
//               first pose before the first row and at the last pose after the last row.
//   servo       pressed along a unit axis towards a target force: the speed along the axis
//               follows the force error (proportional, optional integral), capped at v_max.
//   free        a rigid body moved by the grains' force and torque and by gravity,
//               integrated by velocity Verlet with the grains (kick, drift, kick); its
//               reference point is its centre of mass.
// docs/physics.md (Body motion) gives the equations.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "intrude/boundary/shapes.hpp"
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

enum class MotionKind : std::uint32_t { kPrescribed = 0, kTable = 1, kServo = 2, kFree = 3 };

// Poses against time: row k puts the body's reference at position[k] with orientation[k]
// (about the reference, from the shape as stored) at time[k]. Times strictly increasing, at
// least two rows (validate_table).
struct MotionTable {
  std::vector<double> time;       // s
  std::vector<Vec3> position;     // m
  std::vector<Quat> orientation;  // unit
};

struct Pose {
  Vec3 position;
  Quat orientation;
};

// Reads a CSV table: a header naming the columns, then one row per line. Columns: t, x, y, z
// (required), and either rx, ry, rz (a rotation vector, axis times angle in rad) or qw, qx, qy,
// qz (a quaternion, normalised on reading); without them the orientation is the identity.
// Errors (std::runtime_error) name the file, the line, the value and the rule.
MotionTable read_motion_table(const std::string& path);
// Throws std::invalid_argument naming `what` unless the table has at least two rows, equal
// column lengths, finite values and strictly increasing times.
void validate_table(const MotionTable& table, const std::string& what);
// The pose at time t; `row` is a search hint (the row at or before t, updated).
Pose pose_at(const MotionTable& table, double t, std::uint32_t& row);
// Spherical linear interpolation from a to b (s in [0, 1]), along the shorter arc.
Quat slerp(const Quat& a, const Quat& b, double s);

// Force control along `axis`: push = -dot(force, axis) is the force the body exerts on the
// grains along the axis; with the error e = (target_force - push) / target_force the speed
// along the axis is u = max_speed * (gain * e + integral_gain * integral of e dt), clamped to
// [-max_speed, max_speed] (the integral does not grow while the speed is clamped).
struct ServoControl {
  Vec3 axis{0.0, 0.0, -1.0};   // unit, the direction the body presses in
  double target_force = 0.0;   // N, > 0
  double max_speed = 0.0;      // m/s, > 0, with max_speed * dt <= skin / 2
  double gain = 1.0;           // proportional gain, dimensionless
  double integral_gain = 0.0;  // 1/s
};

// A free body's inertia and constraints. The body's reference must be its centre of mass.
struct FreeBodyProperties {
  double mass = 0.0;  // kg, > 0
  Mat3 inertia{};     // kg m^2, about the centre of mass, in the body frame (symmetric, > 0)
  // Translation only along this unit axis (zero vector: free in all directions).
  Vec3 translation_axis;
  bool fixed_orientation = false;  // no rotation at all
};

// Mass, centre of mass and inertia of a solid of uniform density. `center_offset` is the
// centre of mass minus the shape's anchor (its `center`), in the body frame: a free body's
// reference goes there (for a Cone, height/4 from the base along x). Planes have none (throws
// std::invalid_argument). Triangle meshes get theirs from their closed surface (the mesh
// module) into the same struct.
struct MassProperties {
  double mass = 0.0;   // kg
  Vec3 center_offset;  // m
  Mat3 inertia{};      // kg m^2, about the centre of mass, body frame
};
MassProperties mass_properties(const Shape& shape, double density);
// The free-body properties of a solid of uniform density (no constraints).
inline FreeBodyProperties free_body(const MassProperties& m) {
  FreeBodyProperties f;
  f.mass = m.mass;
  f.inertia = m.inertia;
  return f;
}

// The principal moments of an inertia tensor and the frame of its principal axes: `frame` turns
// the principal axes onto the body frame (I = R diag(moments) R^T with R of `frame`).
struct PrincipalAxes {
  Vec3 moments;
  Quat frame;
};
PrincipalAxes principal_axes(const Mat3& inertia);

struct Motion {
  MotionKind kind = MotionKind::kPrescribed;
  std::vector<MotionSegment> segments;  // prescribed: empty = keep the body's velocities
  MotionTable table;                    // table
  ServoControl servo;                   // servo
  FreeBodyProperties free;              // free
  // State (checkpointed with the body): prescribed, the segment in force and the pivot's
  // position now; table, the row at or before the time; servo, the integral of the error;
  // free, the angular momentum about the centre of mass (world frame) and whether it has been
  // set from the body's initial angular velocity.
  std::uint32_t segment = 0;
  bool segment_started = false;
  Vec3 pivot_now;
  std::uint32_t row = 0;
  double error_integral = 0.0;  // s
  Vec3 angular_momentum;        // kg m^2/s
  bool free_started = false;
};

}  // namespace intrude
