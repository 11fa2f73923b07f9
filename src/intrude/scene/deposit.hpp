// Sequential deposition (Visscher & Bolsterli 1972, Jullien & Meakin 1987): a mechanically
// stable, overlap-free starting packing built geometrically, one grain at a time. Each grain is
// released at a random (x, y) above the pile, falls straight down, rolls without friction over
// the grains placed before it (held fixed) and along the side walls, and stops in the first
// position where its weight is carried: on the floor, or in a pocket where the normal forces of
// its supports that balance gravity are all non-negative.
#pragma once

#include <cstdint>

#include "intrude/scene/specs.hpp"
#include "intrude/sim/world.hpp"

namespace intrude {

struct DepositStats {
  std::uint64_t events = 0;      // falls, rolls and stability checks over all grains
  std::uint64_t unresolved = 0;  // grains left where they were after the event cap (not stable)
  double top = 0.0;              // highest centre, m
  double settlement = 0.0;       // U(H) of the compression, m (0 without it)
};

// Deposits `count` grains into the empty container of `world` (radii drawn as insert_particles
// does, release points uniform over the cross-section, clamped to [r, L - r]); deterministic in
// bed.seed. Grains are added in deposition order, at rest and without spin.
//
// With `compress`, the packing is then compressed geometrically as it will be under its own
// weight: every height z becomes z - U(z), the settlement of a Hertzian column under hydrostatic
// load, U(z) = A (3/5) [H^(5/3) - (H - z)^(5/3)] (strain ~ p^(2/3), p = rho_b g (H - z)), with A
// calibrated so that the Hertz forces across horizontal planes at H/4, H/2, 3H/4 carry the weight
// above them, times 1.5 for the non-affine part of the settlement (measured). The dynamics then
// starts near its static state instead of sinking and ringing as a whole.
DepositStats deposit_particles(World& world, const RunConfig& cfg, std::uint64_t count,
                               bool compress = true);

}  // namespace intrude
