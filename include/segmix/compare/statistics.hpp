#pragma once
// Statistics of DEM time series: the mean of a correlated series with its standard error,
// and the relaxation of yR(t) towards its plateau.
//
// Block averaging (Flyvbjerg & Petersen, J. Chem. Phys. 91, 461, 1989): the series is
// averaged in pairs repeatedly; at each level with n blocks of means b_k the standard error
// of the mean is  SE = sqrt( sum (b_k - mean)^2 / (n (n - 1)) ). For correlated samples SE
// grows with the block length until the blocks are longer than the correlation time, then
// stays flat. segmix takes the largest SE over the levels that keep at least 8 blocks: a
// conservative choice (it can only overstate the error, by the scatter of the estimate).
//
// Relaxation: yR(t) = a + (b - a) exp(-(t - t_0)/tau) fitted by least squares over the whole
// series (a = plateau value, b = start value, tau = relaxation time). The comparison's
// plateau starts at t_0 + 4 tau (the initial gap has decayed to e^-4 = 1.8 %; from 3 tau the
// window mean would sit ~1 % of yR_f below the plateau), and the run covers (t_end - t_0)/tau
// relaxation times.

#include <span>

namespace segmix::compare {

struct Estimate {
  double value = 0.0;  // mean
  double error = 0.0;  // standard error of the mean
};

/// Mean of `x` and its blocked standard error (see above). Needs at least 2 samples; with
/// fewer than 16 the plain standard error (independent samples) is returned.
Estimate block_average(std::span<const double> x);

struct Relaxation {
  double plateau = 0.0, plateau_error = 0.0;  // a: the value yR relaxes to
  double start = 0.0;                         // b: yR at t_0
  double tau = 0.0, tau_error = 0.0;          // s, relaxation time
  bool converged = false;
};

/// Fit the exponential relaxation to (t, y), t_0 = t.front(). Needs at least 4 samples.
Relaxation fit_relaxation(std::span<const double> t, std::span<const double> y);

}  // namespace segmix::compare
