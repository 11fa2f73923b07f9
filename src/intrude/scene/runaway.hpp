// Runaway states: a cheap check, made by the runs every so many steps, that every grain is
// finite and inside its container, and that the bodies' state is finite; a run that fails it
// stops with a RunawayError naming the time, the step and the first grain (by id) or body.
#pragma once

#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>

#include "intrude/scene/specs.hpp"
#include "intrude/sim/world.hpp"

namespace intrude {

struct RunawayError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Where grain centres may be: [lo, hi] along each axis (infinite bounds: no limit).
struct GrainBounds {
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  Vec3 lo{-kInf, -kInf, -kInf};
  Vec3 hi{kInf, kInf, kInf};
};

// The bounds of grains in a walled container of `box` (no lid): within `margin` (e.g. the
// largest diameter) of its walls and floor; along periodic axes of `world`, none.
GrainBounds container_bounds(const ContainerSpec& box, double margin, const World& world);

// "grain ID at (x, y, z) m moving at (vx, vy, vz) m/s": when a grain's position is not finite
// or outside `bounds`, the grain of smallest id whose position or velocity is so; "" if every
// position is well. One pass over the positions when all is well (a velocity that is not
// finite makes the position so at the next drift).
std::string runaway_grain(const Particles& p, const GrainBounds& bounds = {});
// "body NAME at (x, y, z) m ...": the first body whose position, velocity, angular velocity,
// force or torque is not finite; "" if none.
std::string runaway_body(const World& w);

// Throws a RunawayError: "RUN ran away at t = T s (step S): WHAT; ADVICE".
[[noreturn]] void fail_runaway(std::string_view run, double time, std::uint64_t step,
                               const std::string& what, std::string_view advice);

// Checks the grains (within `bounds`) and the bodies of `w`; throws as fail_runaway.
void check_runaway(const World& w, const GrainBounds& bounds, std::string_view run, double time,
                   std::uint64_t step, std::string_view advice);

// The advice of runs that keep checkpoints: the last one is kept, and a rerun of the same config
// resumes from it.
std::string checkpoint_advice(std::string_view checkpoint_name);

}  // namespace intrude
