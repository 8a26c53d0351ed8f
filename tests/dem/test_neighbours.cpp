// The neighbour search's cell grid (include/segmix/dem/neighbours.hpp), in either order:
//   - every two points closer than the grid's minimum side a lie in adjacent cells (the cell of
//     one is among the cells for_each_adjacent visits around the other's), across the periodic
//     x and z boundaries too;
//   - an interior cell has 27 distinct neighbours, itself included;
//   - compose and the visit agree with the documented index: y slowest,
//     (i_y n_z + i_z) n_x + i_x; x slowest, (i_x n_y + i_y) n_z + i_z; the visit is in
//     increasing index order away from the periodic wrap.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "segmix/dem/neighbours.hpp"

using namespace segmix::dem;

namespace {

std::vector<int> adjacent(const CellGrid& g, int cell) {
  std::vector<int> out;
  g.for_each_adjacent(cell, [&](int c) { out.push_back(c); });
  return out;
}

}  // namespace

TEST(DemCellGrid, PointsCloserThanTheSideAreInAdjacentCellsInEitherOrder) {
  const double l = 0.06, w = 0.02, y_lo = 0.001, y_hi = 0.019, a = 0.0043;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (CellOrder order : {CellOrder::y_slowest, CellOrder::x_slowest}) {
    const CellGrid g(l, w, y_lo, y_hi, a, order);
    ASSERT_GE(g.csx, a);
    ASSERT_GE(g.csy, a);
    ASSERT_GE(g.csz, a);
    int checked = 0;
    for (int trial = 0; trial < 20000; ++trial) {
      const double x = l * u(rng), y = y_lo + (y_hi - y_lo) * u(rng), z = w * u(rng);
      // a second point within a of the first, wrapped into the box in x and z
      const double th = std::acos(2 * u(rng) - 1), ph = 2 * M_PI * u(rng), d = a * u(rng);
      double x2 = x + d * std::sin(th) * std::cos(ph), y2 = y + d * std::cos(th);
      double z2 = z + d * std::sin(th) * std::sin(ph);
      if (y2 < y_lo || y2 > y_hi) continue;
      x2 = x2 < 0 ? x2 + l : (x2 >= l ? x2 - l : x2);
      z2 = z2 < 0 ? z2 + w : (z2 >= w ? z2 - w : z2);
      const std::vector<int> around = adjacent(g, g.index(x, y, z));
      const int other = g.index(x2, y2, z2);
      EXPECT_NE(std::find(around.begin(), around.end(), other), around.end())
          << "order " << static_cast<int>(order) << " at (" << x << ", " << y << ", " << z << ")";
      ++checked;
    }
    EXPECT_GT(checked, 15000);
  }
}

TEST(DemCellGrid, InteriorCellsHaveDistinctNeighboursInIndexOrder) {
  for (CellOrder order : {CellOrder::y_slowest, CellOrder::x_slowest}) {
    const CellGrid g(0.1, 0.05, 0.0, 0.04, 0.005, order);
    const int ix = g.nx / 2, iy = g.ny / 2, iz = g.nz / 2;
    const int cell = g.compose(ix, iy, iz);
    const int expected_index =
        order == CellOrder::y_slowest ? (iy * g.nz + iz) * g.nx + ix : (ix * g.ny + iy) * g.nz + iz;
    EXPECT_EQ(cell, expected_index);
    EXPECT_EQ(g.index((ix + 0.5) * g.csx, (iy + 0.5) * g.csy, (iz + 0.5) * g.csz), cell);
    const std::vector<int> around = adjacent(g, cell);
    EXPECT_EQ(around.size(), 27u);
    EXPECT_EQ(std::set<int>(around.begin(), around.end()).size(), around.size());
    EXPECT_TRUE(std::is_sorted(around.begin(), around.end()));
  }
}
