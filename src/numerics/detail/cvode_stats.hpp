#pragma once
// The integrator statistics every CVODE adapter reports (1D serial, 2D PETSc), read in one place.
// Private to the adapters: the only code that includes SUNDIALS headers.

#include <cvode/cvode.h>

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

}  // namespace segmix::numerics::detail
