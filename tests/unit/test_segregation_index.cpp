// The segregation index yR (include/segmix/physics/segregation_index.hpp):
//   yR = (yR_bar - h/2)/(h/4),  yR_bar = sum y c / sum c.
// Exact values on N = 40 cells of a bed of height h = 25 mm: a uniform c gives 0; the rising
// species filling the top half (c = 1 there, 0 below) gives yR_bar = 3h/4, i.e. 1; the bottom
// half gives -1; a linear c = y/h on the cell centres gives yR_bar / h = sum (i+1/2)^2 /
// (N sum (i+1/2)) = (4 N^2 - 1) / (6 N^2), i.e. yR = 2/3 - 2/(3 N^2) (2/3 in the continuum).
// No rising species: NaN. The 1D solver's wrapper uses the same moments.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "segmix/numerics/segregation_diffusion_1d.hpp"
#include "segmix/physics/segregation_index.hpp"

using segmix::physics::RisingMoments;
using segmix::physics::segregation_index;

namespace {
constexpr int kCells = 40;
constexpr double kHeight = 0.025;
double centre(int i) { return (i + 0.5) * kHeight / kCells; }
}  // namespace

TEST(SegregationIndex, MixedSegregatedAndInvertedBeds) {
  RisingMoments mixed, top, bottom;
  for (int i = 0; i < kCells; ++i) {
    mixed.add(centre(i), 0.5);
    top.add(centre(i), i >= kCells / 2 ? 1.0 : 0.0);
    bottom.add(centre(i), i < kCells / 2 ? 1.0 : 0.0);
  }
  EXPECT_NEAR(segregation_index(mixed, kHeight), 0.0, 1e-13);
  EXPECT_NEAR(segregation_index(top, kHeight), 1.0, 1e-13);
  EXPECT_NEAR(segregation_index(bottom, kHeight), -1.0, 1e-13);
}

TEST(SegregationIndex, LinearProfileMatchesTheDiscreteClosedForm) {
  RisingMoments m;
  for (int i = 0; i < kCells; ++i) m.add(centre(i), centre(i) / kHeight);
  // yR_bar/h = sum (i+1/2)^2 / (N sum (i+1/2)) = (4 N^2 - 1) / (6 N^2)
  const double n = kCells;
  const double ybar = (4.0 * n * n - 1.0) / (6.0 * n * n);
  EXPECT_NEAR(segregation_index(m, kHeight), (ybar - 0.5) / 0.25, 1e-13);
}

TEST(SegregationIndex, NoRisingSpeciesIsUndefined) {
  RisingMoments empty;
  for (int i = 0; i < kCells; ++i) empty.add(centre(i), 0.0);
  EXPECT_TRUE(std::isnan(segregation_index(empty, kHeight)));
}

TEST(SegregationIndex, OneDimensionalSolverUsesTheSameMoments) {
  segmix::numerics::Grid1D grid{static_cast<std::size_t>(kCells), kHeight};
  std::vector<double> c(kCells);
  RisingMoments m;
  for (int i = 0; i < kCells; ++i) {
    c[i] = std::exp(-3.0 * centre(i) / kHeight);
    m.add(grid.center(static_cast<std::size_t>(i)), c[i]);
  }
  EXPECT_EQ(segmix::numerics::segregation_index(grid, c), segregation_index(m, kHeight));
}

// The index over a slab y0 <= y <= y1 (the interior of a bed, compare/comparison.hpp): with
// y0 = 0, y1 = h it is the bed's, bitwise; over the interior cells 8 .. 31 (y0 = 8 h/N, y1 =
// 32 h/N) a profile that is uniform there reads 0 whatever the wall cells hold, and one linear
// there, c = (y - y0) / (y1 - y0) on the slab's M = 24 cell centres, reads the closed form of
// the linear bed above with N -> M: 2/3 - 2/(3 M^2).
TEST(SegregationIndex, SlabIndexIgnoresTheWallCellsAndKeepsTheClosedForm) {
  RisingMoments whole, uniform, linear;
  const int first = 8, last = 31, m = last - first + 1;
  const double y0 = first * kHeight / kCells, y1 = (last + 1) * kHeight / kCells;
  for (int i = 0; i < kCells; ++i) {
    const double c = std::exp(-3.0 * centre(i) / kHeight);
    whole.add(centre(i), c);
    if (i < first || i > last) continue;  // wall cells: not in the slab's moments
    uniform.add(centre(i), 0.4);
    linear.add(centre(i), (centre(i) - y0) / (y1 - y0));
  }
  EXPECT_EQ(segregation_index(whole, 0.0, kHeight), segregation_index(whole, kHeight));
  EXPECT_NEAR(segregation_index(uniform, y0, y1), 0.0, 1e-13);
  const double mm = m;
  EXPECT_NEAR(segregation_index(linear, y0, y1), 2.0 / 3.0 - 2.0 / (3.0 * mm * mm), 1e-12);
}
