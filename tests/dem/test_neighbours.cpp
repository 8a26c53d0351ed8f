// The neighbour search's cell grid (include/segmix/dem/neighbours.hpp), in either order:
//   - every two points closer than the grid's minimum side a lie in adjacent cells (the cell of
//     one is among the cells for_each_adjacent visits around the other's), across the periodic
//     x and z boundaries too;
//   - an interior cell has 27 distinct neighbours, itself included;
//   - compose and the visit agree with the documented index: y slowest,
//     (i_y n_z + i_z) n_x + i_x; x slowest, (i_x n_y + i_y) n_z + i_z; the visit is in
//     increasing index order away from the periodic wrap;
//   - the half Verlet list a rebuild makes is the brute-force one, in either order and with
//     either kernel of the candidate test (below).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "detail/team.hpp"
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

// The half Verlet list against the brute-force one: for a random bed (radii 1-2.2 mm, the skin
// 0.4 mm, positions up to the periodic faces in x and z), Neighbours::rebuild lists for each
// row i exactly the j > i with |wrap(x_i - x_j)| < r_i + r_j + skin (minimum image, as
// PeriodicBox::branch), in either cell order (y slowest in a 35 x 35 mm box, x slowest in a
// 150 x 35 mm one) and with either kernel of the candidate test (scalar, and AVX-512 where the
// CPU has it), and the two kernels give the same entries in the same order.
namespace {

Particles random_bed(double l, double w, double h, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(0.0, l), uy(0.0, h), uz(0.0, w), ur(1e-3, 2.2e-3);
  Particles p;
  for (int k = 0; k < n; ++k) p.add(ux(rng), uy(rng), uz(rng), ur(rng), 2500.0, k % 2, k);
  return p;
}

// The list of p's rebuild, p re-sorted by cell into `sorted`, and the cell order it chose.
NeighbourList built(Particles p, const PeriodicBox& box, PairKernel kernel, Particles& sorted,
                    CellOrder& order) {
  Neighbours nb(4e-4);
  detail::Team team(1);
  const std::int64_t split[2] = {0, static_cast<std::int64_t>(p.size())};
  nb.rebuild(p, box, team, split, {}, kernel);
  sorted = p;
  order = nb.order();
  return nb.list();
}

}  // namespace

TEST(DemNeighbourList, IsTheBruteForceHalfListInEitherOrderWithEitherKernel) {
  struct Bed {
    double l, w;
    CellOrder order;
  };
  for (const Bed bed :
       {Bed{0.035, 0.035, CellOrder::y_slowest}, Bed{0.15, 0.035, CellOrder::x_slowest}}) {
    const PeriodicBox box(bed.l, bed.w);
    const double skin = 4e-4;
    // 1,500 particles per 35 mm of length: as many spheres' volume as the box's, at random
    const Particles p0 = random_bed(bed.l, bed.w, 0.02, static_cast<int>(1500 * bed.l / 0.035), 7);
    std::vector<PairKernel> kernels = {PairKernel::scalar};
    if (avx512_available()) kernels.push_back(PairKernel::avx512);
    std::vector<NeighbourList> lists;
    for (const PairKernel kernel : kernels) {
      Particles p;
      CellOrder order{};
      const NeighbourList list = built(p0, box, kernel, p, order);
      EXPECT_EQ(order, bed.order);
      const std::size_t n = p.size();
      ASSERT_EQ(list.offset.size(), n + 1);
      std::size_t entries = 0;
      for (std::size_t i = 0; i < n; ++i) {
        std::set<std::int32_t> expected, got;
        for (std::size_t j = i + 1; j < n; ++j)
          if (spheres_touch(box.branch(p.x[i], p.y[i], p.z[i], p.x[j], p.y[j], p.z[j]),
                            p.radius[i] + p.radius[j] + skin))
            expected.insert(static_cast<std::int32_t>(j));
        for (std::int64_t e = list.offset[i]; e < list.offset[i + 1]; ++e)
          got.insert(list.neighbour[static_cast<std::size_t>(e)]);
        ASSERT_EQ(got, expected) << "row " << i;
        ASSERT_EQ(static_cast<std::int64_t>(got.size()), list.offset[i + 1] - list.offset[i])
            << "row " << i << " lists a neighbour twice";
        entries += expected.size();
      }
      EXPECT_GT(entries, n);  // dense enough to test: more than one candidate per particle
      lists.push_back(list);
    }
    for (std::size_t k = 1; k < lists.size(); ++k) {
      EXPECT_EQ(lists[k].offset, lists[0].offset);
      EXPECT_EQ(lists[k].neighbour, lists[0].neighbour);
    }
  }
}
