// Which particles each OpenMP thread works on. The particles (in slot order) are cut into blocks
// whose size depends on the particle count only, so that every per-particle sum has one order
// whatever the thread count; thread t runs the blocks [split[t], split[t+1]) in every block loop
// of the step (kick and drift, contacts, reduction), so that it finds its particles in its own
// cache. The split follows the threads' measured speed in the contact loop, one block at a time
// (the two vCPUs of a VM often run at different speeds). Results never depend on the split.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace intrude {

// Below this many items a loop runs on one thread: fork/join would cost more than the work
// (single-collision scenes). Results do not depend on it: every loop is order-independent.
inline constexpr std::size_t kParallelMin = 512;

class BlockSchedule {
 public:
  // Particles per block: a function of n only. Large blocks keep most pairs inside one block (a
  // pair's partner is up to about one layer of cells ahead); n/16 leaves enough blocks to share.
  static std::size_t block_size(std::size_t n) {
    return std::clamp<std::size_t>(n / 16, 512, 16384);
  }
  static std::size_t block_count(std::size_t n) {
    return n ? (n + block_size(n) - 1) / block_size(n) : 0;
  }

  // The blocks [first, last) thread t of nt runs: the measured split when it fits, else an
  // even split (as OpenMP's static schedule).
  void range(std::size_t nblocks, int t, int nt, std::size_t& first, std::size_t& last) const;
  // Time thread t spent in the contact loop this step (s), for the next rebalance.
  void add_busy(int t, double seconds) {
    if (static_cast<std::size_t>(t) < busy_.size()) busy_[static_cast<std::size_t>(t)] += seconds;
  }
  // Called once per force pass by the team of nt threads: sizes the timers to the team, and
  // every kRebalanceSteps passes moves one block from a slower thread to its neighbour when
  // that evens out their measured times (each thread keeps a block).
  void prepare(int nt);
  void rebalance(std::size_t nblocks, int nt);

  const std::vector<std::size_t>& split() const { return split_; }
  void set_split(std::vector<std::size_t> split);

 private:
  std::vector<std::size_t> split_;
  std::vector<double> busy_;  // s in the contact loop per thread since the last rebalance
  std::uint64_t busy_steps_ = 0;
};

}  // namespace intrude
