// Stable counting sort of items by small integer keys, in parallel and with the same result
// for any number of threads: the grid's cell lists and the pair list's reverse index.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace intrude {

struct CountingSortScratch {
  std::vector<std::uint32_t> count;  // per thread and key (thread-major)
};

// Items 0..m-1 with keys key[item] < nkeys: afterwards the items of key c are
// sorted[offset[c] .. offset[c + 1]), ascending. offset gets nkeys + 1 entries, sorted m.
// Runs on the current OpenMP team size when m >= parallel_min, else on one thread.
void counting_sort(const std::uint32_t* key, std::size_t m, std::size_t nkeys,
                   std::vector<std::uint32_t>& offset, std::vector<std::uint32_t>& sorted,
                   CountingSortScratch& scratch, std::size_t parallel_min = 4096);

}  // namespace intrude
