// Plain descriptions of what `intrude run` simulates: particles, container, walls, intruders,
// bed preparation and run control. Defaults reproduce Pravin et al. 2021 (Table I, Sec. II.A).
// The config keys that fill these (type, unit, allowed values, help) are declared in
// io/config_schema.cpp; scene/ turns them into a World.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "intrude/core/constants.hpp"

namespace intrude {

struct ParticleSpec {
  double diameter = 2e-3;       // m (monodisperse)
  double diameter_min = 0.0;    // m; with diameter_max: uniform distribution of diameters
  double diameter_max = 0.0;    // m
  double density = 1100.0;      // kg/m^3
  double youngs_modulus = 5e6;  // Pa
  double poisson_ratio = 0.3;
  double restitution = 0.2;  // particle-particle
  double friction = 0.5;     // particle-particle

  bool polydisperse() const { return diameter_max > 0.0; }
  // The d of every "_over_d" key and of gap_over_d: the mean of the diameter distribution.
  double mean_diameter() const {
    return polydisperse() ? 0.5 * (diameter_min + diameter_max) : diameter;
  }
  double smallest_diameter() const { return polydisperse() ? diameter_min : diameter; }
  double largest_diameter() const { return polydisperse() ? diameter_max : diameter; }
  double mean_volume() const;  // m^3, of the diameter distribution
  bool operator==(const ParticleSpec&) const = default;
};

struct ContainerSpec {
  double size_x = 0.25;       // m
  double size_y = 0.25;       // m
  double fill_height = 0.10;  // m
  bool operator==(const ContainerSpec&) const = default;
};

struct SurfaceMaterialSpec {  // walls or intruders (bodies of infinite mass and radius)
  double youngs_modulus = 5e6;
  double poisson_ratio = 0.3;
  double restitution = 0.2;  // with particles
  double friction = 0.5;     // with particles
  bool operator==(const SurfaceMaterialSpec&) const = default;
};

enum class IntruderShape { kSquare, kCylinder };

struct IntruderSpec {
  IntruderShape shape = IntruderShape::kSquare;
  double width = 5e-3;              // m, side of the square or diameter of the cylinder
  double length = 0.05;             // m, along x
  double gap = 6e-3;                // m, edge to edge along y (resolved from gap_over_d)
  double gap_over_d = 3.0;          // the gap in mean particle diameters (resolved from gap)
  double speed = 1.0;               // m/s, downwards
  double depth = 0.08;              // m below the free surface
  double start_clearance = 0.5e-3;  // m between the highest grain under the rods and their bottom
  SurfaceMaterialSpec material;
  bool operator==(const IntruderSpec&) const = default;
};

// How the grains get into the container: inserted at random in a loose column and poured, or
// deposited one by one into stable positions (scene/deposit.hpp) and then settled.
enum class BedMethod { kPour, kDeposit };

struct BedSpec {
  std::uint64_t seed = 1;
  BedMethod method = BedMethod::kPour;
  double packing_fraction = 0.0;             // target; 0 = plain pour with the particles' friction
  double pour_packing_fraction = 0.60;       // expected for a plain pour: sets the particle count
  std::uint64_t particle_count = 0;          // 0: from fill height and the packing fraction above
  double insertion_packing_fraction = 0.30;  // of the random loose packing grains fall from
  // 0: grains fall from the insertion column. Otherwise the column is first compacted
  // geometrically to this packing fraction (no overlaps), so that grains fall a short way.
  double compact_packing_fraction = 0.0;
  // Tiles per side: the bed is poured as one periodic patch of size_x / replicate_x by
  // size_y / replicate_y (the same fill height), copied over the container (as LAMMPS
  // `replicate`), cut at the walls and settled there. 1 x 1: the whole container is poured.
  int replicate_x = 1, replicate_y = 1;
  double replicate_settle_time = 0.01;  // s the copies settle at least in the container
  double settle_energy_ratio = 1e-4;    // settled when mean KE per grain < this * m g d
  double settle_check_interval = 2e-3;  // s of simulated time between checks
  double max_settle_time = 5.0;         // s; beyond it preparation fails
  double densify_friction = 0.10;       // friction while densifying; unset: from the target
  // Tapping after a plain pour: `taps` times, every grain is given the same upward velocity
  // tap_velocity at once (the container jerked down by that speed), and the bed flies, lands and
  // settles again with the real friction before the next tap. 0: no taps.
  int taps = 0;
  double tap_velocity = 0.3;        // m/s
  double wall_margin_over_d = 3.0;  // packing fraction measured this far from walls/surface
  bool cache = true;
  std::string cache_dir;  // "" = $XDG_CACHE_HOME/intrude/beds or ~/.cache/...
  bool operator==(const BedSpec&) const = default;
};

struct RunSpec {
  double timestep = kPaperTimestep;    // s
  int threads = 0;                     // 0 = all cores
  int output_every = 10;               // steps between force.csv rows
  double skin_over_d = 0.25;           // Verlet skin in smallest diameters
  double max_timestep_fraction = 0.2;  // of the Rayleigh time
  double checkpoint_interval = 300.0;  // s of wall time between checkpoints (0: none)
  double duration = 0.0;      // s of simulated time of a run of [[intruders]] (0: until a depth)
  bool allow_large = false;   // run past the limits of estimate_run (io/config_schema.hpp)
  bool adapt_threads = true;  // fewer threads when that runs faster (sim/thread_governor.hpp)
  bool operator==(const RunSpec&) const = default;
};

struct OutputSpec {
  bool snapshots = true;
  // Depths (m below the free surface) of the intrusion snapshots: the paper's Figs. 1, 5-9, 14.
  std::vector<double> snapshot_depths{0.003, 0.01, 0.0105, 0.02, 0.04, 0.05, 0.08};
  bool operator==(const OutputSpec&) const = default;
};

// One intruder of a `[[intruders]]` config: a shape or a mesh, its placement, its own material
// with the grains and its motion (src/intrude/io/body_spec.cpp reads it; scene/bodies.hpp
// places and runs it).
enum class BodyShape { kBox, kCylinder, kSphere, kCone, kPlate, kMesh };

struct SegmentSpec {
  double duration = 0.0;  // s (0 in the last segment: for ever)
  std::array<double, 3> velocity{};
  std::array<double, 3> angular_velocity{};  // rad/s
  bool has_pivot = false;
  std::array<double, 3> pivot{};  // m, world, at the segment's start
  bool operator==(const SegmentSpec&) const = default;
};

enum class BodyMotion { kPrescribed, kTable, kServo, kFree };

struct BodySpec {
  std::string name;
  BodyShape shape = BodyShape::kBox;
  std::array<double, 3> size{0.05, 0.005, 0.005};  // box: full edges along x, y, z; plate: x, y
  double thickness = 1e-3;                         // plate, m (its normal is local z)
  double radius = 2.5e-3;                          // cylinder, sphere, cone, m
  double length = 0.05;                            // cylinder, m
  double height = 0.01;                            // cone, from base to tip, m
  std::array<double, 3> axis{1.0, 0.0, 0.0};       // cylinder and cone axis (cone: base to tip)
  std::string mesh;                                // mesh file (STL, OBJ)
  double scale = 1.0;                              // mesh
  // Orientation as axis and angle (degrees), applied after the axis above.
  std::array<double, 4> orientation{0.0, 0.0, 1.0, 0.0};
  // x, y of the reference point (m), and the height of the body's lowest point above the free
  // surface of the settled bed (m); x and y default to the container's centre.
  std::array<double, 3> position{0.125, 0.125, 0.5e-3};
  std::array<double, 3> velocity{};
  std::array<double, 3> angular_velocity{};  // rad/s
  std::vector<SegmentSpec> segments;         // replace velocity/angular_velocity when given
  BodyMotion motion = BodyMotion::kPrescribed;
  std::string table;  // table motion: CSV of t, x, y, z [, rx, ry, rz | qw, qx, qy, qz]
  // Servo: pressed along servo_axis towards servo_force (N), speed capped at servo_max_speed.
  std::array<double, 3> servo_axis{0.0, 0.0, -1.0};
  double servo_force = 0.0, servo_max_speed = 0.0, servo_gain = 1.0, servo_integral_gain = 0.0;
  // Free: density (kg/m^3) or mass (kg) of a uniform solid; inertia [Ixx, Iyy, Izz, Ixy, Ixz,
  // Iyz] about the centre of mass in the body frame (all 0: from the shape); constraints.
  double density = 0.0, mass = 0.0;
  std::array<double, 6> inertia{};
  std::array<double, 3> translation_axis{};  // 0: free; else translation along it only
  bool fixed_orientation = false;
  double depth = 0.0;  // m below the free surface of its lowest point that ends the run (0: none)
  SurfaceMaterialSpec material;
  bool operator==(const BodySpec&) const = default;
};

// `[rft]`: resistive force theory predictions of the same bodies (`intrude rft`, docs/rft.md);
// not used by `intrude run`.
enum class RftModel { kLi2013, kAgarwal2023 };

struct RftSpec {
  RftModel model = RftModel::kLi2013;
  double zeta = 0.0;               // N/m^3, alpha_z of a horizontal plate pushed down, per depth
  double internal_friction = 0.0;  // agarwal2023 without zeta: mu_int of the medium
  double critical_density = 0.0;   // agarwal2023 without zeta: rho_c, kg/m^3
  double surface_friction = 0.0;   // agarwal2023 cap; 0: each body's friction with the grains
  double surface_height = 0.0;     // m; 0: the cached bed's, else container.fill_height
  double element_size = 0.0;       // m, longest element edge; 0: half a mean diameter
  int sides = 64;                  // facets of curved primitives around their axis
  double timestep = 0.0;           // s; 0: run.timestep x run.output_every
  bool operator==(const RftSpec&) const = default;
};

struct RunConfig {
  ParticleSpec particles;
  ContainerSpec container;
  SurfaceMaterialSpec walls;
  IntruderSpec intruders;
  // `[[intruders]]`: any number of bodies of any shape and motion; when given, they replace the
  // paper's two rods of `[intruders]`.
  std::vector<BodySpec> bodies;
  BedSpec bed;
  RunSpec run;
  OutputSpec output;
  RftSpec rft;
  bool operator==(const RunConfig&) const = default;
};

// Rayleigh time of the smallest particle, T_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766).
double rayleigh_time(const ParticleSpec& p);

}  // namespace intrude
