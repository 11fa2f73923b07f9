// Each thread counts the keys of one contiguous range of items, the counts become start
// positions (per key: the threads in order, so items stay ascending within a key), and each
// thread places its range. With one thread this is the plain serial counting sort.
#include "intrude/neighbor/counting_sort.hpp"

#include <omp.h>

namespace intrude {

void counting_sort(const std::uint32_t* key, std::size_t m, std::size_t nkeys,
                   std::vector<std::uint32_t>& offset, std::vector<std::uint32_t>& sorted,
                   CountingSortScratch& scratch, std::size_t parallel_min) {
  const int nt = m >= parallel_min ? omp_get_max_threads() : 1;
  auto& count = scratch.count;
  count.assign(static_cast<std::size_t>(nt) * nkeys, 0);
  offset.resize(nkeys + 1);
  sorted.resize(m);
#pragma omp parallel num_threads(nt)
  {
    // The team OpenMP gave (fewer than nt when nested, say): the ranges are cut for it.
    const auto team = static_cast<std::size_t>(omp_get_num_threads());
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t lo = m * t / team, hi = m * (t + 1) / team;
    std::uint32_t* const mine = count.data() + t * nkeys;
    for (std::size_t q = lo; q < hi; ++q) ++mine[key[q]];
#pragma omp barrier
      // Per key: its total, then each thread's start within the key (relative).
#pragma omp for schedule(static)
    for (std::size_t c = 0; c < nkeys; ++c) {
      std::uint32_t sum = 0;
      for (std::size_t u = 0; u < team; ++u) {
        const std::uint32_t k = count[u * nkeys + c];
        count[u * nkeys + c] = sum;
        sum += k;
      }
      offset[c + 1] = sum;
    }
#pragma omp single
    {
      offset[0] = 0;
      for (std::size_t c = 0; c < nkeys; ++c) offset[c + 1] += offset[c];
    }
    for (std::size_t q = lo; q < hi; ++q) {
      const std::uint32_t c = key[q];
      sorted[offset[c] + mine[c]++] = static_cast<std::uint32_t>(q);
    }
  }
}

}  // namespace intrude
