// Analysis of snapshots (Pravin et al. 2021 Secs. IV-VI): velocity profiles below the rods,
// coarse-grained velocity and shear-strain-rate fields on a grid, and normal-force statistics.
#pragma once

#include <vector>

#include "intrude/analysis/snapshot.hpp"

namespace intrude {

// --- Velocity profiles (Figs. 5, 6, 14, 15) ---
struct ProfileRegion {
  double x_center, y_center;  // rods' centre (x) and the middle of the gap (y), m
  double rod_bottom;          // z of the rods' bottom, m
  double diameter;            // d, m
  double half_length_d = 10;  // |x - x_center| <= 10 d
  double depth_d = 5;         // rod_bottom - 5 d <= z <= rod_bottom
  double bin_d = 0.5;         // bin width along y, in d
  double half_width_d = 30;   // profile over |y - y_center| <= 30 d
};
struct ProfileBin {
  double y_over_d;  // bin centre
  double vy, vz;    // mean velocity / speed (U0)
  int count;
};
std::vector<ProfileBin> velocity_profile(const Snapshot& s, const ProfileRegion& r, double speed);

// --- Coarse-grained fields (Fig. 7) ---
// Mass-weighted coarse graining with a Gaussian kernel of width w cut at 3 w (shifted to reach
// zero there), normalised
// per particle over the grid nodes it reaches, so the grid integral of density and momentum
// equals the particle sums exactly (for particles whose kernel lies inside the grid).
struct GridField {
  Vec3 origin;   // node (0,0,0), m
  double h = 0;  // node spacing, m
  int nx = 0, ny = 0, nz = 0;
  std::vector<double> density;  // kg/m^3
  std::vector<Vec3> momentum;   // kg/(m^2 s)
  std::vector<Vec3> velocity;   // momentum / density where density > min_density, else 0
  double min_density = 0.0;     // kg/m^3: nodes at or below it hold no material
  std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * ny + j) * nx + i;
  }
};
GridField coarse_grain(const std::vector<Vec3>& position, const std::vector<Vec3>& velocity,
                       const std::vector<double>& mass, Vec3 origin, double h, int nx, int ny,
                       int nz, double width, double min_density);

// |eps| = sqrt(eps_ij eps_ij), eps = (grad u + grad u^T)/2 by central differences (one-sided at
// the grid edges); 0 where a neighbour node has no material.
std::vector<double> strain_rate_magnitude(const GridField& f);

// --- Normal-force statistics (Figs. 8, 13) ---
struct ForceStatistics {
  double mean = 0.0;  // <f_n> over particle-particle contacts, N
  std::size_t contacts = 0;
  std::size_t very_strong = 0;     // f_n > strong_factor <f_n>
  std::vector<double> bin_center;  // f_n / <f_n>
  std::vector<double> density;     // probability density (integrates to 1)
};
ForceStatistics normal_force_statistics(const Snapshot& s, double bin_width = 0.25,
                                        double max_ratio = 30.0, double strong_factor = 6.0);

}  // namespace intrude
