#pragma once
// Helpers of the 2D tests: cases from the built-in default plus overrides, the ghosted array of
// a distributed vector, norms over a box, and the fitted convergence order.

#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "../support/convergence.hpp"
#include "segmix/config/case.hpp"
#include "segmix/numerics2d/case_2d.hpp"
#include "segmix/numerics2d/petsc_runtime.hpp"

namespace segmix::test2d {

/// The built-in default case (size mixture, P = rho_B g h, gdot = 5) made 2D, plus overrides.
inline numerics2d::Case2D make_case_2d(std::vector<std::string> overrides) {
  std::vector<std::string> o{"numerics.dimension=2", "numerics.cells_x=8", "flow.length=0.1"};
  o.insert(o.end(), overrides.begin(), overrides.end());
  return numerics2d::load_case_2d(std::nullopt, o);
}

/// The built-in default case (1D) plus overrides.
inline config::Case make_case_1d(std::vector<std::string> overrides) {
  return config::load_case(std::nullopt, overrides);
}

/// Ghosted local copy of a global vector (the array Transport2D::rhs reads).
inline std::vector<double> ghosted_values(const numerics2d::DistributedGrid& dg, Vec global) {
  auto local = dg.create_local();
  numerics2d::petsc_check(DMGlobalToLocalBegin(dg.dm(), global, INSERT_VALUES, local.get()), "g2l");
  numerics2d::petsc_check(DMGlobalToLocalEnd(dg.dm(), global, INSERT_VALUES, local.get()), "g2l");
  const PetscScalar* a = nullptr;
  VecGetArrayRead(local.get(), &a);
  std::vector<double> v(a, a + dg.ghosted().size());
  VecRestoreArrayRead(local.get(), &a);
  return v;
}

using test_support::fitted_order;  // tests/support/convergence.hpp

}  // namespace segmix::test2d
