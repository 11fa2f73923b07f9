// RFT predictions along a trajectory: the bodies of a run config follow their prescribed or
// tabulated motion (no grains), and at every step each gets the force and torque RFT gives at
// its pose, with its work W = -integral of (F.v + T.w) dt, in the records a DEM run of bodies
// writes (bodies/NAME.csv), so that both can be drawn on one figure.
#pragma once

#include <string>
#include <vector>

#include "intrude/rft/rft.hpp"
#include "intrude/scene/bodies.hpp"
#include "intrude/scene/specs.hpp"

namespace intrude::rft {

// The medium of cfg.rft for a body with friction `body_friction` with the grains (used by
// 3D-RFT when rft.surface_friction is 0), over a free surface at surface_height.
Medium medium_of(const RunConfig& cfg, double surface_height, double body_friction);

// The bodies of the config placed over a flat free surface at surface_height: `[[intruders]]`
// with their lowest point position[2] above it, or the paper's two rods start_clearance above
// it; each with the depth that ends the run (0: none) and its friction with the grains.
// Throws ConfigError-style std::invalid_argument for motions RFT cannot follow (servo, free).
struct RftBodies {
  std::vector<Body> bodies;
  std::vector<double> depth_limit;
  std::vector<double> friction;
};
RftBodies rft_bodies(const RunConfig& cfg, double surface_height);

struct Prediction {
  std::vector<BodyRecord> bodies;
  std::uint64_t steps = 0;
  double duration = 0.0;  // s of motion
  std::string stopped_by;
  std::size_t elements = 0;  // largest number of submerged leading-or-not elements of a step
  double wall_time = 0.0;    // s
};

// Moves the bodies step by step (rft.timestep) until one reaches its depth limit or
// run.duration has passed, recording every step.
Prediction predict(const RunConfig& cfg, RftBodies& rb, double surface_height);

}  // namespace intrude::rft
