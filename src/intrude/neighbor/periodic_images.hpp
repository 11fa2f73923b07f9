// Periodic boundaries by images (ghost copies, as LAMMPS and LIGGGHTS keep them): grains within
// `margin` of a periodic face get copies shifted by one period, placed after the owned grains
// in the arrays the neighbour search and the contact loop read. A pair across a face is then an
// ordinary pair of a grain and an image; forces on an image go to its owner. The box spans
// [0, period) in each periodic direction (period component > 0; 0 = not periodic).
#pragma once

#include <cstdint>
#include <vector>

#include "intrude/core/vec3.hpp"

namespace intrude {

struct PeriodicImages {
  std::vector<std::uint32_t> owner;   // per image: the grain it copies
  std::vector<Vec3> shift;            // per image: added to the owner's position
  std::vector<std::uint32_t> offset;  // size n + 1: grain i's images are [offset[i], offset[i+1])
  std::size_t size() const { return owner.size(); }
  // The grain a pair partner stands for: j itself for j < n (the grains), else its owner.
  std::uint32_t grain_of(std::uint32_t j, std::size_t n) const { return j < n ? j : owner[j - n]; }
};

inline bool is_periodic(const Vec3& period) {
  return period.x > 0.0 || period.y > 0.0 || period.z > 0.0;
}

// Moves every position into [0, period) along the periodic directions.
void wrap_positions(std::vector<Vec3>& position, const Vec3& period);

// The images of grains within `margin` of a periodic face (positions already wrapped): up to
// seven per grain (faces, edges, corner), in grain order, shifts in a fixed order.
void build_images(const std::vector<Vec3>& position, const Vec3& period, double margin,
                  PeriodicImages& out);

// `position` followed by the images' positions (owner's position + shift), into `out`.
void append_images(const std::vector<Vec3>& position, const PeriodicImages& images,
                   std::vector<Vec3>& out);

}  // namespace intrude
