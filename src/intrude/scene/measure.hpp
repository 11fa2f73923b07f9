// Measurements of a bed: packing fraction away from the walls, the free-surface height (where
// the horizontally averaged packing fraction falls to half its bulk value), the highest grain.
#pragma once

#include <vector>

#include "intrude/core/particles.hpp"
#include "intrude/scene/specs.hpp"

namespace intrude {

struct BedMeasurement {
  double packing_fraction = 0.0;  // bulk, in the central region
  double surface_height = 0.0;    // m
  std::vector<double> profile_z;  // bin centres, m
  std::vector<double> profile_phi;
};

// Volume of a sphere (centre cz, radius r) between the planes z = a and z = b (a < b).
double sphere_slab_volume(double cz, double r, double a, double b);

// Packing fraction in horizontal slabs of thickness d/4 over grains whose centres lie at least
// margin from the side walls; bulk = mean between margin above the floor and margin below the
// surface.
BedMeasurement measure_bed(const Particles& p, const ContainerSpec& c, double mean_diameter,
                           double margin);

// Highest point of any grain whose centre lies within the rectangle [x0,x1] x [y0,y1].
double highest_grain_top(const Particles& p, double x0, double x1, double y0, double y1);

}  // namespace intrude
