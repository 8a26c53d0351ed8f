#include "segmix/compare/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "segmix/compare/least_squares.hpp"

namespace segmix::compare {

namespace {

double standard_error(std::span<const double> b, double mean) {
  double ss = 0.0;
  for (const double v : b) ss += (v - mean) * (v - mean);
  const double n = static_cast<double>(b.size());
  return std::sqrt(ss / (n * (n - 1.0)));
}

}  // namespace

Estimate block_average(std::span<const double> x) {
  if (x.size() < 2) throw std::invalid_argument("block_average needs at least 2 samples");
  double sum = 0.0;
  for (const double v : x) sum += v;
  Estimate e{sum / static_cast<double>(x.size()), 0.0};
  std::vector<double> blocks(x.begin(), x.end());
  e.error = standard_error(blocks, e.value);
  while (blocks.size() / 2 >= 8) {
    for (std::size_t k = 0; k < blocks.size() / 2; ++k)
      blocks[k] = 0.5 * (blocks[2 * k] + blocks[2 * k + 1]);
    blocks.resize(blocks.size() / 2);
    // The level's blocks may drop one trailing sample, so their mean is not exactly e.value.
    double level_sum = 0.0;
    for (const double v : blocks) level_sum += v;
    e.error =
        std::max(e.error, standard_error(blocks, level_sum / static_cast<double>(blocks.size())));
  }
  return e;
}

Relaxation fit_relaxation(std::span<const double> t, std::span<const double> y) {
  if (t.size() != y.size() || t.size() < 4)
    throw std::invalid_argument("fit_relaxation needs at least 4 (t, y) samples");
  const std::size_t n = t.size();
  const double t0 = t.front(), span = t.back() - t.front();
  // Start: a from the last tenth, b = y(t0), tau where y has covered 1 - 1/e of the way.
  const std::size_t tail = std::max<std::size_t>(1, n / 10);
  double a0 = 0.0;
  for (std::size_t k = n - tail; k < n; ++k) a0 += y[k] / static_cast<double>(tail);
  const double b0 = y.front();
  double tau0 = span / 3.0;
  for (std::size_t k = 0; k < n; ++k) {
    if (std::fabs(y[k] - b0) >= (1.0 - std::exp(-1.0)) * std::fabs(a0 - b0)) {
      tau0 = std::max(t[k] - t0, span / static_cast<double>(n));
      break;
    }
  }
  // Fit log(tau) so that tau stays positive.
  const Residuals residuals = [&](const Eigen::VectorXd& p) {
    Eigen::VectorXd r(static_cast<Eigen::Index>(n));
    const double tau = std::exp(p[2]);
    for (std::size_t k = 0; k < n; ++k)
      r[static_cast<Eigen::Index>(k)] = p[0] + (p[1] - p[0]) * std::exp(-(t[k] - t0) / tau) - y[k];
    return r;
  };
  Eigen::VectorXd p0(3);
  p0 << a0, b0, std::log(tau0);
  const auto fit = levenberg_marquardt(residuals, p0);
  Relaxation out;
  out.plateau = fit.p[0];
  out.plateau_error = fit.error(0);
  out.start = fit.p[1];
  out.tau = std::exp(fit.p[2]);
  out.tau_error = out.tau * fit.error(2);  // d tau = tau d(log tau)
  out.converged = fit.converged && std::isfinite(out.tau);
  return out;
}

}  // namespace segmix::compare
