// Two DEM sides of one case held against each other (include/segmix/compare/dem_versus.hpp).
#include "segmix/compare/dem_versus.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "segmix/config/input_error.hpp"

namespace segmix::compare {

namespace {

FigureDifference difference(std::string name, std::string unit, Estimate a, Estimate b) {
  FigureDifference d{std::move(name), std::move(unit), a, b};
  d.difference = a.value - b.value;
  d.relative = d.difference / b.value;
  const double s = std::hypot(a.error, b.error);
  d.z = s > 0.0 ? std::fabs(d.difference) / s : (d.difference == 0.0 ? 0.0 : INFINITY);
  d.agree = d.z <= 2.0;
  return d;
}

// tau with its error scaled to the correlated series (relaxation_correlation_factor).
Estimate tau_of(const Comparison& s) {
  return {s.relaxation.tau, s.relaxation.tau_error * relaxation_correlation_factor(s)};
}

// phi over the plateau: the grains' volume over l w h_p, from the sheared phase's mean
// phi h (the same volume), with the relative error of h_p.
Estimate plateau_phi(const Comparison& s) {
  const double phi = s.phi * s.height / s.plateau_height.value;
  return {phi, phi * s.plateau_height.error / s.plateau_height.value};
}

}  // namespace

DemVersus compare_dem_sides(const Comparison& a, const Comparison& b) {
  // the same bins: centres equal to round-off (segmix's file and the frames' reader compute
  // them by different but equivalent formulas)
  bool same = a.profile_y.size() == b.profile_y.size();
  for (std::size_t k = 0; same && k < a.profile_y.size(); ++k)
    same = std::fabs(a.profile_y[k] - b.profile_y[k]) <= 1e-9 * std::fabs(a.profile_y[k]);
  if (!same) {
    throw config::InputError(
        b.sources.front(), "--versus",
        fmt::format("its profile bins ({} from {:.4g} m) are not those of the --dem runs ({} "
                    "from {:.4g} m): measure both with the same case and dem.bin_width",
                    b.profile_y.size(), b.profile_y.empty() ? 0.0 : b.profile_y.front(),
                    a.profile_y.size(), a.profile_y.empty() ? 0.0 : a.profile_y.front()));
  }
  DemVersus v;
  v.figures.push_back(difference("h", "m", a.plateau_height, b.plateau_height));
  v.figures.push_back(difference("phi", "1", plateau_phi(a), plateau_phi(b)));
  v.figures.push_back(difference("yR_f", "1", a.yR_f, b.yR_f));
  v.figures.push_back(difference("tau", "s", tau_of(a), tau_of(b)));
  v.figures.push_back(difference("D_z", "m^2/s", a.D_z, b.D_z));
  v.figures.push_back(difference("C_D", "1", a.C_D, b.C_D));
  if (a.has_D_y && b.has_D_y) v.figures.push_back(difference("D_y", "m^2/s", a.D_y, b.D_y));

  if (a.profile_ux.empty() || b.profile_ux.empty()) return v;
  double chi2 = 0.0;
  for (std::size_t k = 0; k < a.profile_y.size(); ++k) {
    if (!a.inside[k] || !b.inside[k]) continue;
    const double s0 = std::hypot(a.profile_ux_error[k], b.profile_ux_error[k]);
    if (!(s0 > 0.0) || !std::isfinite(s0)) continue;  // a bin with one plateau window: no error
    v.y.push_back(a.profile_y[k]);
    v.ux_a.push_back(a.profile_ux[k]);
    v.ux_a_error.push_back(a.profile_ux_error[k]);
    v.ux_b.push_back(b.profile_ux[k]);
    v.ux_b_error.push_back(b.profile_ux_error[k]);
    const double z = std::fabs(a.profile_ux[k] - b.profile_ux[k]) / s0;
    v.ux_max_z = std::max(v.ux_max_z, z);
    chi2 += z * z;
  }
  v.ux_chi2_per_bin = v.y.empty() ? 0.0 : chi2 / static_cast<double>(v.y.size());
  v.ux_agree = !v.y.empty() && v.ux_chi2_per_bin <= 2.0;
  return v;
}

}  // namespace segmix::compare
