#pragma once
// The integrator statistics every CVODE adapter reports (1D serial, 2D PETSc), read in one place,
// and the one message of a failed CVode call.
// Private to the adapters: the only code that includes SUNDIALS headers.

#include <cvode/cvode.h>
#include <fmt/format.h>

#include <cstdlib>
#include <memory>
#include <string>

#include "segmix/numerics/cvode_bdf.hpp"

namespace segmix::numerics::detail {

/// Fill the fields common to CvodeStats and CvodePetscStats from CVODE memory `mem`.
template <class Stats>
void read_common_cvode_stats(void* mem, Stats& s) {
  CVodeGetNumSteps(mem, &s.steps);
  CVodeGetNumRhsEvals(mem, &s.rhs_evals);
  CVodeGetNumNonlinSolvIters(mem, &s.nonlin_iters);
  CVodeGetNumNonlinSolvConvFails(mem, &s.nonlin_conv_fails);
  CVodeGetNumErrTestFails(mem, &s.err_test_fails);
  CVodeGetLastOrder(mem, &s.last_order);
  sunrealtype h = 0;
  CVodeGetLastStep(mem, &h);
  s.last_step = h;
}

/// The failure of a CVode call that returned `flag` < 0 on its way to `tout`, having reached
/// `t_reached`; `last_error` is what CVODE's error handler reported.
inline IntegrationFailure cvode_failure(int flag, double t_reached, double tout,
                                        const std::string& last_error) {
  // CVodeGetReturnFlagName returns a malloc'ed string that the caller frees.
  const std::unique_ptr<char, decltype(&std::free)> name(CVodeGetReturnFlagName(flag), &std::free);
  return IntegrationFailure(
      fmt::format("CVODE failed at t = {:.6g} s on the way to {:.6g} s: {} ({})", t_reached, tout,
                  name ? name.get() : "?", last_error),
      t_reached);
}

}  // namespace segmix::numerics::detail
