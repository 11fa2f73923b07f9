// The keys of `intrude run` configs and the rules between them (see config_schema.hpp). A new
// key is one entry in kKeys (plus its field in scene/specs.hpp); then regenerate docs/config.md
// with `cmake --build build --target config-doc`.
#include "intrude/io/config_schema.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>

#include "intrude/io/body_spec.hpp"
#include "intrude/io/config.hpp"
#include "intrude/io/toml_reader.hpp"
#include "intrude/scene/bed.hpp"

namespace intrude {

namespace {

using nlohmann::json;

constexpr Interval kRestitution{.lo = 0.0, .hi = 1.0, .hi_open = false};
constexpr Interval kPoisson{.lo = -1.0, .hi = 0.5};
constexpr Interval kPackingFraction{.lo = 0.3, .hi = 0.66, .lo_open = false, .hi_open = false};

constexpr std::string_view kShapes[] = {"square", "cylinder"};        // IntruderShape
constexpr std::string_view kBedMethods[] = {"pour", "deposit"};       // BedMethod
constexpr std::string_view kRftModels[] = {"li2013", "agarwal2023"};  // RftModel

bool monodisperse(const RunConfig& c) { return !c.particles.polydisperse(); }
bool polydisperse(const RunConfig& c) { return c.particles.polydisperse(); }
bool compacted(const RunConfig& c) { return c.bed.compact_packing_fraction > 0.0; }
bool deposited(const RunConfig& c) { return c.bed.method == BedMethod::kDeposit; }
bool replicated(const RunConfig& c) { return c.bed.replicate_x * c.bed.replicate_y > 1; }
bool tapped(const RunConfig& c) { return c.bed.taps > 0; }

constexpr FieldAccess kSnapshotDepths{
    .get = field<&RunConfig::output, &OutputSpec::snapshot_depths>().get,
    .set = [](RunConfig& c, const json& v) {
      c.output.snapshot_depths = v.get<std::vector<double>>();
      std::sort(c.output.snapshot_depths.begin(), c.output.snapshot_depths.end());
    }};

const KeyDef kKeys[] = {
    // [particles]
    {.key = "particles.diameter",
     .type = KeyType::kNumber,
     .unit = "m",
     .allowed = kPositive,
     .help = "diameter of every grain, monodisperse",
     .flags = kBedKey,
     .access = field<&RunConfig::particles, &ParticleSpec::diameter>(),
     .written = monodisperse,
     .alternatives = {"particles.diameter_min", "particles.diameter_max"}},
    {.key = "particles.diameter_min",
     .type = KeyType::kNumber,
     .unit = "m",
     .allowed = kPositive,
     .help = "with diameter_max: diameters uniformly distributed in [diameter_min, diameter_max]",
     .flags = kBedKey,
     .access = field<&RunConfig::particles, &ParticleSpec::diameter_min>(),
     .written = polydisperse,
     .default_text = "unset",
     .alternatives = {"particles.diameter"}},
    {.key = "particles.diameter_max",
     .type = KeyType::kNumber,
     .unit = "m",
     .allowed = kPositive,
     .help = "largest diameter of the uniform distribution (with diameter_min)",
     .flags = kBedKey,
     .access = field<&RunConfig::particles, &ParticleSpec::diameter_max>(),
     .written = polydisperse,
     .default_text = "unset",
     .alternatives = {"particles.diameter"}},
    {.key = "particles.density",
     .type = KeyType::kNumber,
     .unit = "kg/m^3",
     .allowed = kPositive,
     .help = "density of the grains",
     .flags = kBedKey,
     .access = field<&RunConfig::particles, &ParticleSpec::density>()},
    {.key = "particles.youngs_modulus",
     .type = KeyType::kNumber,
     .unit = "Pa",
     .allowed = kPositive,
     .help = "Young's modulus of the grains",
     .flags = kBedKey,
     .access = field<&RunConfig::particles, &ParticleSpec::youngs_modulus>()},
    {.key = "particles.poisson_ratio",
     .type = KeyType::kNumber,
     .unit = "",
     .allowed = kPoisson,
     .help = "Poisson's ratio of the grains",
     .flags = kBedKey,
     .access = field<&RunConfig::particles, &ParticleSpec::poisson_ratio>()},
    {.key = "particles.restitution",
     .type = KeyType::kNumber,
     .unit = "",
     .allowed = kRestitution,
     .help = "coefficient of restitution between grains",
     .flags = kBedKey,
     .access = field<&RunConfig::particles, &ParticleSpec::restitution>()},
    {.key = "particles.friction",
     .type = KeyType::kNumber,
     .unit = "",
     .allowed = kNonNegative,
     .help = "sliding friction coefficient between grains",
     .flags = kBedKey,
     .access = field<&RunConfig::particles, &ParticleSpec::friction>()},

    // [container]
    {.key = "container.size",
     .type = KeyType::kNumberPair,
     .unit = "m",
     .allowed = kPositive,
     .help = "inner size [x, y] of the box",
     .flags = kBedKey,
     .access = pair_field<&RunConfig::container, &ContainerSpec::size_x, &ContainerSpec::size_y>()},
    {.key = "container.fill_height",
     .type = KeyType::kNumber,
     .unit = "m",
     .allowed = kPositive,
     .help = "height the grains fill (sets the particle count, bed.particle_count)",
     .flags = kBedKey,
     .access = field<&RunConfig::container, &ContainerSpec::fill_height>()},

    // [walls]
    {.key = "walls.youngs_modulus",
     .type = KeyType::kNumber,
     .unit = "Pa",
     .allowed = kPositive,
     .help = "Young's modulus of the floor and side walls",
     .flags = kBedKey,
     .access = field<&RunConfig::walls, &SurfaceMaterialSpec::youngs_modulus>(),
     .same_as = "particles.youngs_modulus"},
    {.key = "walls.poisson_ratio",
     .type = KeyType::kNumber,
     .unit = "",
     .allowed = kPoisson,
     .help = "Poisson's ratio of the floor and side walls",
     .flags = kBedKey,
     .access = field<&RunConfig::walls, &SurfaceMaterialSpec::poisson_ratio>(),
     .same_as = "particles.poisson_ratio"},
    {.key = "walls.restitution",
     .type = KeyType::kNumber,
     .unit = "",
     .allowed = kRestitution,
     .help = "coefficient of restitution of grains on the floor and side walls",
     .flags = kBedKey,
     .access = field<&RunConfig::walls, &SurfaceMaterialSpec::restitution>(),
     .same_as = "particles.restitution"},
    {.key = "walls.friction",
     .type = KeyType::kNumber,
     .unit = "",
     .allowed = kNonNegative,
     .help = "sliding friction coefficient of grains on the floor and side walls",
     .flags = kBedKey,
     .access = field<&RunConfig::walls, &SurfaceMaterialSpec::friction>(),
     .same_as = "particles.friction"},

    // [intruders]
    {.key = "intruders.shape",
     .type = KeyType::kChoice,
     .unit = "",
     .choices = kShapes,
     .help = "cross-section of the two rods",
     .access = field<&RunConfig::intruders, &IntruderSpec::shape>()},
    {.key = "intruders.width",
     .type = KeyType::kNumber,
     .unit = "m",
     .allowed = kPositive,
     .help = "side of the square or diameter of the cylinder",
     .access = field<&RunConfig::intruders, &IntruderSpec::width>()},
    {.key = "intruders.length",
     .type = KeyType::kNumber,
     .unit = "m",
     .allowed = kPositive,
     .help = "length of the rods along x",
     .access = field<&RunConfig::intruders, &IntruderSpec::length>()},
    {.key = "intruders.gap",
     .type = KeyType::kNumber,
     .unit = "m",
     .allowed = kNonNegative,
     .help = "edge-to-edge distance of the rods along y",
     .access = field<&RunConfig::intruders, &IntruderSpec::gap>(),
     .derive =
         [](RunConfig& c, const GivenKeys&) {
           c.intruders.gap = c.intruders.gap_over_d * c.particles.mean_diameter();
         },
     .default_text = "intruders.gap_over_d × d",
     .alternatives = {"intruders.gap_over_d"}},
    {.key = "intruders.gap_over_d",
     .type = KeyType::kNumber,
     .unit = "d",
     .allowed = kNonNegative,
     .help = "the gap in mean particle diameters",
     .flags = kRedundant,
     .access = field<&RunConfig::intruders, &IntruderSpec::gap_over_d>(),
     .derive =
         [](RunConfig& c, const GivenKeys& given) {
           if (given("intruders.gap"))
             c.intruders.gap_over_d = c.intruders.gap / c.particles.mean_diameter();
         },
     .default_text = "3, or intruders.gap / d",
     .alternatives = {"intruders.gap"}},
    {.key = "intruders.speed",
     .type = KeyType::kNumber,
     .unit = "m/s",
     .allowed = kPositive,
     .help = "speed of the rods, downwards",
     .access = field<&RunConfig::intruders, &IntruderSpec::speed>()},
    {.key = "intruders.depth",
     .type = KeyType::kNumber,
     .unit = "m",
     .allowed = kPositive,
     .help = "final depth of the rods' bottom below the free surface",
     .access = field<&RunConfig::intruders, &IntruderSpec::depth>()},
    {.key = "intruders.start_clearance",
     .type = KeyType::kNumber,
     .unit = "m",
     .allowed = kNonNegative,
     .help = "distance from the highest grain under the rods to their bottom at the start",
     .access = field<&RunConfig::intruders, &IntruderSpec::start_clearance>()},
    {.key = "intruders.youngs_modulus",
     .type = KeyType::kNumber,
     .unit = "Pa",
     .allowed = kPositive,
     .help = "Young's modulus of the rods",
     .flags = 0,
     .access = field<&RunConfig::intruders, &IntruderSpec::material,
                     &SurfaceMaterialSpec::youngs_modulus>(),
     .same_as = "particles.youngs_modulus"},
    {.key = "intruders.poisson_ratio",
     .type = KeyType::kNumber,
     .unit = "",
     .allowed = kPoisson,
     .help = "Poisson's ratio of the rods",
     .flags = 0,
     .access = field<&RunConfig::intruders, &IntruderSpec::material,
                     &SurfaceMaterialSpec::poisson_ratio>(),
     .same_as = "particles.poisson_ratio"},
    {.key = "intruders.restitution",
     .type = KeyType::kNumber,
     .unit = "",
     .allowed = kRestitution,
     .help = "coefficient of restitution of grains on the rods",
     .flags = 0,
     .access =
         field<&RunConfig::intruders, &IntruderSpec::material, &SurfaceMaterialSpec::restitution>(),
     .same_as = "particles.restitution"},
    {.key = "intruders.friction",
     .type = KeyType::kNumber,
     .unit = "",
     .allowed = kNonNegative,
     .help = "sliding friction coefficient of grains on the rods",
     .flags = 0,
     .access =
         field<&RunConfig::intruders, &IntruderSpec::material, &SurfaceMaterialSpec::friction>(),
     .same_as = "particles.friction"},

    // [bed]
    {.key = "bed.seed",
     .type = KeyType::kInteger,
     .unit = "",
     .allowed = kNonNegative,
     .help = "seed of the random insertion",
     .flags = kBedKey,
     .access = field<&RunConfig::bed, &BedSpec::seed>()},
    {.key = "bed.method",
     .type = KeyType::kChoice,
     .unit = "",
     .choices = kBedMethods,
     .help = "pour from a loose random column, or deposit grain by grain, docs/physics.md 7.2a",
     .flags = kBedKey,
     .access = field<&RunConfig::bed, &BedSpec::method>(),
     .written = deposited},
    {.key = "bed.packing_fraction",
     .type = KeyType::kNumber,
     .unit = "",
     .allowed = {.lo = 0.3, .hi = 0.66, .lo_open = false, .hi_open = false, .or_zero = true},
     .help = "target of a densified bed, poured with bed.densify_friction; 0: a plain pour",
     .flags = kBedKey,
     .access = field<&RunConfig::bed, &BedSpec::packing_fraction>()},
    {.key = "bed.pour_packing_fraction",
     .type = KeyType::kNumber,
     .unit = "",
     .allowed = kPackingFraction,
     .help = "packing fraction a plain pour reaches: sets the particle count",
     .flags = kBedKey,
     .access = field<&RunConfig::bed, &BedSpec::pour_packing_fraction>()},
    {.key = "bed.particle_count",
     .type = KeyType::kInteger,
     .unit = "",
     .allowed = {.lo = 0.0, .hi = 1e8, .lo_open = false, .hi_open = false},
     .help = "number of grains; 0: from the fill height and the packing fraction",
     .flags = kBedKey,
     .access = field<&RunConfig::bed, &BedSpec::particle_count>()},
    {.key = "bed.insertion_packing_fraction",
     .type = KeyType::kNumber,
     .unit = "",
     .allowed = {.lo = 0.0, .hi = 0.35, .hi_open = false},
     .help = "packing fraction of the random loose column the grains are inserted in",
     .flags = kBedKey,
     .access = field<&RunConfig::bed, &BedSpec::insertion_packing_fraction>()},
    {.key = "bed.compact_packing_fraction",
     .type = KeyType::kNumber,
     .unit = "",
     .allowed = {.lo = 0.0, .hi = 0.58, .hi_open = false, .or_zero = true},
     .help = "compact the inserted column to this packing fraction first, without overlaps, so "
             "that grains fall a short way; 0: off",
     .flags = kBedKey,
     .access = field<&RunConfig::bed, &BedSpec::compact_packing_fraction>(),
     .written = compacted},
    {.key = "bed.replicate",
     .type = KeyType::kIntegerPair,
     .unit = "",
     .allowed = {.lo = 1.0, .hi = 64.0, .lo_open = false, .hi_open = false},
     .help = "tiles [x, y]: one periodic patch of container.size / replicate is poured and "
             "copied over the container, docs/physics.md 7.3a; [1, 1]: no replication",
     .flags = kBedKey,
     .access = pair_field<&RunConfig::bed, &BedSpec::replicate_x, &BedSpec::replicate_y>(),
     .written = replicated},
    {.key = "bed.replicate_settle_time",
     .type = KeyType::kNumber,
     .unit = "s",
     .allowed = kNonNegative,
     .help = "least time the copies of a replicated bed settle",
     .flags = kBedKey,
     .access = field<&RunConfig::bed, &BedSpec::replicate_settle_time>(),
     .written = replicated},
    {.key = "bed.settle_energy_ratio",
     .type = KeyType::kNumber,
     .unit = "",
     .allowed = kPositive,
     .help = "settled when the mean kinetic energy per grain is below this times m g d",
     .flags = kBedKey,
     .access = field<&RunConfig::bed, &BedSpec::settle_energy_ratio>()},
    {.key = "bed.settle_check_interval",
     .type = KeyType::kNumber,
     .unit = "s",
     .allowed = kPositive,
     .help = "simulated time between checks of the settling criterion",
     .flags = kBedKey,
     .access = field<&RunConfig::bed, &BedSpec::settle_check_interval>()},
    {.key = "bed.max_settle_time",
     .type = KeyType::kNumber,
     .unit = "s",
     .allowed = kPositive,
     .help = "simulated time of a settling phase beyond which preparation fails",
     .flags = kBedKey,
     .access = field<&RunConfig::bed, &BedSpec::max_settle_time>()},
    {.key = "bed.densify_friction",
     .type = KeyType::kNumber,
     .unit = "",
     .allowed = kNonNegative,
     .help = "grain and wall friction while densifying to bed.packing_fraction",
     .flags = kBedKey,
     .access = field<&RunConfig::bed, &BedSpec::densify_friction>(),
     .derive =
         [](RunConfig& c, const GivenKeys&) {
           if (c.bed.packing_fraction > 0.0)
             c.bed.densify_friction = densify_friction_for(c.bed.packing_fraction);
         },
     .default_text = "from bed.packing_fraction if > 0 (docs/physics.md 7.4), else 0.1"},
    {.key = "bed.taps",
     .type = KeyType::kInteger,
     .unit = "",
     .allowed = {.lo = 0.0, .hi = 10000.0, .lo_open = false, .hi_open = false},
     .help = "taps after a plain pour: every grain gets bed.tap_velocity upwards at once, then "
             "the bed lands and settles, docs/physics.md 7.4a; 0: no taps",
     .flags = kBedKey,
     .access = field<&RunConfig::bed, &BedSpec::taps>(),
     .written = tapped},
    {.key = "bed.tap_velocity",
     .type = KeyType::kNumber,
     .unit = "m/s",
     .allowed = kPositive,
     .help = "upward velocity every grain is given at each tap (lift height v^2 / 2g)",
     .flags = kBedKey,
     .access = field<&RunConfig::bed, &BedSpec::tap_velocity>(),
     .written = tapped},
    {.key = "bed.wall_margin_over_d",
     .type = KeyType::kNumber,
     .unit = "d",
     .allowed = kNonNegative,
     .help = "the packing fraction is measured this far from the walls and the free surface",
     .access = field<&RunConfig::bed, &BedSpec::wall_margin_over_d>()},
    {.key = "bed.cache",
     .type = KeyType::kBoolean,
     .unit = "",
     .help = "keep settled beds in bed.cache_dir and load them from there",
     .flags = kEnvironment,
     .access = field<&RunConfig::bed, &BedSpec::cache>()},
    {.key = "bed.cache_dir",
     .type = KeyType::kString,
     .unit = "",
     .help = "directory of cached beds; \"\": $XDG_CACHE_HOME/intrude/beds or "
             "~/.cache/intrude/beds",
     .flags = kEnvironment,
     .access = field<&RunConfig::bed, &BedSpec::cache_dir>()},

    // [run]
    {.key = "run.timestep",
     .type = KeyType::kNumber,
     .unit = "s",
     .allowed = kPositive,
     .help = "time step (velocity Verlet)",
     .flags = kBedKey,
     .access = field<&RunConfig::run, &RunSpec::timestep>()},
    {.key = "run.threads",
     .type = KeyType::kInteger,
     .unit = "",
     .allowed = {.lo = 0.0, .hi = 1024.0, .lo_open = false, .hi_open = false},
     .help = "OpenMP threads; 0: all cores; results are the same for any count",
     .flags = kEnvironment,
     .access = field<&RunConfig::run, &RunSpec::threads>()},
    {.key = "run.adapt_threads",
     .type = KeyType::kBoolean,
     .unit = "",
     .help = "let each step run on fewer than run.threads threads when that is measured to be "
             "faster (other busy processes on the cores); results are the same either way",
     .flags = kEnvironment,
     .access = field<&RunConfig::run, &RunSpec::adapt_threads>(),
     .written = [](const RunConfig& c) { return !c.run.adapt_threads; }},
    {.key = "run.output_every",
     .type = KeyType::kInteger,
     .unit = "",
     .allowed = {.lo = 1.0, .hi = 1e8, .lo_open = false, .hi_open = false},
     .help = "steps between rows of force.csv",
     .access = field<&RunConfig::run, &RunSpec::output_every>()},
    {.key = "run.skin_over_d",
     .type = KeyType::kNumber,
     .unit = "d_min",
     .allowed = {.lo = 0.0, .hi = 2.0, .hi_open = false},
     .help = "Verlet skin of the neighbour lists in smallest particle diameters",
     .flags = kBedKey,
     .access = field<&RunConfig::run, &RunSpec::skin_over_d>()},
    {.key = "run.max_timestep_fraction",
     .type = KeyType::kNumber,
     .unit = "",
     .allowed = {.lo = 0.0, .hi = 1.0, .hi_open = false},
     .help = "largest run.timestep allowed, as a fraction of the Rayleigh time of the smallest "
             "grain",
     .access = field<&RunConfig::run, &RunSpec::max_timestep_fraction>()},
    {.key = "run.checkpoint_interval",
     .type = KeyType::kNumber,
     .unit = "s",
     .allowed = kNonNegative,
     .help = "wall time between checkpoints; 0: none",
     .flags = kEnvironment,
     .access = field<&RunConfig::run, &RunSpec::checkpoint_interval>()},
    {.key = "run.duration",
     .type = KeyType::kNumber,
     .unit = "s",
     .allowed = kNonNegative,
     .help = "simulated time of a run of [[intruders]]; 0: until a body reaches its depth",
     .access = field<&RunConfig::run, &RunSpec::duration>(),
     .written = [](const RunConfig& c) { return c.run.duration != 0.0; }},
    {.key = "run.allow_large",
     .type = KeyType::kBoolean,
     .unit = "",
     .help = "run even when the estimate made before anything runs exceeds 2e7 grains, 16 GiB "
             "of memory or 1e9 steps (bed preparation and intrusion; see the rules below)",
     .flags = kEnvironment,
     .access = field<&RunConfig::run, &RunSpec::allow_large>(),
     .written = [](const RunConfig& c) { return c.run.allow_large; }},

    // [rft]: read by `intrude rft` only; written when given, so that the fingerprints and
    // cache keys of configs without them stay the same.
    {.key = "rft.model",
     .type = KeyType::kChoice,
     .unit = "",
     .choices = kRftModels,
     .help = "RFT model of `intrude rft`: 2D RFT with the generic coefficients of Li et al. 2013, "
             "or the 3D-RFT of Agarwal et al. 2023 (docs/rft.md)",
     .access = field<&RunConfig::rft, &RftSpec::model>(),
     .written = [](const RunConfig& c) { return c.rft != RftSpec{}; }},
    {.key = "rft.zeta",
     .type = KeyType::kNumber,
     .unit = "N/m^3",
     .allowed = kNonNegative,
     .help = "the medium's scale: the vertical stress per depth on a horizontal plate pushed "
             "straight down (measured by the calibration sweep of scripts/rft_calibration.py, "
             "docs/rft.md); agarwal2023 without it: "
             "from rft.internal_friction and rft.critical_density",
     .access = field<&RunConfig::rft, &RftSpec::zeta>(),
     .written = [](const RunConfig& c) { return c.rft != RftSpec{}; }},
    {.key = "rft.internal_friction",
     .type = KeyType::kNumber,
     .unit = "",
     .allowed = kNonNegative,
     .help = "agarwal2023 without rft.zeta: the medium's internal friction coefficient mu_int",
     .access = field<&RunConfig::rft, &RftSpec::internal_friction>(),
     .written = [](const RunConfig& c) { return c.rft.internal_friction != 0.0; }},
    {.key = "rft.critical_density",
     .type = KeyType::kNumber,
     .unit = "kg/m^3",
     .allowed = kNonNegative,
     .help = "agarwal2023 without rft.zeta: the medium's critical-state density rho_c",
     .access = field<&RunConfig::rft, &RftSpec::critical_density>(),
     .written = [](const RunConfig& c) { return c.rft.critical_density != 0.0; }},
    {.key = "rft.surface_friction",
     .type = KeyType::kNumber,
     .unit = "",
     .allowed = kNonNegative,
     .help = "agarwal2023: tangential stress at most this times the normal stress; 0: each "
             "body's friction with the grains",
     .access = field<&RunConfig::rft, &RftSpec::surface_friction>(),
     .written = [](const RunConfig& c) { return c.rft.surface_friction != 0.0; }},
    {.key = "rft.surface_height",
     .type = KeyType::kNumber,
     .unit = "m",
     .allowed = kNonNegative,
     .help = "height of the free surface; 0: that of the cached bed of this config, else "
             "container.fill_height",
     .access = field<&RunConfig::rft, &RftSpec::surface_height>(),
     .written = [](const RunConfig& c) { return c.rft.surface_height != 0.0; }},
    {.key = "rft.element_size",
     .type = KeyType::kNumber,
     .unit = "m",
     .allowed = kNonNegative,
     .help = "longest edge of a surface element; 0: half a mean particle diameter",
     .access = field<&RunConfig::rft, &RftSpec::element_size>(),
     .written = [](const RunConfig& c) { return c.rft.element_size != 0.0; }},
    {.key = "rft.sides",
     .type = KeyType::kInteger,
     .unit = "",
     .allowed = {.lo = 3.0, .hi = 1e5, .lo_open = false, .hi_open = false},
     .help = "facets of cylinders, cones and spheres around their axis",
     .access = field<&RunConfig::rft, &RftSpec::sides>(),
     .written = [](const RunConfig& c) { return c.rft.sides != RftSpec{}.sides; }},
    {.key = "rft.timestep",
     .type = KeyType::kNumber,
     .unit = "s",
     .allowed = kNonNegative,
     .help = "time between RFT evaluations along the motion; 0: run.timestep x run.output_every "
             "(the rows of a DEM run)",
     .access = field<&RunConfig::rft, &RftSpec::timestep>(),
     .written = [](const RunConfig& c) { return c.rft.timestep != 0.0; }},

    // [output]
    {.key = "output.snapshots",
     .type = KeyType::kBoolean,
     .unit = "",
     .help = "write the bed at rest and at each snapshot depth to snapshots/",
     .access = field<&RunConfig::output, &OutputSpec::snapshots>()},
    {.key = "output.snapshot_depths",
     .type = KeyType::kNumberList,
     .unit = "m",
     .allowed = kNonNegative,
     .help = "depths of the rods' bottom below the free surface at which snapshots are taken; "
             "sorted on reading",
     .access = kSnapshotDepths},
};

std::string num(double v) { return fmt::format("{}", v); }

const KeyRelation kRelations[] = {
    {"particles.diameter_min", "given together with particles.diameter_max",
     [](const RunConfig&, const GivenKeys& given) {
       const bool lo = given("particles.diameter_min"), hi = given("particles.diameter_max");
       if (lo != hi)
         fail(lo ? "particles.diameter_max" : "particles.diameter_min", "missing",
              "particles.diameter_min and particles.diameter_max go together");
     }},
    {"particles.diameter_min", "<= particles.diameter_max",
     [](const RunConfig& c, const GivenKeys&) {
       const ParticleSpec& p = c.particles;
       if (p.polydisperse() && p.diameter_min > p.diameter_max)
         fail("particles.diameter_min", num(p.diameter_min),
              fmt::format("must be <= particles.diameter_max = {}", p.diameter_max));
     }},
    {"particles.diameter", "not given with particles.diameter_min/diameter_max",
     [](const RunConfig& c, const GivenKeys& given) {
       if (c.particles.polydisperse() && given("particles.diameter"))
         fail("particles.diameter", num(c.particles.diameter),
              "give either particles.diameter or particles.diameter_min/diameter_max, not both");
     }},
    {"container.size", "each side at least 4 largest particle diameters",
     [](const RunConfig& c, const GivenKeys&) {
       const ContainerSpec& box = c.container;
       const double dmax = c.particles.largest_diameter();
       if (box.size_x < 4 * dmax || box.size_y < 4 * dmax)
         fail("container.size", fmt::format("[{}, {}]", box.size_x, box.size_y),
              fmt::format("each side must be at least 4 particle diameters ({} m)", 4 * dmax));
     }},
    {"intruders.gap",
     "not given with intruders.gap_over_d, unless the two agree as in a resolved config "
     "(gap = gap_over_d × d)",
     [](const RunConfig& c, const GivenKeys& given) {
       const IntruderSpec& in = c.intruders;
       const double d = c.particles.mean_diameter();
       if (given("intruders.gap") && given("intruders.gap_over_d") && in.gap != in.gap_over_d * d &&
           in.gap_over_d != in.gap / d)
         fail("intruders.gap", num(in.gap),
              fmt::format("give either intruders.gap (m) or intruders.gap_over_d, not both "
                          "(intruders.gap_over_d = {} is {} m)",
                          in.gap_over_d, in.gap_over_d * d));
     }},
    {"intruders.length", "< container.size[0]",
     [](const RunConfig& c, const GivenKeys&) {
       if (c.intruders.length >= c.container.size_x)
         fail("intruders.length", num(c.intruders.length),
              fmt::format("must be shorter than the container along x ({} m)", c.container.size_x));
     }},
    {"intruders.gap_over_d", "gap + 2 × intruders.width < container.size[1]",
     [](const RunConfig& c, const GivenKeys& given) {
       const IntruderSpec& in = c.intruders;
       if (in.gap + 2.0 * in.width >= c.container.size_y) {
         const bool has_gap = given("intruders.gap");
         fail(has_gap ? "intruders.gap" : "intruders.gap_over_d",
              num(has_gap ? in.gap : in.gap_over_d),
              fmt::format("puts a rod outside the container: gap + 2 * width = {} m must be < "
                          "container.size[1] = {} m",
                          in.gap + 2.0 * in.width, c.container.size_y));
       }
     }},
    {"intruders.depth", "< container.fill_height - 2 largest particle diameters",
     [](const RunConfig& c, const GivenKeys&) {
       const double limit = c.container.fill_height - 2.0 * c.particles.largest_diameter();
       if (c.intruders.depth >= limit)
         fail("intruders.depth", num(c.intruders.depth),
              fmt::format("must leave at least two particle diameters above the floor: < {} m "
                          "(container.fill_height - 2 d)",
                          limit));
     }},
    {"bed.compact_packing_fraction", "0 or > bed.insertion_packing_fraction",
     [](const RunConfig& c, const GivenKeys&) {
       const BedSpec& b = c.bed;
       if (b.compact_packing_fraction > 0.0 &&
           b.compact_packing_fraction <= b.insertion_packing_fraction)
         fail("bed.compact_packing_fraction", num(b.compact_packing_fraction),
              fmt::format("must be 0 (fall from the insertion column) or in "
                          "(bed.insertion_packing_fraction = {}, 0.58]",
                          b.insertion_packing_fraction));
     }},
    {"bed.compact_packing_fraction", "0 with bed.method = \"deposit\"",
     [](const RunConfig& c, const GivenKeys&) {
       if (deposited(c) && c.bed.compact_packing_fraction > 0.0)
         fail("bed.compact_packing_fraction", num(c.bed.compact_packing_fraction),
              "must be 0 with bed.method = \"deposit\" (deposited grains start in place)");
     }},
    {"bed.packing_fraction", "0 with bed.method = \"deposit\"",
     [](const RunConfig& c, const GivenKeys&) {
       if (deposited(c) && c.bed.packing_fraction > 0.0)
         fail("bed.packing_fraction", num(c.bed.packing_fraction),
              "must be 0 with bed.method = \"deposit\" (densifying is a pour with reduced "
              "friction)");
     }},
    {"bed.taps",
     "0 unless a plain pour (bed.method = \"pour\", bed.packing_fraction = 0, no "
     "bed.replicate)",
     [](const RunConfig& c, const GivenKeys&) {
       if (!tapped(c)) return;
       const std::string taps = std::to_string(c.bed.taps);
       if (deposited(c))
         fail("bed.taps", taps,
              "must be 0 with bed.method = \"deposit\" (taps follow a plain pour)");
       if (c.bed.packing_fraction > 0.0)
         fail("bed.taps", taps,
              fmt::format("must be 0 with bed.packing_fraction = {} (taps follow a plain pour with "
                          "the real friction; set bed.packing_fraction = 0 to tap)",
                          c.bed.packing_fraction));
       if (replicated(c))
         fail("bed.taps", taps,
              fmt::format("must be 0 with bed.replicate = [{}, {}] (the whole container is poured "
                          "and tapped)",
                          c.bed.replicate_x, c.bed.replicate_y));
     }},
    // A period must exceed twice the interaction range (~2.5 d); 5 d also keeps the patch wider
    // than the correlations of a random packing.
    {"bed.replicate",
     "leaves patches (container.size / replicate) at least 5 largest particle "
     "diameters wide",
     [](const RunConfig& c, const GivenKeys&) {
       const BedSpec& b = c.bed;
       const ContainerSpec& box = c.container;
       const double dmax = c.particles.largest_diameter();
       if ((b.replicate_x > 1 && box.size_x / b.replicate_x < 5 * dmax) ||
           (b.replicate_y > 1 && box.size_y / b.replicate_y < 5 * dmax))
         fail("bed.replicate", fmt::format("[{}, {}]", b.replicate_x, b.replicate_y),
              fmt::format("makes a patch narrower than 5 particle diameters ({} m): "
                          "container.size [{}, {}] over the tiles must be at least that",
                          5 * dmax, box.size_x, box.size_y));
     }},
    {"bed.replicate", "[1, 1] with bed.method = \"deposit\"",
     [](const RunConfig& c, const GivenKeys&) {
       if (deposited(c) && replicated(c))
         fail("bed.replicate", fmt::format("[{}, {}]", c.bed.replicate_x, c.bed.replicate_y),
              "must be [1, 1] with bed.method = \"deposit\" (a deposit needs no pour to save)");
     }},
    {"bed.settle_check_interval", "<= bed.max_settle_time",
     [](const RunConfig& c, const GivenKeys&) {
       if (c.bed.settle_check_interval > c.bed.max_settle_time)
         fail("bed.settle_check_interval", num(c.bed.settle_check_interval),
              fmt::format("must be <= bed.max_settle_time = {} s (the time limit is checked "
                          "at each check)",
                          c.bed.max_settle_time));
     }},
    {"bed.wall_margin_over_d",
     "leaves grains to measure: 2 × wall_margin_over_d × d < each side of container.size, and "
     "wall_margin_over_d × d < container.fill_height",
     [](const RunConfig& c, const GivenKeys&) {
       const double margin = c.bed.wall_margin_over_d * c.particles.mean_diameter();
       const double side = std::min(c.container.size_x, c.container.size_y);
       if (!(2.0 * margin < side) || !(margin < c.container.fill_height))
         fail("bed.wall_margin_over_d", num(c.bed.wall_margin_over_d),
              fmt::format("leaves no grains to measure the packing fraction and the surface on: "
                          "the margin of {} m from the walls, the floor and the surface must be "
                          "less than half the smaller side of container.size ({} m) and less "
                          "than container.fill_height ({} m)",
                          margin, side, c.container.fill_height));
     }},
    {"intruders.speed",
     "× run.timestep <= half the Verlet skin (run.skin_over_d × the smallest diameter / 2)",
     [](const RunConfig& c, const GivenKeys&) {
       const double half_skin = 0.5 * c.run.skin_over_d * c.particles.smallest_diameter();
       const double move = c.intruders.speed * c.run.timestep;
       if (move > half_skin)
         fail("intruders.speed", num(c.intruders.speed),
              fmt::format("moves the rods {} m per step of {} s, more than half the Verlet skin "
                          "({} m): must be <= {} m/s",
                          move, c.run.timestep, half_skin, half_skin / c.run.timestep));
     }},
    {"run.timestep",
     "<= run.max_timestep_fraction × the Rayleigh time of the smallest grain (docs/physics.md "
     "6.1)",
     [](const RunConfig& c, const GivenKeys&) {
       const RunSpec& run = c.run;
       const double tr = rayleigh_time(c.particles);
       if (run.timestep > run.max_timestep_fraction * tr)
         fail("run.timestep", num(run.timestep),
              fmt::format("must be <= {} of the Rayleigh time of the smallest particle "
                          "({:.4g} s), i.e. <= {:.4g} s (raise run.max_timestep_fraction to "
                          "override)",
                          run.max_timestep_fraction, tr, run.max_timestep_fraction * tr));
     }},
    // Last: the other rules have caught what they can name more precisely.
    {"run.allow_large",
     "false: a run estimated at more than 2e7 grains, 16 GiB of memory or 1e9 steps (bed "
     "preparation and intrusion together) is refused, the estimate in the message; more than "
     "2^32 - 1 grains are refused always, and so is a run of [[intruders]] without "
     "run.duration unless a body with a depth moves down at a constant velocity",
     [](const RunConfig& c, const GivenKeys&) {
       const RunEstimate e = estimate_run(c);
       if (!c.bodies.empty() && e.run_steps == 0.0)
         fail("run.duration", "0",
              "must be > 0 (s) unless a body with a depth moves down at a constant velocity: "
              "a free, servo, table or segmented body may never reach its depth, and the run "
              "would not end");
       const double steps = e.bed_steps + e.run_steps;
       const bool ids = !(e.grains < kMaxGrainIds);
       std::string over;
       const auto add = [&](bool past, std::string_view what) {
         if (past) over += fmt::format("{}{}", over.empty() ? "" : ", ", what);
       };
       add(!(e.grains <= kMaxGrains), "2e7 grains");
       add(!(e.memory_bytes <= kMaxMemoryBytes), "16 GiB");
       add(!(steps <= kMaxSteps), "1e9 steps");
       if (over.empty() || (c.run.allow_large && !ids)) return;
       const std::string estimate = fmt::format(
           "the run is estimated at {:.3g} grains, {:.3g} GiB of memory and {:.3g} steps (bed "
           "preparation up to {:.3g}, {} {:.3g})",
           e.grains, e.memory_bytes / double(1ull << 30), steps, e.bed_steps,
           c.bodies.empty() ? "intrusion" : "bodies", e.run_steps);
       if (ids)
         fail("container",
              fmt::format("size [{}, {}], fill_height {}", c.container.size_x, c.container.size_y,
                          c.container.fill_height),
              estimate +
                  ": more grains than the 2^32 - 1 particle ids (container.size, "
                  "container.fill_height, particles.diameter or bed.particle_count)");
       fail("run.allow_large", "false",
            estimate + ", past the limits of " + over +
                ": check container.size, container.fill_height, particles.diameter, "
                "run.timestep, the speeds, depths and durations and bed.max_settle_time, or "
                "set run.allow_large = true to run it anyway");
     }},
};

std::string type_name(KeyType t) {
  switch (t) {
    case KeyType::kNumber:
      return "number";
    case KeyType::kInteger:
      return "integer";
    case KeyType::kBoolean:
      return "boolean";
    case KeyType::kString:
      return "string";
    case KeyType::kChoice:
      return "choice";
    case KeyType::kNumberPair:
      return "[number, number]";
    case KeyType::kIntegerPair:
      return "[integer, integer]";
    case KeyType::kNumberList:
      return "[number, ...]";
  }
  return "";
}

bool integer_type(KeyType t) { return t == KeyType::kInteger || t == KeyType::kIntegerPair; }

// The allowed values alone: "> 0", "\"pour\" or \"deposit\"", "" for any.
std::string allowed_values(const KeyDef& k) {
  switch (k.type) {
    case KeyType::kBoolean:
      return "true or false";
    case KeyType::kString:
      return "";
    case KeyType::kChoice: {
      std::string s;
      for (std::size_t i = 0; i < k.choices.size(); ++i)
        s += fmt::format("{}\"{}\"",
                         i == 0                      ? ""
                         : i + 1 == k.choices.size() ? " or "
                                                     : ", ",
                         k.choices[i]);
      return s;
    }
    default:
      return k.allowed.text(integer_type(k.type), "");
  }
}

}  // namespace

std::string Interval::text(bool integer, std::string_view noun) const {
  const auto n = [&](double v) {
    return integer ? fmt::format("{}", static_cast<std::int64_t>(v)) : fmt::format("{}", v);
  };
  const bool lo_inf = std::isinf(lo), hi_inf = std::isinf(hi);
  std::string s(noun);
  if (!s.empty() && !(lo_inf && hi_inf)) s += ' ';
  if (lo_inf && hi_inf)
    ;
  else if (hi_inf)
    s += (lo_open ? "> " : ">= ") + n(lo);
  else if (lo_inf)
    s += (hi_open ? "< " : "<= ") + n(hi);
  else if (integer && !lo_open && !hi_open)
    s += "in " + n(lo) + ".." + n(hi);
  else
    s += fmt::format("in {}{}, {}{}", lo_open ? '(' : '[', n(lo), n(hi), hi_open ? ')' : ']');
  return or_zero ? "0 or " + s : s;
}

json KeyDef::value(const RunConfig& c) const {
  json v = access.get(c);
  if (type == KeyType::kChoice) return std::string(choices[v.get<std::size_t>()]);
  return v;
}

void KeyDef::assign(RunConfig& c, const json& v) const {
  if (type != KeyType::kChoice) return access.set(c, v);
  const auto word = v.get<std::string>();
  const auto it = std::find(choices.begin(), choices.end(), word);
  if (it == choices.end())
    throw ConfigError(fmt::format("config error: {} = \"{}\": not one of the choices", key, word));
  access.set(c, static_cast<std::size_t>(it - choices.begin()));
}

std::string KeyDef::rule() const {
  const bool whole = integer_type(type);
  const std::string each = allowed_values(*this).empty() ? "" : ", each " + allowed_values(*this);
  switch (type) {
    case KeyType::kNumber:
      return allowed.text(false, "a number");
    case KeyType::kInteger:
      return allowed.text(true, "an integer");
    case KeyType::kBoolean:
      return allowed_values(*this);
    case KeyType::kString:
      return "a string";
    case KeyType::kChoice:
      return allowed_values(*this);
    case KeyType::kNumberPair:
    case KeyType::kIntegerPair:
      return fmt::format("an array of two {} [x, y]{}", whole ? "integers" : "numbers", each);
    case KeyType::kNumberList:
      return "an array of numbers" + each;
  }
  return "";
}

RunEstimate estimate_run(const RunConfig& c) {
  RunEstimate e;
  const ContainerSpec& box = c.container;
  if (c.bed.particle_count > 0) {
    e.grains = static_cast<double>(c.bed.particle_count);
  } else {
    const double phi =
        c.bed.packing_fraction > 0.0 ? c.bed.packing_fraction : c.bed.pour_packing_fraction;
    e.grains = phi * box.size_x * box.size_y * box.fill_height / c.particles.mean_volume();
  }
  e.memory_bytes = kBytesPerGrain * e.grains;
  const bool replicated = c.bed.replicate_x * c.bed.replicate_y > 1;
  const int phases = (c.bed.packing_fraction > 0.0 ? 2 : 1) + (replicated ? 1 : 0) + c.bed.taps;
  e.bed_steps = phases * c.bed.max_settle_time / c.run.timestep;
  const double dt = c.run.timestep;
  if (c.bodies.empty()) {
    const IntruderSpec& in = c.intruders;
    e.run_steps =
        (in.depth + in.start_clearance + c.particles.largest_diameter()) / (in.speed * dt);
  } else if (c.run.duration > 0.0) {
    e.run_steps = c.run.duration / dt;
  } else {
    // Ended by a depth: known beforehand for bodies that move down at a constant velocity.
    for (const BodySpec& b : c.bodies)
      if (b.depth > 0.0 && b.motion == BodyMotion::kPrescribed && b.segments.empty() &&
          b.velocity[2] < 0.0) {
        const double steps = (b.position[2] + b.depth) / (-b.velocity[2] * dt);
        e.run_steps = e.run_steps > 0.0 ? std::min(e.run_steps, steps) : steps;
      }
  }
  return e;
}

std::span<const KeyDef> config_keys() { return kKeys; }
std::span<const KeyRelation> config_relations() { return kRelations; }

const KeyDef* find_config_key(std::string_view key) {
  for (const KeyDef& k : kKeys)
    if (k.key == key) return &k;
  return nullptr;
}

std::vector<std::string_view> config_sections() {
  std::vector<std::string_view> s;
  for (const KeyDef& k : kKeys)
    if (std::find(s.begin(), s.end(), k.section()) == s.end()) s.push_back(k.section());
  return s;
}

std::string toml_value_text(const json& v) {
  if (v.is_string()) return v.dump();
  if (v.is_array()) {
    std::string s = "[";
    for (std::size_t e = 0; e < v.size(); ++e)
      s += (e ? ", " : "") + fmt::format("{}", v[e].get<double>());
    return s + "]";
  }
  if (v.is_number_float()) return fmt::format("{}", v.get<double>());  // shortest round trip
  return v.dump();
}

std::string config_reference_markdown() {
  const RunConfig defaults;
  std::ostringstream out;
  out << "# Configuration of `intrude run`\n\n"
         "<!-- Generated from the key table in src/intrude/io/config_schema.cpp: do not edit.\n"
         "     Regenerate with `cmake --build build --target config-doc`; the test\n"
         "     Config.ReferenceDocIsCurrent fails when this file and the table differ. -->\n\n"
         "Every key below is one entry of the table in `src/intrude/io/config_schema.cpp`\n"
         "(its field and default are in `src/intrude/scene/specs.hpp`): a new key is declared\n"
         "there, and the parser, the resolved config, the bed-cache key and this page follow.\n\n"
         "A config is a TOML file with the sections below. Every key is optional: the defaults\n"
         "reproduce Table I and Sec. II.A of Pravin et al. 2021. `--set key=value` overrides a\n"
         "key (the value is read as TOML, or as plain text for strings and choices; setting one\n"
         "of two alternative keys, such as `intruders.gap` and `intruders.gap_over_d`, drops the\n"
         "other). Unknown keys and values that break a rule are errors that name the key, the\n"
         "value and what is allowed; every number must be finite (`nan` and `inf` are errors in\n"
         "every key and array element).\n\n"
         "Units are SI; `d` is the mean particle diameter, `d_min` the smallest. Every run writes\n"
         "the resolved config, every key with its value, to `config.toml` and under `config` in\n"
         "`summary.json`; some keys are written only when they are not at their default\n"
         "(`bed.method`, `bed.compact_packing_fraction`, `bed.replicate`,\n"
         "`bed.replicate_settle_time`), and either `particles.diameter` or the two bounds.\n\n"
         "Flags: **bed**: part of the bed-cache key (another value prepares another bed);\n"
         "**env**: cannot change what a run computes (left out when runs are compared);\n"
         "**redundant**: follows from other keys and is written for readers.\n";
  for (std::string_view section : config_sections()) {
    out << "\n## [" << section << "]\n\n"
        << "| key | type | default | unit | allowed | flags | meaning |\n"
        << "| --- | --- | --- | --- | --- | --- | --- |\n";
    for (const KeyDef& k : kKeys) {
      if (k.section() != section) continue;
      std::string def;
      if (!k.default_text.empty())
        def = std::string(k.default_text);
      else if (!k.same_as.empty())
        def = fmt::format("`{}`", k.same_as);
      else
        def = fmt::format("`{}`", toml_value_text(k.value(defaults)));
      std::string flags;
      if (k.flags & kBedKey) flags += "bed";
      if (k.flags & kEnvironment) flags += flags.empty() ? "env" : ", env";
      if (k.flags & kRedundant) flags += flags.empty() ? "redundant" : ", redundant";
      std::string help(k.help);
      if (k.alternatives[0].size()) {
        help += "; alternative: `" + std::string(k.alternatives[0]) + "`";
        if (k.alternatives[1].size()) help += " with `" + std::string(k.alternatives[1]) + "`";
      }
      std::string values = allowed_values(k);
      if (values.empty()) values = "any";
      const bool several = k.type == KeyType::kNumberPair || k.type == KeyType::kIntegerPair ||
                           k.type == KeyType::kNumberList;
      if (several) values = "each " + values;
      out << fmt::format("| `{}` | {} | {} | {} | {} | {} | {} |\n", k.name(), type_name(k.type),
                         def, k.unit.empty() ? "-" : std::string(k.unit), values, flags, help);
    }
  }
  out << "\n## Rules between keys\n\n"
         "Checked after every key is read; the error names the first key.\n\n";
  for (const KeyRelation& r : kRelations) out << "- `" << r.key << "`: " << r.rule << "\n";
  out << "\n## [[intruders]]: bodies of any shape and motion\n\n"
         "Instead of the table `[intruders]` (the paper's two rods), a config may give one or\n"
         "more `[[intruders]]` tables, one body each (src/intrude/io/body_spec.cpp); the keys\n"
         "of `[intruders]` and their rules then do not apply. Each body has a material of its\n"
         "own with the grains, is placed with its lowest point `position[2]` above the free\n"
         "surface of the settled bed (an error if it would start overlapping a grain), and\n"
         "writes `bodies/NAME.csv`. The run ends when a body with a `depth` reaches it, or after\n"
         "`run.duration` (one of the two is required). A key of another shape is an error.\n\n"
      << body_keys_markdown();
  return out.str();
}

}  // namespace intrude
