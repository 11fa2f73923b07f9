// Half Verlet list (pairs i < j within r_i + r_j + skin) in CSR form, with the tangential spring
// of each pair stored beside it, and a reverse index so forces computed once per pair can be
// summed per particle in a fixed order (results independent of the thread count).
#pragma once

#include <cstdint>
#include <vector>

#include "intrude/core/vec3.hpp"
#include "intrude/neighbor/cell_grid.hpp"
#include "intrude/neighbor/counting_sort.hpp"
#include "intrude/neighbor/periodic_images.hpp"

namespace intrude {

struct PairList {
  std::vector<std::uint32_t> offset;   // size N+1: pairs of i are [offset[i], offset[i+1])
  std::vector<std::uint32_t> partner;  // j > i, ascending within each i
  std::vector<Vec3> spring;            // tangential spring per pair, m (zero when not touching)
  // size N+1 (N + images + 1 with periodic images): entries where the particle is the partner
  std::vector<std::uint32_t> reverse_offset;
  std::vector<std::uint32_t> reverse_pair;  // pair indices, ascending
  std::vector<std::uint32_t>
      reverse_slot;  // inverse of reverse_pair: pair k is entry reverse_slot[k]

  std::size_t pairs() const { return partner.size(); }
  std::size_t particles() const { return offset.empty() ? 0 : offset.size() - 1; }
  // Index of pair (i, j) with i < j, or -1.
  long find(std::uint32_t i, std::uint32_t j) const;
};

// Calls fn(i, j, k, d, dist, overlap) for every pair k = (i, j) of the list whose spheres
// overlap, in list order: d = x_i - x_j, dist = |d|, overlap = r_i + r_j - dist > 0.
template <class Fn>
void for_each_overlap(const PairList& list, const std::vector<Vec3>& position,
                      const std::vector<double>& radius, Fn&& fn) {
  for (std::size_t i = 0; i + 1 < list.offset.size(); ++i)
    for (std::uint32_t k = list.offset[i]; k < list.offset[i + 1]; ++k) {
      const std::uint32_t j = list.partner[k];
      const Vec3 d = position[i] - position[j];
      const double dist = norm(d);
      const double overlap = radius[i] + radius[j] - dist;
      if (overlap > 0.0) fn(i, j, k, d, dist, overlap);
    }
}

// Working memory of build_pair_list, kept between builds: the threads' partner buffers then
// need no fresh pages (page faults from two threads at once are serialised by the kernel; at
// 107 k grains on 2 threads the neighbour stage measured 0.28 s per 300 steps with kept
// buffers, 0.34 s with new ones; docs/performance.md).
struct PairListScratch {
  std::vector<std::vector<std::uint32_t>> chunk_partner;  // per thread
  std::vector<std::uint32_t> count;
  CountingSortScratch sort;  // the reverse index
  // The positions and radii in the grid's cell order (x, y, z, r as separate arrays), so that
  // the candidates of a row of cells are consecutive and are tested eight at a time (AVX-512).
  std::vector<double> cell_x, cell_y, cell_z, cell_r;
  // false: the candidates one by one (the reference the vector search is tested against; also
  // the path of CPUs without AVX-512, sanitizer builds and periodic worlds).
  bool vector_search = true;
};

// True when build_pair_list tests candidates eight at a time here (AVX-512 F and VL, not a
// sanitizer build), checked once.
bool vector_pair_search_available();

// Builds the list from a grid built over the same positions; cell size >= 2 r_max + skin.
// Springs are zero. Every array of `out` is overwritten; their capacities are reused and grown
// with 25 % slack (World passes in the list before last: fresh pages are slow, see rebuild).
// With `images`, position and radius hold the grains followed by their images (image g at
// index n + g copies grain images->owner[g]): only grains own pairs, and grain i pairs with an
// image of grain j only when j > i, so that each pair of grains is listed once (the period
// must exceed twice the reach, then a pair has one image within reach at most).
void build_pair_list(const CellGrid& grid, const std::vector<Vec3>& position,
                     const std::vector<double>& radius, double skin, PairList& out,
                     PairListScratch& scratch, const PeriodicImages* images = nullptr);
inline void build_pair_list(const CellGrid& grid, const std::vector<Vec3>& position,
                            const std::vector<double>& radius, double skin, PairList& out) {
  PairListScratch scratch;
  build_pair_list(grid, position, radius, skin, out, scratch);
}

// The list of a periodic box: positions are wrapped into it, the images within `cell` of its
// faces built (`images`), the grid built over grains and images (`position_all`, `radius_all`:
// grains first), and the list over those. cell >= 2 r_max + skin.
void build_periodic_pair_list(std::vector<Vec3>& position, const std::vector<double>& radius,
                              const Vec3& period, double cell, double skin, CellGrid& grid,
                              PeriodicImages& images, std::vector<Vec3>& position_all,
                              std::vector<double>& radius_all, PairList& out,
                              PairListScratch& scratch);

// Recomputes reverse_slot from reverse_pair (after reading a list that does not store it).
void fill_reverse_slots(PairList& list);

// Brute-force O(N^2) reference, for tests.
void build_pair_list_brute_force(const std::vector<Vec3>& position,
                                 const std::vector<double>& radius, double skin, PairList& out);

// Copies springs from `old` into `fresh`, matching pairs by identity. old_of_new[k] is the slot
// the particle now in slot k had when `old` was built (identity if nothing was reordered).
// With periodic images, the images each list was built with: a partner that is an image
// stands for its owner (a pair keeps its spring when it crosses a face).
void transfer_springs(const PairList& old, const std::vector<std::uint32_t>& old_of_new,
                      PairList& fresh, const PeriodicImages* old_images = nullptr,
                      const PeriodicImages* fresh_images = nullptr);

}  // namespace intrude
