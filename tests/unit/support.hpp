#pragma once
// Test helpers: build cases from the built-in default plus overrides, measure errors, and fit
// observed convergence orders by least squares on log(error) vs log(N).

#include <cmath>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "../support/convergence.hpp"
#include "segmix/config/case.hpp"
#include "segmix/numerics/grid1d.hpp"

namespace segmix::test_support {

inline config::Case make_case(std::vector<std::string> overrides) {
  return config::load_case(std::nullopt, overrides);
}

/// max_i |c_i - exact(y_i)| over cell centres.
inline double max_error(const numerics::Grid1D& grid, std::span<const double> c,
                        const std::function<double(double)>& exact) {
  double e = 0.0;
  for (std::size_t i = 0; i < grid.cells; ++i)
    e = std::max(e, std::fabs(c[i] - exact(grid.center(i))));
  return e;
}

}  // namespace segmix::test_support
