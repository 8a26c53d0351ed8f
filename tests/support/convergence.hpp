#pragma once
// Convergence-study helper shared by the 1D and 2D tests.

#include <cmath>
#include <span>

namespace segmix::test_support {

/// Slope p of the least-squares line log(err) = log(C) - p log(N): the observed order.
inline double fitted_order(std::span<const double> n, std::span<const double> err) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double k = static_cast<double>(n.size());
  for (std::size_t i = 0; i < n.size(); ++i) {
    const double x = std::log(n[i]), y = std::log(err[i]);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  return -(k * sxy - sx * sy) / (k * sxx - sx * sx);
}

}  // namespace segmix::test_support
