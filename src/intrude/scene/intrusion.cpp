// Two-rod intrusion at constant speed and the work integral.
#include "intrude/scene/intrusion.hpp"

#include <chrono>
#include <cmath>

#include "intrude/scene/measure.hpp"

namespace intrude {

std::array<double, 3> rod_centres(const RunConfig& cfg) {
  const double offset = 0.5 * cfg.intruders.gap + 0.5 * cfg.intruders.width;
  const double yc = 0.5 * cfg.container.size_y;
  return {0.5 * cfg.container.size_x, yc - offset, yc + offset};
}

double add_rods(World& world, const RunConfig& cfg) {
  const IntruderSpec& in = cfg.intruders;
  const auto [xc, y0, y1] = rod_centres(cfg);
  const double half_w = 0.5 * in.width, half_l = 0.5 * in.length;
  // Highest grain that could lie under either rod (centres within one radius of the footprint).
  const double rmax = 0.5 * cfg.particles.largest_diameter();
  const double top = highest_grain_top(world.particles, xc - half_l - rmax, xc + half_l + rmax,
                                       y0 - half_w - rmax, y1 + half_w + rmax);
  const double bottom = top + in.start_clearance;
  const double zc = bottom + half_w;
  for (int r = 0; r < 2; ++r) {
    Body b;
    b.name = r == 0 ? "rod0" : "rod1";
    const Vec3 centre{xc, r == 0 ? y0 : y1, zc};
    if (in.shape == IntruderShape::kSquare)
      b.shape = Prism{centre, {half_l, half_w, half_w}};
    else
      b.shape = Cylinder{centre, half_w, half_l};
    b.material = kIntruderMaterial;
    b.velocity = {0.0, 0.0, -in.speed};
    b.reference = centre;
    world.add_body(b);
  }
  return bottom;
}

IntrusionResult run_intrusion(World& world, const RunConfig& cfg, double surface_height,
                              const SampleFn& on_sample, const ProgressFn& progress) {
  using Clock = std::chrono::steady_clock;
  const auto t_start = Clock::now();
  const StageTimes times0 = world.stage_times();
  IntrusionResult res;
  res.start_bottom_z = add_rods(world, cfg);
  const std::size_t rod0 = world.bodies.size() - 2, rod1 = world.bodies.size() - 1;
  const double speed = cfg.intruders.speed, dt = cfg.run.timestep;
  const double depth0 = surface_height - res.start_bottom_z;  // negative: starts above
  const auto steps = static_cast<std::uint64_t>(std::ceil((cfg.intruders.depth - depth0) / (speed * dt) - 1e-9));
  const double t0 = world.time();

  auto sample = [&](std::uint64_t s) {
    ForceSample fs;
    fs.time = world.time() - t0;
    fs.depth = depth0 + speed * dt * static_cast<double>(s);
    fs.rod = {world.bodies[rod0].force, world.bodies[rod1].force};
    fs.fz_total = fs.rod[0].z + fs.rod[1].z;
    return fs;
  };
  ForceSample prev = sample(0);
  if (on_sample) on_sample(prev);
  auto last_report = Clock::now();
  for (std::uint64_t s = 1; s <= steps; ++s) {
    world.step();
    const ForceSample cur = sample(s);
    // Trapezoid over this step's depth increment, split at the free surface and clipped at
    // z_f (the last step may end up to one step beyond it).
    const double mean_f = 0.5 * (cur.fz_total + prev.fz_total);
    const double below_lo = std::max(prev.depth, 0.0);
    const double below_hi = std::min(cur.depth, cfg.intruders.depth);
    if (below_hi > below_lo) res.work += mean_f * (below_hi - below_lo);
    const double above_hi = std::min(cur.depth, 0.0);
    if (above_hi > prev.depth) res.work_above_surface += mean_f * (above_hi - prev.depth);
    res.peak_force = std::max(res.peak_force, cur.fz_total);
    if (on_sample && (s % static_cast<std::uint64_t>(cfg.run.output_every) == 0 || s == steps))
      on_sample(cur);
    prev = cur;
    if (progress && (s == steps || Clock::now() - last_report > std::chrono::seconds(2))) {
      last_report = Clock::now();
      const double elapsed = std::chrono::duration<double>(last_report - t_start).count();
      progress({"intrude", double(s) / double(steps), world.time(), cur.depth,
                elapsed > 0 ? world.particles.size() * double(s) / elapsed : 0.0, elapsed});
    }
  }
  res.steps = steps;
  res.final_depth = prev.depth;
  res.wall_time = std::chrono::duration<double>(Clock::now() - t_start).count();
  const StageTimes& t1 = world.stage_times();
  res.stage_times = {t1.neighbor - times0.neighbor, t1.pair - times0.pair,
                     t1.boundary - times0.boundary, t1.integrate - times0.integrate};
  return res;
}

}  // namespace intrude
