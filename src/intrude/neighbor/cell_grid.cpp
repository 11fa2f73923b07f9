// Cell grid construction by counting sort (stable: particles ascend within a cell).
#include "intrude/neighbor/cell_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace intrude {

namespace {
constexpr std::size_t kParallelMin = 4096;  // smaller grids: no fork and join
}  // namespace

void CellGrid::build(const std::vector<Vec3>& position, double cell_size, std::size_t max_cells) {
  const std::size_t n = position.size();
  double lx = std::numeric_limits<double>::max(), ly = lx, lz = lx;
  double hx = -lx, hy = -lx, hz = -lx;
#pragma omp parallel for schedule(static) reduction(min           \
                                                    : lx, ly, lz) \
    reduction(max                                                 \
              : hx, hy, hz) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& x = position[i];
    lx = std::min(lx, x.x), ly = std::min(ly, x.y), lz = std::min(lz, x.z);
    hx = std::max(hx, x.x), hy = std::max(hy, x.y), hz = std::max(hz, x.z);
  }
  Vec3 lo{lx, ly, lz}, hi{hx, hy, hz};
  if (n == 0) lo = hi = {};
  double h = cell_size;
  for (;;) {
    nx_ = std::max(1, static_cast<int>(std::floor((hi.x - lo.x) / h)) + 1);
    ny_ = std::max(1, static_cast<int>(std::floor((hi.y - lo.y) / h)) + 1);
    nz_ = std::max(1, static_cast<int>(std::floor((hi.z - lo.z) / h)) + 1);
    if (static_cast<double>(nx_) * ny_ * nz_ <= static_cast<double>(max_cells)) break;
    h *= 1.5;
  }
  lo_ = lo;
  inv_h_ = 1.0 / h;
  const std::size_t ncell = static_cast<std::size_t>(nx_) * ny_ * nz_;
  particle_cell_.resize(n);
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i)
    particle_cell_[i] = static_cast<std::uint32_t>(cell_of(position[i]));
  counting_sort(particle_cell_.data(), n, ncell, cell_start_, cell_particles_, scratch_,
                kParallelMin);
}

std::vector<std::uint32_t> CellGrid::tiled_order(int tile) const {
  std::vector<std::uint32_t> order;
  order.reserve(cell_particles_.size());
  tile = std::max(tile, 1);
  for (int ty = 0; ty < ny_; ty += tile)
    for (int tx = 0; tx < nx_; tx += tile)
      for (int cz = 0; cz < nz_; ++cz)
        for (int cy = ty; cy < std::min(ny_, ty + tile); ++cy)
          for (int cx = tx; cx < std::min(nx_, tx + tile); ++cx) {
            const auto c = static_cast<std::size_t>(index(cx, cy, cz));
            order.insert(order.end(), cell_particles_.begin() + cell_start_[c],
                         cell_particles_.begin() + cell_start_[c + 1]);
          }
  return order;
}

void CellGrid::cell_coords(const Vec3& x, int& cx, int& cy, int& cz) const {
  cx = std::clamp(static_cast<int>((x.x - lo_.x) * inv_h_), 0, nx_ - 1);
  cy = std::clamp(static_cast<int>((x.y - lo_.y) * inv_h_), 0, ny_ - 1);
  cz = std::clamp(static_cast<int>((x.z - lo_.z) * inv_h_), 0, nz_ - 1);
}

int CellGrid::cell_of(const Vec3& x) const {
  int cx, cy, cz;
  cell_coords(x, cx, cy, cz);
  return index(cx, cy, cz);
}

}  // namespace intrude
