// The engine's thread team: the load-balancing rule for the contiguous blocks of each pass.
//
// rebalance_blocks takes block boundaries b_0 = 0 < b_1 < ... < b_T = n and each block's
// measured busy time tau_k, assumes a uniform cost density tau_k / (b_{k+1} - b_k) inside each
// block, and moves every inner boundary half-way to where the cumulative cost reaches k/T of
// the total. Expected values below follow from that rule by hand.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "detail/team.hpp"

using segmix::dem::detail::rebalance_blocks;
using segmix::dem::detail::Team;

TEST(DemTeam, BoundaryMovesHalfWayToEqualCost) {
  // Block 0 costs 3 over 100 items, block 1 costs 1: equal halves (2 each) at item 200/3;
  // half-way from 100 gives 83.33 -> 83.
  std::array<std::int64_t, 3> b{0, 100, 200};
  const std::array<double, 2> busy{3.0, 1.0};
  rebalance_blocks(b, busy);
  EXPECT_EQ(b[0], 0);
  EXPECT_EQ(b[1], 83);
  EXPECT_EQ(b[2], 200);
}

TEST(DemTeam, RepeatedRebalancingConvergesToTheCostSplit) {
  // A true cost density of 3 per item below 500 and 1 above (n = 1000): equal cost (1000 each)
  // at 333.3. The rule stops once the busier block is within 2 % of the mean, i.e. within
  // 20 / 3 items of 333.3 here.
  std::vector<std::int64_t> b{0, 500, 1000};
  auto cost = [](std::int64_t lo, std::int64_t hi) {
    double c = 0.0;
    for (std::int64_t i = lo; i < hi; ++i) c += i < 500 ? 3.0 : 1.0;
    return c;
  };
  for (int round = 0; round < 30; ++round) {
    const std::array<double, 2> busy{cost(b[0], b[1]), cost(b[1], b[2])};
    rebalance_blocks(b, busy);
  }
  EXPECT_LT(std::max(cost(b[0], b[1]), cost(b[1], b[2])), 1.02 * 1000.0);
  EXPECT_NEAR(static_cast<double>(b[1]), 1000.0 / 3.0, 20.0 / 3.0);
}

TEST(DemTeam, BalancedOrDegenerateInputIsLeftAlone) {
  std::array<std::int64_t, 4> b{0, 10, 20, 30};
  rebalance_blocks(b, std::array<double, 3>{1.0, 1.01, 0.99});  // within 2 % of the mean
  EXPECT_EQ(b, (std::array<std::int64_t, 4>{0, 10, 20, 30}));
  rebalance_blocks(b, std::array<double, 3>{0.0, 0.0, 0.0});  // nothing measured
  EXPECT_EQ(b, (std::array<std::int64_t, 4>{0, 10, 20, 30}));
}

TEST(DemTeam, EveryBlockKeepsAtLeastOneItem) {
  // All the cost in the last block: the inner boundaries crowd towards it but stay ordered.
  std::array<std::int64_t, 4> b{0, 1, 2, 3};
  rebalance_blocks(b, std::array<double, 3>{0.0, 0.0, 9.0});
  EXPECT_EQ(b, (std::array<std::int64_t, 4>{0, 1, 2, 3}));
  std::array<std::int64_t, 4> c{0, 40, 80, 120};
  rebalance_blocks(c, std::array<double, 3>{1e-9, 1e-9, 9.0});
  EXPECT_LT(c[1], c[2]);
  EXPECT_LT(c[2], c[3]);
  EXPECT_GT(c[1], 0);
}

TEST(DemTeam, RunGivesEveryMemberItsIndexAndTheBarrierOrdersThePhases) {
  // Phase 1 writes slot t, the barrier, phase 2 reads the neighbour's slot.
  Team team(3);
  std::array<int, 3> written{};
  std::array<int, 3> seen{};
  for (int round = 1; round <= 200; ++round) {
    auto job = [&](int t) {
      written[static_cast<std::size_t>(t)] = round * 10 + t;
      team.barrier();
      seen[static_cast<std::size_t>(t)] = written[static_cast<std::size_t>((t + 1) % 3)];
    };
    team.run(job);
    for (int t = 0; t < 3; ++t)
      ASSERT_EQ(seen[static_cast<std::size_t>(t)], round * 10 + (t + 1) % 3);
  }
}
