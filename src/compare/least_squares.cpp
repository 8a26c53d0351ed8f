#include "segmix/compare/least_squares.hpp"

#include <cmath>
#include <limits>

namespace segmix::compare {

double LeastSquaresFit::error(Eigen::Index j) const {
  if (covariance.rows() <= j) return std::numeric_limits<double>::quiet_NaN();
  return std::sqrt(covariance(j, j));
}

namespace {

Eigen::MatrixXd jacobian(const Residuals& r, const Eigen::VectorXd& p, Eigen::Index m,
                         const LeastSquaresOptions& o) {
  Eigen::MatrixXd J(m, p.size());
  for (Eigen::Index j = 0; j < p.size(); ++j) {
    // Central differences with a step scaled to the parameter (cbrt(eps), the default, balances
    // truncation against round-off for a second-order difference).
    const double h = o.relative_step * (std::fabs(p[j]) + o.step_floor);
    Eigen::VectorXd up = p, down = p;
    up[j] += h;
    down[j] -= h;
    J.col(j) = (r(up) - r(down)) / (up[j] - down[j]);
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
    const Eigen::MatrixXd J = jacobian(r, fit.p, m, options);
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
    fit.jacobian = jacobian(r, fit.p, m, options);
    const Eigen::MatrixXd JtJ = fit.jacobian.transpose() * fit.jacobian;
    Eigen::FullPivLU<Eigen::MatrixXd> lu(JtJ);
    if (lu.isInvertible()) {
      const double s2 = options.known_errors ? 1.0 : fit.rss / static_cast<double>(m - n);
      fit.covariance = s2 * lu.inverse();
    }
  }
  return fit;
}

}  // namespace segmix::compare
