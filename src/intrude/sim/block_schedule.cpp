#include "intrude/sim/block_schedule.hpp"

#include <utility>

namespace intrude {

void BlockSchedule::range(std::size_t nblocks, int t, int nt, std::size_t& first,
                          std::size_t& last) const {
  if (split_.size() == static_cast<std::size_t>(nt) + 1 && split_.back() == nblocks) {
    first = split_[static_cast<std::size_t>(t)];
    last = split_[static_cast<std::size_t>(t) + 1];
  } else {
    first = nblocks * static_cast<std::size_t>(t) / static_cast<std::size_t>(nt);
    last = nblocks * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(nt);
  }
}

void BlockSchedule::prepare(int nt) {
  if (busy_.size() != static_cast<std::size_t>(nt)) busy_.assign(static_cast<std::size_t>(nt), 0.0);
}

void BlockSchedule::rebalance(std::size_t nblocks, int nt) {
  constexpr std::uint64_t kRebalanceSteps = 20;
  const auto unt = static_cast<std::size_t>(nt);
  if (split_.size() != unt + 1 || split_.back() != nblocks) {
    split_.resize(unt + 1);
    for (std::size_t t = 0; t <= unt; ++t) split_[t] = nblocks * t / unt;
    busy_.assign(unt, 0.0);
    busy_steps_ = 0;
    return;
  }
  if (++busy_steps_ < kRebalanceSteps) return;
  for (std::size_t t = 0; t + 1 < unt; ++t) {
    const std::size_t na = split_[t + 1] - split_[t];
    const std::size_t nb = split_[t + 2] - split_[t + 1];
    const double a = busy_[t], b = busy_[t + 1];
    // One block from the slower to the faster side, at their measured times per block.
    if (a > b && na > 1) {
      const double per = a / static_cast<double>(na);
      if (a - per > b + b / static_cast<double>(nb)) --split_[t + 1];
    } else if (b > a && nb > 1) {
      const double per = b / static_cast<double>(nb);
      if (b - per > a + a / static_cast<double>(na)) ++split_[t + 1];
    }
  }
  busy_.assign(unt, 0.0);
  busy_steps_ = 0;
}

void BlockSchedule::set_split(std::vector<std::size_t> split) {
  split_ = std::move(split);
  busy_.assign(split_.empty() ? 0 : split_.size() - 1, 0.0);
  busy_steps_ = 0;
}

}  // namespace intrude
