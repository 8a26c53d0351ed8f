// The engine's thread team: the load-balancing rule for the contiguous blocks of each pass,
// and the publish/wait pair that orders the members of a multi-step region.
//
// rebalance_blocks takes block boundaries b_0 = 0 < b_1 < ... < b_T = n and each block's
// measured busy time tau_k, assumes a uniform cost density tau_k / (b_{k+1} - b_k) inside each
// block, and moves every inner boundary half-way to where the cumulative cost reaches k/T of
// the total. Expected values below follow from that rule by hand.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <vector>

#include "detail/team.hpp"

using segmix::dem::detail::DependencyRuns;
using segmix::dem::detail::rebalance_blocks;
using segmix::dem::detail::split_dependency_runs;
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

TEST(DemTeam, PublishedProgressOrdersTheMembersWithoutABarrier) {
  // A ring of 3 members over 200 rounds: in round r member t writes its slot of parity r,
  // publishes r, waits until member t+1 has published r and reads t+1's slot, which must hold
  // t+1's round-r value (publish/wait_at_least is a release/acquire pair). Before the next
  // round it waits until member t-1 has published r too: t-1 has then finished reading round
  // r-1, the slot that round r+1 overwrites.
  Team team(3);
  std::array<std::atomic<std::uint32_t>, 3> progress{};
  std::array<std::array<int, 3>, 2> written{};
  std::array<int, 3> mismatches{};
  auto job = [&](int t) {
    const auto me = static_cast<std::size_t>(t), next = static_cast<std::size_t>((t + 1) % 3);
    const auto prev = static_cast<std::size_t>((t + 2) % 3);
    for (std::uint32_t round = 1; round <= 200; ++round) {
      written[round & 1u][me] = static_cast<int>(round) * 10 + t;
      Team::publish(progress[me], round);
      team.wait_at_least(progress[next], round);
      if (written[round & 1u][next] != static_cast<int>(round) * 10 + (t + 1) % 3) ++mismatches[me];
      team.wait_at_least(progress[prev], round);
    }
  };
  team.run(job);
  EXPECT_EQ(mismatches, (std::array<int, 3>{0, 0, 0}));
  for (const auto& p : progress) EXPECT_EQ(p.load(), 200u);
  EXPECT_EQ(team.wait_at_least(progress[0], 200), 0.0);  // already there: no wait, no clock
}

// split_dependency_runs: the dependent items of [b, e) as runs, runs closer than min_gap
// merged, the free runs their complement; both in increasing order, together covering [b, e).
TEST(DemTeam, DependencyRunsCoverTheBlockAndMergeCloseRuns) {
  using Runs = std::vector<std::pair<std::int64_t, std::int64_t>>;
  DependencyRuns r;
  // a block [100, 200) whose first 10 and last 20 items depend (x slowest: both ends)
  split_dependency_runs(
      100, 200, [](std::int64_t i) { return i < 110 || i >= 180; }, 8, r);
  EXPECT_EQ(r.dependent, (Runs{{100, 110}, {180, 200}}));
  EXPECT_EQ(r.free, (Runs{{110, 180}}));
  // two dependent items 5 apart (gap 4 < 8) merge into one run, 20 apart do not
  split_dependency_runs(
      0, 100, [](std::int64_t i) { return i == 30 || i == 35 || i == 55; }, 8, r);
  EXPECT_EQ(r.dependent, (Runs{{30, 36}, {55, 56}}));
  EXPECT_EQ(r.free, (Runs{{0, 30}, {36, 55}, {56, 100}}));
  // none, and all
  split_dependency_runs(
      0, 50, [](std::int64_t) { return false; }, 8, r);
  EXPECT_TRUE(r.dependent.empty());
  EXPECT_EQ(r.free, (Runs{{0, 50}}));
  split_dependency_runs(
      0, 50, [](std::int64_t) { return true; }, 8, r);
  EXPECT_EQ(r.dependent, (Runs{{0, 50}}));
  EXPECT_TRUE(r.free.empty());
}
