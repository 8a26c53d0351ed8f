#include "segmix/compare/least_squares.hpp"

#include <cmath>
#include <limits>

namespace segmix::compare {

double LeastSquaresFit::error(Eigen::Index j) const {
  if (covariance.rows() <= j) return std::numeric_limits<double>::quiet_NaN();
  return std::sqrt(covariance(j, j));
}

namespace {

// r0: the residuals at p. A residual that is not finite on one side of p (a trial outside a
// model's domain, a solver that fails there) takes the one-sided difference of the other side;
// on neither side, its entry stays non-finite and the caller stops.
Eigen::MatrixXd jacobian(const Residuals& r, const Eigen::VectorXd& p, const Eigen::VectorXd& r0,
                         const LeastSquaresOptions& o) {
  Eigen::MatrixXd J(r0.size(), p.size());
  for (Eigen::Index j = 0; j < p.size(); ++j) {
    // Central differences with a step scaled to the parameter (cbrt(eps), the default, balances
    // truncation against round-off for a second-order difference).
    const double h = o.relative_step * (std::fabs(p[j]) + o.step_floor);
    Eigen::VectorXd up = p, down = p;
    up[j] += h;
    down[j] -= h;
    const Eigen::VectorXd r_up = r(up), r_down = r(down);
    for (Eigen::Index k = 0; k < r0.size(); ++k) {
      if (std::isfinite(r_up[k]) && std::isfinite(r_down[k]))
        J(k, j) = (r_up[k] - r_down[k]) / (up[j] - down[j]);
      else if (std::isfinite(r_up[k]))
        J(k, j) = (r_up[k] - r0[k]) / (up[j] - p[j]);
      else
        J(k, j) = (r_down[k] - r0[k]) / (down[j] - p[j]);
    }
  }
  return J;
}

}  // namespace

LeastSquaresFit levenberg_marquardt(const Residuals& r, Eigen::VectorXd p0,
                                    const LeastSquaresOptions& options) {
  LeastSquaresFit fit;
  fit.p = std::move(p0);
  Eigen::VectorXd res = r(fit.p);
  const Eigen::Index m = res.size(), n = fit.p.size();
  fit.rss = res.squaredNorm();
  double mu = 1e-3;
  for (int it = 1; it <= options.max_iterations && std::isfinite(fit.rss); ++it) {
    fit.iterations = it;
    const Eigen::MatrixXd J = jacobian(r, fit.p, res, options);
    if (!J.allFinite()) break;  // no direction to step in: not converged
    const Eigen::MatrixXd JtJ = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * res;
    bool accepted = false;
    for (int tries = 0; tries < 40 && !accepted; ++tries) {
      Eigen::MatrixXd A = JtJ;
      A.diagonal() += mu * JtJ.diagonal().cwiseMax(1e-300);
      const Eigen::VectorXd dp = A.ldlt().solve(-g);
      const Eigen::VectorXd trial = fit.p + dp;
      const Eigen::VectorXd trial_res = r(trial);
      const double trial_rss = trial_res.squaredNorm();
      if (std::isfinite(trial_rss) && trial_rss <= fit.rss) {
        const double decrease = (fit.rss - trial_rss) / std::max(fit.rss, 1e-300);
        bool small_step = true;
        for (Eigen::Index j = 0; j < n; ++j)
          small_step =
              small_step && std::fabs(dp[j]) <= options.tol * (std::fabs(fit.p[j]) + options.tol);
        fit.p = trial;
        res = trial_res;
        fit.rss = trial_rss;
        mu /= 3.0;
        accepted = true;
        if (small_step || decrease < options.tol * options.tol) fit.converged = true;
      } else {
        mu *= 4.0;
      }
    }
    if (!accepted) {  // no decrease at any damping: a (local) minimum to round-off
      fit.converged = true;
    }
    if (fit.converged) break;
  }
  if ((m > n || options.known_errors) && std::isfinite(fit.rss)) {
    fit.jacobian = jacobian(r, fit.p, res, options);
    const Eigen::MatrixXd JtJ = fit.jacobian.transpose() * fit.jacobian;
    Eigen::FullPivLU<Eigen::MatrixXd> lu(JtJ);
    if (fit.jacobian.allFinite() && lu.isInvertible()) {
      const double s2 = options.known_errors ? 1.0 : fit.rss / static_cast<double>(m - n);
      fit.covariance = s2 * lu.inverse();
    }
  }
  return fit;
}

}  // namespace segmix::compare
