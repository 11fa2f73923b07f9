// Boundary candidate list lookup (binary search on the (particle, body) order).
#include "intrude/boundary/body.hpp"

#include <algorithm>

namespace intrude {

long BoundaryList::find(std::uint32_t p, std::uint32_t b) const {
  std::size_t lo = 0, hi = particle.size();
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (particle[mid] < p || (particle[mid] == p && body[mid] < b))
      lo = mid + 1;
    else
      hi = mid;
  }
  if (lo < particle.size() && particle[lo] == p && body[lo] == b) return static_cast<long>(lo);
  return -1;
}

}  // namespace intrude
