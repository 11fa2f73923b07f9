// BlockSchedule: which blocks each thread runs, and how the split follows measured speed.
#include "intrude/sim/block_schedule.hpp"

#include <gtest/gtest.h>

namespace intrude {
namespace {

// The block size depends on n only, and the blocks cover every particle once.
TEST(BlockSchedule, BlocksCoverTheParticles) {
  for (std::size_t n : {0ul, 1ul, 511ul, 512ul, 5093ul, 106570ul, 1000000ul}) {
    const std::size_t b = BlockSchedule::block_size(n), nb = BlockSchedule::block_count(n);
    EXPECT_GE(b, 512u);
    EXPECT_LE(b, 16384u);
    EXPECT_GE(nb * b, n);
    if (nb) {
      EXPECT_LT((nb - 1) * b, n);
    }
  }
}

// Without a measured split, thread ranges are an even, contiguous cover of the blocks.
TEST(BlockSchedule, EvenSplitCoversEveryBlockOnce) {
  const BlockSchedule s;
  for (int nt : {1, 2, 3, 7})
    for (std::size_t nblocks : {1ul, 2ul, 16ul, 33ul}) {
      std::size_t expect_first = 0;
      for (int t = 0; t < nt; ++t) {
        std::size_t first, last;
        s.range(nblocks, t, nt, first, last);
        EXPECT_EQ(first, expect_first);
        EXPECT_LE(first, last);
        expect_first = last;
      }
      EXPECT_EQ(expect_first, nblocks);
    }
}

// A thread that is slower per block gives blocks to its neighbour, one per rebalance period,
// but always keeps one; a split of another size is replaced by the even one.
TEST(BlockSchedule, SplitFollowsTheFasterThread) {
  BlockSchedule s;
  const std::size_t nblocks = 16;
  s.prepare(2);
  s.rebalance(nblocks, 2);  // no split yet: the even one
  ASSERT_EQ(s.split(), (std::vector<std::size_t>{0, 8, 16}));
  for (int round = 0; round < 40; ++round)
    for (int pass = 0; pass < 20; ++pass) {
      s.add_busy(0, 3.0e-3);  // thread 0 three times slower per block than thread 1
      s.add_busy(1, 1.0e-3);
      s.rebalance(nblocks, 2);
    }
  EXPECT_LT(s.split()[1], 8u);
  EXPECT_GE(s.split()[1], 1u);
  std::size_t first, last;
  s.range(nblocks, 0, 2, first, last);
  EXPECT_EQ(first, 0u);
  EXPECT_EQ(last, s.split()[1]);
  s.range(nblocks + 1, 0, 2, first, last);  // the split does not fit: even
  EXPECT_EQ(last, (nblocks + 1) / 2);
}

// Near-equal times stay: moving a block would leave the threads further apart.
TEST(BlockSchedule, BalancedThreadsKeepTheSplit) {
  BlockSchedule s;
  s.set_split({0, 5, 16});
  for (int pass = 0; pass < 100; ++pass) {
    s.add_busy(0, 5.5e-3);  // 1.1 ms per block on 5 blocks
    s.add_busy(1, 5.0e-3);  // 0.45 ms per block on 11
    s.rebalance(16, 2);
  }
  EXPECT_EQ(s.split(), (std::vector<std::size_t>{0, 5, 16}));
}

}  // namespace
}  // namespace intrude
