#pragma once
// Two DEM sides of one case held against each other (`segmix compare --versus`): segmix's DEM
// against another engine's run of the exported deck (docs/scale.md), or one seed against
// another. Both sides are measured by measure_runs (comparison.hpp) over the same plateau
// window and the same diffusion window, and each figure is compared with its standard errors:
//
//   figure      a, b with errors s_a, s_b
//   difference  a - b, relative (a - b) / b, and z = |a - b| / sqrt(s_a^2 + s_b^2)
//   agree       z <= 2
//
// The figures: the bed height over the plateau window (blocked error) and phi from it
// (phi_p = phi (h / h_p): the grains' volume over l w h_p, with the relative error of h_p),
// yR_f, tau (its fit error times the correlation factor of each side's yR(t)), D_z, C_D, and
// D_y where both sides measured it. The velocity profile u_x(y), each bin averaged over the
// plateau's output windows with its blocked error, is compared over the bins entirely inside
// both beds: the largest z of a bin, and chi^2 / n = mean of z^2 over the n bins (about 1 when
// the two agree within their errors); the profiles agree when chi^2 / n <= 2 (neighbouring
// bins are correlated, so this is a measure with a stated bound, not a strict test).

#include <string>
#include <vector>

#include "segmix/compare/comparison.hpp"

namespace segmix::compare {

struct FigureDifference {
  std::string name;  // "h", "phi", "yR_f", "tau", "D_z", "C_D", "D_y"
  std::string unit;  // of a, b
  Estimate a, b;
  double difference = 0.0;  // a - b
  double relative = 0.0;    // (a - b) / b
  double z = 0.0;           // |a - b| / sqrt(s_a^2 + s_b^2)
  bool agree = false;       // z <= 2
};

struct DemVersus {
  std::vector<FigureDifference> figures;
  // u_x(y) over the bins inside both beds (empty when a side holds no u_x profiles)
  std::vector<double> y;                                   // m, bin centres
  std::vector<double> ux_a, ux_a_error, ux_b, ux_b_error;  // m/s
  double ux_max_z = 0.0;                                   // -, largest z of a bin
  double ux_chi2_per_bin = 0.0;                            // -, mean z^2
  bool ux_agree = false;                                   // ux_chi2_per_bin <= 2
};

/// Compare side a with side b, measured over the same windows (a's plateau and diffusion
/// window given to b). Throws config::InputError when the sides' bins differ.
DemVersus compare_dem_sides(const Comparison& a, const Comparison& b);

}  // namespace segmix::compare
