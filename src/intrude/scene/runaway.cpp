// Runaway checks of the runs (runaway.hpp).
#include "intrude/scene/runaway.hpp"

#include <fmt/format.h>

#include <cmath>

namespace intrude {

namespace {

bool finite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

bool inside(const Vec3& x, const GrainBounds& b) {
  return x.x >= b.lo.x && x.x <= b.hi.x && x.y >= b.lo.y && x.y <= b.hi.y && x.z >= b.lo.z &&
         x.z <= b.hi.z;
}

std::string vec(const Vec3& v) { return fmt::format("({:.6g}, {:.6g}, {:.6g})", v.x, v.y, v.z); }

}  // namespace

GrainBounds container_bounds(const ContainerSpec& box, double margin, const World& world) {
  GrainBounds b;
  b.lo = {-margin, -margin, -margin};
  b.hi = {box.size_x + margin, box.size_y + margin, GrainBounds::kInf};
  if (world.settings.period.x > 0.0) b.lo.x = -GrainBounds::kInf, b.hi.x = GrainBounds::kInf;
  if (world.settings.period.y > 0.0) b.lo.y = -GrainBounds::kInf, b.hi.y = GrainBounds::kInf;
  return b;
}

std::string runaway_grain(const Particles& p, const GrainBounds& bounds) {
  // Positions alone (a velocity that is not finite makes the position so at the next drift);
  // the comparisons are false for NaN, so a NaN coordinate is outside any bounds. Without
  // branches: the pass costs a few instructions per grain.
  bool bad = false;
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& x = p.position[i];
    bad |= !((x.x >= bounds.lo.x) & (x.x <= bounds.hi.x) & (x.y >= bounds.lo.y) &
             (x.y <= bounds.hi.y) & (x.z >= bounds.lo.z) & (x.z <= bounds.hi.z));
  }
  if (!bad) return "";
  std::size_t first = n;
  for (std::size_t i = 0; i < n; ++i)
    if ((!inside(p.position[i], bounds) || !finite(p.velocity[i])) &&
        (first == n || p.id[i] < p.id[first]))
      first = i;
  const Vec3& x = p.position[first];
  const bool out = finite(x) && !inside(x, bounds);
  return fmt::format("grain {} at {} m moving at {} m/s{}", p.id[first], vec(x),
                     vec(p.velocity[first]), out ? " (outside the container)" : "");
}

std::string runaway_body(const World& w) {
  for (const Body& b : w.bodies)
    if (!finite(b.reference) || !finite(b.velocity) || !finite(b.angular_velocity) ||
        !finite(b.force) || !finite(b.torque))
      return fmt::format("body {} at {} m moving at {} m/s, force {} N, torque {} N m", b.name,
                         vec(b.reference), vec(b.velocity), vec(b.force), vec(b.torque));
  return "";
}

void fail_runaway(std::string_view run, double time, std::uint64_t step, const std::string& what,
                  std::string_view advice) {
  throw RunawayError(
      fmt::format("{} ran away at t = {:.9g} s (step {}): {}; {}", run, time, step, what, advice));
}

void check_runaway(const World& w, const GrainBounds& bounds, std::string_view run, double time,
                   std::uint64_t step, std::string_view advice) {
  std::string what = runaway_grain(w.particles, bounds);
  if (what.empty()) what = runaway_body(w);
  if (!what.empty()) fail_runaway(run, time, step, what, advice);
}

std::string checkpoint_advice(std::string_view checkpoint_name) {
  return fmt::format(
      "the last checkpoint ({} in the output directory, if one was written) is kept, and a rerun "
      "of the same config resumes from it and runs away again: lower run.timestep or check the "
      "inputs (a changed config does not resume it), or delete the checkpoint",
      checkpoint_name);
}

}  // namespace intrude
