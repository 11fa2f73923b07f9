// Uniform cell grid over the particles' bounding box, filled by a stable counting sort (in
// parallel, the same for any thread count). Used to build Verlet lists and to order particles
// spatially; rebuilt at each neighbour-list rebuild.
#pragma once

#include <cstdint>
#include <vector>

#include "intrude/core/vec3.hpp"
#include "intrude/neighbor/counting_sort.hpp"

namespace intrude {

class CellGrid {
 public:
  // cell_size >= the largest interaction range; the grid is capped at max_cells cells by
  // enlarging the cells (particles that fly far away must not blow up memory).
  void build(const std::vector<Vec3>& position, double cell_size, std::size_t max_cells = 1u << 24);

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int nz() const { return nz_; }
  int cell_of(const Vec3& x) const;
  void cell_coords(const Vec3& x, int& cx, int& cy, int& cz) const;
  int index(int cx, int cy, int cz) const { return (cz * ny_ + cy) * nx_ + cx; }
  // Particles of cell c are cell_particles()[cell_start()[c] .. cell_start()[c+1]), ascending.
  const std::vector<std::uint32_t>& cell_start() const { return cell_start_; }
  const std::vector<std::uint32_t>& cell_particles() const { return cell_particles_; }
  const std::vector<std::uint32_t>& particle_cell() const { return particle_cell_; }
  // The particles in tiled cell order: the x-y plane cut into columns of tile x tile cells,
  // column after column (y, then x), each from the bottom up (z, then y, then x inside the
  // column). Neighbours stay within about one layer of a column in memory, however large the
  // cross-section (the plain cell order puts one layer of the whole container between a grain
  // and the grains above it).
  std::vector<std::uint32_t> tiled_order(int tile) const;

 private:
  Vec3 lo_;
  double inv_h_ = 1.0;
  int nx_ = 1, ny_ = 1, nz_ = 1;
  std::vector<std::uint32_t> cell_start_, cell_particles_, particle_cell_;
  CountingSortScratch scratch_;  // working memory of build, kept between builds
};

}  // namespace intrude
