#pragma once
// Nonlinear least squares by Levenberg-Marquardt (Eigen), for the fits of the comparison and
// the calibration: minimise  R(p) = sum_k r_k(p)^2  over the parameters p.
//
//   step:  (J^T J + mu diag(J^T J)) dp = -J^T r,   J_kj = d r_k / d p_j (central differences,
//          step eta (|p_j| + floor): eta = cbrt(eps) for residuals exact to round-off, larger for
//          residuals that carry a solver's tolerance; one-sided where a residual is not finite
//          on one side, and the fit stops, not converged, where it is on neither)
//   A trial whose residuals are not all finite is rejected like one that does not decrease R.
//   mu is divided by 3 after an accepted step and multiplied by 4 after a rejected one.
//   converged when |dp_j| <= tol (|p_j| + tol) for every j, or the relative decrease of R is
//   below tol^2.
//   covariance of p:  s^2 (J^T J)^-1,  s^2 = R / (m - n)  (m residuals, n parameters; the
//   residuals' scatter estimates their variance, so the errors are "from the fit" and
//   assume independent residuals: correlated data need block or bootstrap errors instead).
//   With known_errors (each r_k already divided by its own standard deviation):  (J^T J)^-1.

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <limits>

namespace segmix::compare {

using Residuals = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;

struct LeastSquaresOptions {
  int max_iterations = 200;  // -
  double tol = 1e-10;        // -, relative step tolerance
  double relative_step = std::cbrt(std::numeric_limits<double>::epsilon());  // -, eta
  double step_floor = 1e-8;   // floor of |p_j| in the difference step
  bool known_errors = false;  // residuals are weighted by their standard deviations
};

struct LeastSquaresFit {
  Eigen::VectorXd p;           // best-fit parameters
  Eigen::MatrixXd covariance;  // s^2 (J^T J)^-1 or (J^T J)^-1 (n x n); empty if singular, or
                               // if m <= n without known_errors
  Eigen::MatrixXd jacobian;    // J at p (m x n)
  double rss = 0.0;            // sum of squared residuals at p
  int iterations = 0;
  bool converged = false;
  /// Standard error of parameter j (sqrt of the covariance's diagonal), NaN if unavailable.
  double error(Eigen::Index j) const;
};

LeastSquaresFit levenberg_marquardt(const Residuals& r, Eigen::VectorXd p0,
                                    const LeastSquaresOptions& options = {});

}  // namespace segmix::compare
