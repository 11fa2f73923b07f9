// RFT along a trajectory (predict.hpp).
#include "intrude/rft/predict.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "intrude/core/constants.hpp"
#include "intrude/scene/bed.hpp"
#include "intrude/scene/intrusion.hpp"

namespace intrude::rft {

Medium medium_of(const RunConfig& cfg, double surface_height, double body_friction) {
  const RftSpec& r = cfg.rft;
  Medium m;
  m.model = r.model == RftModel::kAgarwal2023 ? Model::kAgarwal2023 : Model::kLi2013;
  m.surface_height = surface_height;
  m.surface_friction = r.surface_friction > 0.0 ? r.surface_friction : body_friction;
  if (m.model == Model::kLi2013) {
    m.scale = r.zeta;
  } else if (r.zeta > 0.0) {
    // The same measured number as for 2D RFT: xi_n such that a horizontal plate pushed
    // straight down feels zeta |z|.
    m.scale = r.zeta / agarwal2023_generic({0.0, 0.0, -1.0}, {0.0, 0.0, -1.0}).z;
  } else {
    m.scale = agarwal2023_xi_n(r.internal_friction, r.critical_density, kGravity);
  }
  return m;
}

RftBodies rft_bodies(const RunConfig& cfg, double surface_height) {
  RftBodies rb;
  if (!cfg.bodies.empty()) {
    for (std::size_t k = 0; k < cfg.bodies.size(); ++k) {
      const BodySpec& spec = cfg.bodies[k];
      if (spec.motion == BodyMotion::kServo || spec.motion == BodyMotion::kFree)
        throw std::invalid_argument(fmt::format(
            "config error: intruders[{}].motion = \"{}\": RFT follows prescribed and table "
            "motions only (a servo or free body moves by the force of the grains; run it with "
            "`intrude run`)",
            k, spec.motion == BodyMotion::kServo ? "servo" : "free"));
      Body b = make_body(spec, static_cast<std::uint32_t>(k), 0.0);
      lift_body(b, surface_height + spec.position[2] - lowest_point(b), 0.0);
      rb.bodies.push_back(std::move(b));
      rb.depth_limit.push_back(spec.depth);
      rb.friction.push_back(spec.material.friction);
    }
    return rb;
  }
  // The paper's rods, made as `intrude run` makes them over an empty container (bottoms
  // start_clearance above z = 0), then lifted onto the surface.
  World w = make_container(cfg);
  w.setup();
  const Rods rods = add_rods(w, cfg);
  for (std::size_t r : rods.body) {
    Body b = w.bodies[r];
    lift_body(b, surface_height, 0.0);
    rb.bodies.push_back(std::move(b));
    rb.depth_limit.push_back(cfg.intruders.depth);
    rb.friction.push_back(cfg.intruders.material.friction);
  }
  return rb;
}

Prediction predict(const RunConfig& cfg, RftBodies& rb, double surface_height) {
  using Clock = std::chrono::steady_clock;
  const auto t_start = Clock::now();
  const double dt =
      cfg.rft.timestep > 0.0 ? cfg.rft.timestep : cfg.run.timestep * cfg.run.output_every;
  const double max_edge =
      cfg.rft.element_size > 0.0 ? cfg.rft.element_size : 0.5 * cfg.particles.mean_diameter();
  const std::size_t nb = rb.bodies.size();
  std::vector<Medium> media;
  for (std::size_t k = 0; k < nb; ++k)
    media.push_back(medium_of(cfg, surface_height, rb.friction[k]));

  Prediction res;
  res.bodies.resize(nb);
  std::vector<BodySample> prev(nb);
  double time = 0.0;
  RftScratch scratch;  // reused by every evaluation: no allocation once it has grown
  const auto sample = [&](std::size_t k, double work) {
    const Body& b = rb.bodies[k];
    std::size_t count = 0;
    const Wrench w = body_wrench(media[k], b, max_edge, cfg.rft.sides, &count, &scratch);
    res.elements = std::max(res.elements, count);
    return body_sample(b, time, surface_height, w.force, w.torque, work);
  };
  for (std::size_t k = 0; k < nb; ++k) {
    res.bodies[k].name = rb.bodies[k].name;
    prev[k] = sample(k, 0.0);
    res.bodies[k].samples.push_back(prev[k]);
    res.bodies[k].max_depth = prev[k].depth;
  }
  const std::uint64_t max_steps = steps_for(cfg.run.duration, dt);
  std::uint64_t step = 0;
  bool done = false;
  while (!done && step < max_steps) {
    for (std::size_t k = 0; k < nb; ++k) rb.bodies[k].advance(dt, time);
    time += dt;
    ++step;
    for (std::size_t k = 0; k < nb; ++k) {
      BodySample cur = sample(k, 0.0);
      BodyRecord& rec = res.bodies[k];
      record_step(rec, prev[k], cur, dt);
      if (rb.depth_limit[k] > 0.0 && cur.depth >= rb.depth_limit[k]) {
        done = true;
        res.stopped_by = "depth of " + rec.name;
      }
      rec.samples.push_back(cur);
      prev[k] = cur;
    }
  }
  if (res.stopped_by.empty()) res.stopped_by = "duration";
  res.steps = step;
  res.duration = time;
  res.wall_time = std::chrono::duration<double>(Clock::now() - t_start).count();
  return res;
}

}  // namespace intrude::rft
