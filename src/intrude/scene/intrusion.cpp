// Two-rod intrusion at constant speed and the work integral.
#include "intrude/scene/intrusion.hpp"

#include <chrono>
#include <cmath>

#include "intrude/scene/measure.hpp"
#include "intrude/scene/runaway.hpp"

namespace intrude {

std::array<double, 3> rod_centres(const RunConfig& cfg) {
  const double offset = 0.5 * cfg.intruders.gap + 0.5 * cfg.intruders.width;
  const double yc = 0.5 * cfg.container.size_y;
  return {0.5 * cfg.container.size_x, yc - offset, yc + offset};
}

Rods add_rods(World& world, const RunConfig& cfg) {
  const IntruderSpec& in = cfg.intruders;
  const auto [xc, y0, y1] = rod_centres(cfg);
  const double half_w = 0.5 * in.width, half_l = 0.5 * in.length;
  // Highest grain that could lie under either rod (centres within one radius of the footprint).
  const double rmax = 0.5 * cfg.particles.largest_diameter();
  const double top = highest_grain_top(world.particles, xc - half_l - rmax, xc + half_l + rmax,
                                       y0 - half_w - rmax, y1 + half_w + rmax);
  // No grain under the rods (an empty world, e.g. placeholders before a checkpoint is loaded).
  const double bottom = (top > -1e300 ? top : 0.0) + in.start_clearance;
  const double zc = bottom + half_w;
  Rods rods;
  rods.bottom_z = bottom;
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
    rods.body[r] = world.bodies.size();
    world.add_body(b);
  }
  return rods;
}

IntrusionResult run_intrusion(World& world, const RunConfig& cfg, const Rods& rods,
                              double surface_height, const ProgressFn& progress,
                              const IntrusionCheckpointFn& checkpoint,
                              std::uint64_t checkpoint_every, IntrusionResume* resume,
                              const SnapshotFn& snapshot) {
  using Clock = std::chrono::steady_clock;
  const auto t_start = Clock::now();
  const double speed = cfg.intruders.speed, dt = cfg.run.timestep;
  IntrusionState st;
  IntrusionResult res;
  if (resume) {
    st = resume->state;
    res.samples = std::move(resume->samples);
  } else {
    st.times_at_start = world.stage_times();
    st.start_bottom_z = rods.bottom_z;
    st.depth0 = surface_height - st.start_bottom_z;  // negative: starts above the surface
    st.steps = static_cast<std::uint64_t>(
        std::ceil((cfg.intruders.depth - st.depth0) / (speed * dt) - 1e-9));
  }
  const std::size_t rod0 = rods.body[0], rod1 = rods.body[1];
  auto sample = [&](std::uint64_t s) {
    ForceSample fs;
    fs.time = dt * static_cast<double>(s);
    fs.depth = st.depth0 + speed * dt * static_cast<double>(s);
    fs.rod = {world.bodies[rod0].force, world.bodies[rod1].force};
    fs.fz_total = fs.rod[0].z + fs.rod[1].z;
    return fs;
  };
  if (!resume) {
    st.prev = sample(0);
    res.samples.push_back(st.prev);
  }
  auto last_report = Clock::now();
  const auto every = static_cast<std::uint64_t>(cfg.run.output_every);
  const GrainBounds bounds =
      container_bounds(cfg.container, cfg.particles.largest_diameter(), world);
  const std::string advice = checkpoint_advice("intrusion.checkpoint");
  // Per-pair forces are kept only for the steps that end at a snapshot depth.
  const auto ends_at_snapshot = [&](std::uint64_t s) {
    if (!snapshot) return false;
    const double before = st.depth0 + speed * dt * static_cast<double>(s - 1);
    const double after = st.depth0 + speed * dt * static_cast<double>(s);
    for (double zs : cfg.output.snapshot_depths)
      if (before < zs && after >= zs) return true;
    return false;
  };
  while (st.step < st.steps) {
    // The step's second half kick is left for the next step (one pass less, same results)
    // unless something reads the particles after it: a snapshot, a checkpoint, the end.
    const bool snapshot_next = ends_at_snapshot(st.step + 1);
    world.record_pair_forces = snapshot_next;
    const bool checkpoint_next = checkpoint && (st.step + 1) % checkpoint_every == 0;
    world.step(snapshot_next || checkpoint_next || st.step + 1 == st.steps);
    ++st.step;
    const ForceSample cur = sample(st.step);
    // Trapezoid over this step's depth increment, split at the free surface and clipped at
    // z_f (the last step may end up to one step beyond it).
    const double mean_f = 0.5 * (cur.fz_total + st.prev.fz_total);
    const double below_lo = std::max(st.prev.depth, 0.0);
    const double below_hi = std::min(cur.depth, cfg.intruders.depth);
    if (below_hi > below_lo) st.work += mean_f * (below_hi - below_lo);
    const double above_hi = std::min(cur.depth, 0.0);
    if (above_hi > st.prev.depth) st.work_above_surface += mean_f * (above_hi - st.prev.depth);
    st.peak_force = std::max(st.peak_force, cur.fz_total);
    const bool row = st.step % every == 0 || st.step == st.steps;
    const bool checkpoint_now = checkpoint && st.step % checkpoint_every == 0 && st.step < st.steps;
    // Every checkpoint_every steps (before a checkpoint: none holds a state that fails it), at
    // the end, and at once when the rods' force is not finite.
    if (st.step % checkpoint_every == 0 || st.step == st.steps || !std::isfinite(cur.fz_total))
      check_runaway(world, bounds, "the intrusion", cur.time, st.step, advice);
    if (row) res.samples.push_back(cur);
    // Snapshots at the first step reaching each requested depth (stateless: resumes cleanly).
    if (snapshot)
      for (double zs : cfg.output.snapshot_depths)
        if (st.prev.depth < zs && cur.depth >= zs) snapshot(world, cur.depth);
    st.prev = cur;
    if (checkpoint_now) {
      IntrusionState now = st;
      now.wall_time_before += std::chrono::duration<double>(Clock::now() - t_start).count();
      checkpoint(world, now, res.samples);
    }
    if (progress && (st.step == st.steps || Clock::now() - last_report > std::chrono::seconds(2))) {
      last_report = Clock::now();
      const double elapsed = std::chrono::duration<double>(last_report - t_start).count();
      const double done_here = resume ? double(st.step - resume->state.step) : double(st.step);
      progress({"intrude", double(st.step) / double(st.steps), world.time(), cur.depth,
                elapsed > 0 ? world.particles.size() * done_here / elapsed : 0.0, elapsed});
    }
  }
  world.record_pair_forces = true;
  res.work = st.work;
  res.work_above_surface = st.work_above_surface;
  res.peak_force = st.peak_force;
  res.start_bottom_z = st.start_bottom_z;
  res.steps = st.steps;
  res.final_depth = st.prev.depth;
  res.wall_time =
      st.wall_time_before + std::chrono::duration<double>(Clock::now() - t_start).count();
  const StageTimes& t1 = world.stage_times();
  const StageTimes& t0 = st.times_at_start;
  res.stage_times = {t1.neighbor - t0.neighbor, t1.pair - t0.pair, t1.boundary - t0.boundary,
                     t1.integrate - t0.integrate};
  return res;
}

}  // namespace intrude
