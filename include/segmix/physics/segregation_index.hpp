#pragma once
// The segregation index yR (docs/model.md, "the segregation metric"): the height of the centre
// of mass of the rising species, rescaled so that a perfectly mixed bed reads 0 and a fully
// segregated one (rising species on top, equal volumes) reads 1:
//
//   yR_bar = integral y c dy / integral c dy,     yR = (yR_bar - h/2) / (h/4)
//
// Every solver computes it from the same two moments of its own discrete c: the 1D and 2D
// finite volumes from cell values at cell centres, the DEM from volume-binned c(y) at bin
// centres. A discrete sum with uniform weights (cell width, area) needs no weight at all: it
// cancels in the ratio. One implementation, so that the three outputs compare like with like.

namespace segmix::physics {

/// Running moments of a concentration profile: m0 = sum c, m1 = sum y c (in the order added).
struct RisingMoments {
  double m0 = 0.0;  // -, sum of c
  double m1 = 0.0;  // m, sum of y c
  /// Add one sample c at height y (m).
  void add(double y, double c) {
    m0 += c;
    m1 += y * c;
  }
};

/// yR = (m1/m0 - h/2) / (h/4) for a bed of height h (m). NaN when m0 <= 0 (no rising species:
/// the index is undefined; a caller that wants another value says so).
double segregation_index(const RisingMoments& m, double h);

/// The same index over the slab y0 <= y <= y1 of the bed (moments of its samples only):
/// yR = (m1/m0 - (y0 + y1)/2) / ((y1 - y0)/4). With y0 = 0, y1 = h it is the bed's. Used for
/// the interior of a bed, away from the wall layers (compare/comparison.hpp).
double segregation_index(const RisingMoments& m, double y0, double y1);

}  // namespace segmix::physics
