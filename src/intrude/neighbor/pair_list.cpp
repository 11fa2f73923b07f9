// Verlet half-list construction (cell grid, parallel over particle chunks, deterministic
// output) and tangential-history transfer across rebuilds.
#include "intrude/neighbor/pair_list.hpp"

#include <omp.h>

#include <algorithm>
#include <stdexcept>

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__)
#define INTRUDE_SEARCH_AVX512 1
// GCC 12's AVX-512 headers initialise their undefined vectors from themselves.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#endif

namespace intrude {

namespace {

#ifdef INTRUDE_SEARCH_AVX512
bool search_avx512_available() {
  static const bool available =
      __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl");
  return available;
}

// The partners of grain i among the cell-ordered candidates [s0, s1) of one row of cells,
// eight at a time: the scalar test below lane by lane (d = x_j - x_i, (dx dx + dy dy) + dz dz
// against ((r_i + skin) + r_j)^2, j > i), the kept indices appended at out + m in candidate
// order. out needs 8 entries of room beyond what is kept. Returns the new m.
__attribute__((target("avx512f,avx512vl"))) std::size_t row_partners_avx512(
    const double* cx, const double* cy, const double* cz, const double* cr,
    const std::uint32_t* cells, std::uint32_t s0, std::uint32_t s1, const Vec3& xi, double ri,
    std::uint32_t i, std::uint32_t* out, std::size_t m) {
  const __m512d vx = _mm512_set1_pd(xi.x), vy = _mm512_set1_pd(xi.y), vz = _mm512_set1_pd(xi.z);
  const __m512d vr = _mm512_set1_pd(ri);
  const __m256i vi = _mm256_set1_epi32(static_cast<int>(i));
  for (std::uint32_t s = s0; s < s1; s += 8) {
    const std::uint32_t left = s1 - s;
    const __mmask8 lane = left >= 8 ? __mmask8(0xFF) : static_cast<__mmask8>((1u << left) - 1u);
    const __m512d dx = _mm512_sub_pd(_mm512_maskz_loadu_pd(lane, cx + s), vx);
    const __m512d dy = _mm512_sub_pd(_mm512_maskz_loadu_pd(lane, cy + s), vy);
    const __m512d dz = _mm512_sub_pd(_mm512_maskz_loadu_pd(lane, cz + s), vz);
    const __m512d reach = _mm512_add_pd(vr, _mm512_maskz_loadu_pd(lane, cr + s));
    const __m512d d2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                                     _mm512_mul_pd(dz, dz));
    const __m256i j = _mm256_maskz_loadu_epi32(lane, cells + s);
    const __mmask8 keep =
        _mm512_mask_cmp_pd_mask(lane, d2, _mm512_mul_pd(reach, reach), _CMP_LT_OQ) &
        _mm256_cmpgt_epu32_mask(j, vi);
    // Compressed in a register and stored whole (a compressing store to memory is slow on
    // some CPUs); the lanes past the kept ones are overwritten by the next row.
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + m), _mm256_maskz_compress_epi32(keep, j));
    m += static_cast<std::size_t>(__builtin_popcount(keep));
  }
  return m;
}
#endif

struct SearchInput {
  const CellGrid& grid;
  const std::vector<Vec3>& position;
  const std::vector<double>& radius;
  double skin;
  std::size_t n;                                    // grains (the rest of position are images)
  const std::uint32_t* image_owner;                 // with images
  const double *cell_x, *cell_y, *cell_z, *cell_r;  // cell-ordered copies (vector search)
};

// The partners of grains [lo, hi), ascending per grain, appended to `mine`; their counts at
// count[i + 1].
template <bool kVector>
[[gnu::always_inline]] inline void search_grains(const SearchInput& in, std::size_t lo,
                                                 std::size_t hi, std::vector<std::uint32_t>& local,
                                                 std::uint32_t* count,
                                                 std::vector<std::uint32_t>& mine) {
  const CellGrid& grid = in.grid;
  const auto& start = grid.cell_start();
  const auto& cells = grid.cell_particles();
  const auto& position = in.position;
  const auto& radius = in.radius;
  const std::size_t n = in.n;
  for (std::size_t i = lo; i < hi; ++i) {
    std::size_t m = 0;
    const Vec3 xi = position[i];
    const double ri = radius[i] + in.skin;
    int cx, cy, cz;
    grid.cell_coords(xi, cx, cy, cz);
    // The three cells along x of each of the nine rows are consecutive in the grid, so each
    // row is one range of candidates: nine short loops per grain instead of 27 (with ~2
    // grains per cell, the exit of each loop is a likely misprediction). Same candidates in
    // the same order.
    const int x0 = std::max(cx - 1, 0), x1 = std::min(cx + 1, grid.nx() - 1);
    for (int dz = -1; dz <= 1; ++dz) {
      const int z = cz + dz;
      if (z < 0 || z >= grid.nz()) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        const int y = cy + dy;
        if (y < 0 || y >= grid.ny()) continue;
        const std::uint32_t s0 = start[grid.index(x0, y, z)];
        const std::uint32_t s1 = start[grid.index(x1, y, z) + 1];
        if (local.size() < m + (s1 - s0) + 8) local.resize(2 * (m + (s1 - s0) + 8));
#ifdef INTRUDE_SEARCH_AVX512
        if constexpr (kVector) {
          m = row_partners_avx512(in.cell_x, in.cell_y, in.cell_z, in.cell_r, cells.data(), s0, s1,
                                  xi, ri, static_cast<std::uint32_t>(i), local.data(), m);
          continue;
        }
#endif
        for (std::uint32_t s = s0; s < s1; ++s) {
          const std::uint32_t j = cells[s];
          const double reach = ri + radius[j];
          // An image stands for its owner (j >= n only with images).
          const std::uint32_t pj = j < n ? j : in.image_owner[j - n];
          local[m] = j;
          m += static_cast<std::size_t>((pj > i) & (norm2(position[j] - xi) < reach * reach));
        }
      }
    }
    std::sort(local.begin(), local.begin() + static_cast<long>(m));
    count[i + 1] = static_cast<std::uint32_t>(m);
    mine.insert(mine.end(), local.begin(), local.begin() + static_cast<long>(m));
  }
}

void search_one_by_one(const SearchInput& in, std::size_t lo, std::size_t hi,
                       std::vector<std::uint32_t>& local, std::uint32_t* count,
                       std::vector<std::uint32_t>& mine) {
  search_grains<false>(in, lo, hi, local, count, mine);
}

#ifdef INTRUDE_SEARCH_AVX512
__attribute__((target("avx512f,avx512vl"))) void search_avx512(const SearchInput& in,
                                                               std::size_t lo, std::size_t hi,
                                                               std::vector<std::uint32_t>& local,
                                                               std::uint32_t* count,
                                                               std::vector<std::uint32_t>& mine) {
  search_grains<true>(in, lo, hi, local, count, mine);
}
#endif

}  // namespace

bool vector_pair_search_available() {
#ifdef INTRUDE_SEARCH_AVX512
  return search_avx512_available();
#else
  return false;
#endif
}

long PairList::find(std::uint32_t i, std::uint32_t j) const {
  const auto first = partner.begin() + offset[i];
  const auto last = partner.begin() + offset[i + 1];
  const auto it = std::lower_bound(first, last, j);
  if (it == last || *it != j) return -1;
  return static_cast<long>(it - partner.begin());
}

namespace {

// n_partners: particles plus images (partners may be images). The pairs are sorted by partner,
// stably, so each partner's reverse entries ascend.
void build_reverse(PairList& out, CountingSortScratch& scratch, std::size_t n_partners) {
  counting_sort(out.partner.data(), out.partner.size(), n_partners, out.reverse_offset,
                out.reverse_pair, scratch);
  fill_reverse_slots(out);
}

}  // namespace

void fill_reverse_slots(PairList& list) {
  const std::size_t m = list.reverse_pair.size();
  if (m != list.partner.size())
    throw std::runtime_error("pair list: reverse index of the wrong size");
  list.reverse_slot.resize(m);
  bool in_range = true;
#pragma omp parallel for schedule(static) reduction(&& : in_range) if (m >= 4096)
  for (std::size_t r = 0; r < m; ++r) {
    const std::uint32_t k = list.reverse_pair[r];
    if (k >= m) {
      in_range = false;
      continue;
    }
    list.reverse_slot[k] = static_cast<std::uint32_t>(r);
  }
  if (!in_range) throw std::runtime_error("pair list: reverse index out of range");
}

void build_pair_list(const CellGrid& grid, const std::vector<Vec3>& position,
                     const std::vector<double>& radius, double skin, PairList& out,
                     PairListScratch& scratch, const PeriodicImages* images) {
  const std::size_t n_all = position.size();
  const std::size_t n = images ? n_all - images->size() : n_all;  // grains: only they own pairs
  const std::uint32_t* const image_owner = images ? images->owner.data() : nullptr;
  const auto& cells = grid.cell_particles();
  const int nthreads = n >= 512 ? omp_get_max_threads() : 1;  // small scenes: no fork/join
  auto& chunk_partner = scratch.chunk_partner;
  if (chunk_partner.size() < static_cast<std::size_t>(nthreads)) chunk_partner.resize(nthreads);
  for (auto& c : chunk_partner) c.clear();  // capacity kept; a smaller team leaves some empty
  auto& count = scratch.count;
  count.assign(n + 1, 0);

  bool vector = false;
#ifdef INTRUDE_SEARCH_AVX512
  vector = scratch.vector_search && !images && search_avx512_available();
#endif
  if (vector) {
    scratch.cell_x.resize(n_all), scratch.cell_y.resize(n_all);
    scratch.cell_z.resize(n_all), scratch.cell_r.resize(n_all);
  }
  double* const cell_x = scratch.cell_x.data();
  double* const cell_y = scratch.cell_y.data();
  double* const cell_z = scratch.cell_z.data();
  double* const cell_r = scratch.cell_r.data();

  int team = 1;  // the threads that searched: grain chunk t went to chunk_partner[t]
#pragma omp parallel num_threads(nthreads)
  {
    const int t = omp_get_thread_num();
    const int nt = omp_get_num_threads();
#pragma omp single
    team = nt;
    if (vector) {
#pragma omp for schedule(static)
      for (std::size_t s = 0; s < n_all; ++s) {
        const std::uint32_t j = cells[s];
        cell_x[s] = position[j].x, cell_y[s] = position[j].y, cell_z[s] = position[j].z;
        cell_r[s] = radius[j];
      }
    }
    const std::size_t lo = n * t / nt;
    const std::size_t hi = n * (t + 1) / nt;
    auto& mine = chunk_partner[t];
    mine.clear();
    // Candidates are written unconditionally and kept by advancing the count: whether a grain
    // in a neighbouring cell is a partner is close to random, and a branch per candidate
    // (about 40 per grain) is mispredicted about every other time.
    std::vector<std::uint32_t> local(256);
    const SearchInput in{grid,        position, radius, skin,   n,
                         image_owner, cell_x,   cell_y, cell_z, cell_r};
#ifdef INTRUDE_SEARCH_AVX512
    if (vector)
      search_avx512(in, lo, hi, local, count.data(), mine);
    else
#endif
      search_one_by_one(in, lo, hi, local, count.data(), mine);
  }

  out.offset.resize(n + 1);
  out.offset[0] = 0;
  for (std::size_t i = 0; i < n; ++i) out.offset[i + 1] = out.offset[i] + count[i + 1];
  // Slack, so that a list a few pairs longer than the last still fits the reused buffers.
  const auto grow = [](auto& a, std::size_t size) {
    if (size > a.capacity()) a.reserve(size + size / 4);
  };
  grow(out.partner, out.offset[n]);
  grow(out.spring, out.offset[n]);
  grow(out.reverse_pair, out.offset[n]);
  grow(out.reverse_slot, out.offset[n]);
  out.partner.resize(out.offset[n]);
  out.spring.resize(out.offset[n]);
  // Each thread's chunk goes where its first grain's pairs start (the chunks are consecutive).
#pragma omp parallel for schedule(static) num_threads(nthreads)
  for (int t = 0; t < team; ++t) {
    const auto& c = chunk_partner[static_cast<std::size_t>(t)];
    const std::uint32_t pos =
        out.offset[n * static_cast<std::size_t>(t) / static_cast<std::size_t>(team)];
    std::copy(c.begin(), c.end(), out.partner.begin() + pos);
    std::fill(out.spring.begin() + pos, out.spring.begin() + pos + c.size(), Vec3{});
  }
  build_reverse(out, scratch.sort, n_all);
}

void build_periodic_pair_list(std::vector<Vec3>& position, const std::vector<double>& radius,
                              const Vec3& period, double cell, double skin, CellGrid& grid,
                              PeriodicImages& images, std::vector<Vec3>& position_all,
                              std::vector<double>& radius_all, PairList& out,
                              PairListScratch& scratch) {
  wrap_positions(position, period);
  build_images(position, period, cell, images);
  append_images(position, images, position_all);
  radius_all = radius;
  for (std::uint32_t o : images.owner) radius_all.push_back(radius[o]);
  grid.build(position_all, cell);
  build_pair_list(grid, position_all, radius_all, skin, out, scratch, &images);
}

void build_pair_list_brute_force(const std::vector<Vec3>& position,
                                 const std::vector<double>& radius, double skin, PairList& out) {
  const std::size_t n = position.size();
  out.offset.assign(n + 1, 0);
  out.partner.clear();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const double reach = radius[i] + radius[j] + skin;
      if (norm2(position[j] - position[i]) < reach * reach)
        out.partner.push_back(static_cast<std::uint32_t>(j));
    }
    out.offset[i + 1] = static_cast<std::uint32_t>(out.partner.size());
  }
  out.spring.assign(out.partner.size(), Vec3{});
  CountingSortScratch scratch;
  build_reverse(out, scratch, n);
}

void transfer_springs(const PairList& old, const std::vector<std::uint32_t>& old_of_new,
                      PairList& fresh, const PeriodicImages* old_images,
                      const PeriodicImages* fresh_images) {
  if (old.pairs() == 0) return;
  const std::size_t n = fresh.particles();
  const std::size_t n_old = old.particles();
  const bool periodic = old_images || fresh_images;
  // Pair (a, b) of grains, a < b, in the old list: b itself or one of its images.
  const auto find_old = [&](std::uint32_t a, std::uint32_t b) -> long {
    if (!periodic) return old.find(a, b);
    for (std::uint32_t k = old.offset[a]; k < old.offset[a + 1]; ++k) {
      const std::uint32_t j = old.partner[k];
      if ((old_images ? old_images->grain_of(j, n_old) : j) == b) return static_cast<long>(k);
    }
    return -1;
  };
  if (old_of_new.empty() && !periodic) {
    // Slots unchanged: grain i's old and new partners both ascend, so one merge per grain finds
    // the same pairs as a search per pair (and the orientation is unchanged).
#pragma omp parallel for schedule(static) if (n >= 512)
    for (std::size_t i = 0; i < std::min(n, n_old); ++i) {
      std::uint32_t ko = old.offset[i];
      const std::uint32_t ko_end = old.offset[i + 1];
      for (std::uint32_t k = fresh.offset[i]; k < fresh.offset[i + 1]; ++k) {
        const std::uint32_t j = fresh.partner[k];
        while (ko < ko_end && old.partner[ko] < j) ++ko;
        if (ko == ko_end) break;
        if (old.partner[ko] == j) fresh.spring[k] = old.spring[ko];
      }
    }
    return;
  }
#pragma omp parallel for schedule(static) if (n >= 512)
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t oi = old_of_new.empty() ? static_cast<std::uint32_t>(i) : old_of_new[i];
    for (std::uint32_t k = fresh.offset[i]; k < fresh.offset[i + 1]; ++k) {
      const std::uint32_t j =
          fresh_images ? fresh_images->grain_of(fresh.partner[k], n) : fresh.partner[k];
      const std::uint32_t oj = old_of_new.empty() ? j : old_of_new[j];
      const long ok = oi < oj ? find_old(oi, oj) : find_old(oj, oi);
      if (ok < 0) continue;
      // The spring is a vector in the world frame: the pair's orientation (i->j) is what the
      // sign refers to. If the slot order flipped, the pair's "i" is the other particle now.
      fresh.spring[k] = oi < oj ? old.spring[ok] : -old.spring[ok];
    }
  }
}

}  // namespace intrude

#ifdef INTRUDE_SEARCH_AVX512
#pragma GCC diagnostic pop
#endif
