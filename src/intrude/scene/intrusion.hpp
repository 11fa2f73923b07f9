// Intrusion (Pravin et al. 2021 Sec. II.A): two parallel rods, a gap s apart (edge to edge along
// y), centred in the container, start just above the highest grain beneath them and are pushed
// down at U0 to z_f below the free surface; the grains' force on each rod is recorded and the
// work W = integral of F_z over depth from the free surface to z_f is accumulated every step.
#pragma once

#include <array>
#include <functional>
#include <vector>

#include "intrude/scene/bed.hpp"

namespace intrude {

struct ForceSample {
  double time;              // s since the start of the intrusion
  double depth;             // m below the free surface (positive down) of the rods' bottom
  double fz_total;          // N, grains on both rods, z up
  std::array<Vec3, 2> rod;  // N, grains on each rod
};

// Where an intrusion stands, for checkpoints (plain data: written and read as bytes).
struct IntrusionState {
  std::uint64_t step = 0;       // steps done of the intrusion
  std::uint64_t steps = 0;      // total steps to z_f
  double depth0 = 0.0;          // m, depth at step 0
  double start_bottom_z = 0.0;  // m
  double work = 0.0, work_above_surface = 0.0, peak_force = 0.0;
  double wall_time_before = 0.0;  // s spent before this process
  ForceSample prev{};             // the sample of the last step
  StageTimes times_at_start{};    // the world's stage times when the intrusion began
};
// The two rods of an intrusion: their indices in world.bodies and the height of their bottom
// when they were placed.
struct Rods {
  std::array<std::size_t, 2> body{};
  double bottom_z = 0.0;  // m
};

// An intrusion continued from a checkpoint: where it stood and the samples recorded so far.
struct IntrusionResume {
  IntrusionState state;
  std::vector<ForceSample> samples;
};

// Called after the step at which the rods reach each depth of `snapshot_depths`.
using SnapshotFn = std::function<void(const World&, double depth)>;
// Called every `checkpoint_every` steps (the caller decides how often to write one).
using IntrusionCheckpointFn =
    std::function<void(const World&, const IntrusionState&, const std::vector<ForceSample>&)>;

struct IntrusionResult {
  double work = 0.0;                // J, depth 0 .. z_f
  double work_above_surface = 0.0;  // J, while the rods' bottom is above the free surface
  double start_bottom_z = 0.0;      // m, the rods' bottom at the start
  double final_depth = 0.0;         // m
  double peak_force = 0.0;          // N, largest fz_total
  std::uint64_t steps = 0;
  double wall_time = 0.0;            // s
  StageTimes stage_times;            // of the intrusion alone
  std::vector<ForceSample> samples;  // step 0, every run.output_every steps, and the last step
};

// Adds the two rods to a settled-bed world (as the last two bodies). To resume an intrusion,
// add them to a fresh container and then World::load the checkpoint: the placeholders are
// overwritten with the rods as they were.
Rods add_rods(World& world, const RunConfig& cfg);

// Rod centre positions (x, y) for a config: {x, y0, y1}.
std::array<double, 3> rod_centres(const RunConfig& cfg);

// Pushes `rods` (placed by add_rods) into the settled bed of `world`. With `resume`, `world`
// holds rods and state loaded from a checkpoint, and the run continues bit for bit (the
// resumed samples are moved into the result).
IntrusionResult run_intrusion(World& world, const RunConfig& cfg, const Rods& rods,
                              double surface_height, const ProgressFn& progress,
                              const IntrusionCheckpointFn& checkpoint = {},
                              std::uint64_t checkpoint_every = 2000,
                              IntrusionResume* resume = nullptr, const SnapshotFn& snapshot = {});

}  // namespace intrude
