#pragma once
// Optimised replacements for the NVECTOR_PETSC operations that Debian 12's libsundials 6.4.1
// implements as its own loops (compiled without optimisation) instead of forwarding to PETSc.
//
// Why: a profile of the 400 x 100 benchmark on one rank (perf, docs/numerics2d.md "Performance")
// put 19 % of the run in N_VWSqrSumLocal_Petsc (every WRMS norm: CVODE's error and Newton
// tests, and one per J v product) and 5 % in N_VScaleAddMulti_Petsc (the Nordsieck history
// update at every step). The other operations CVODE and SPGMR use call PETSc's Vec kernels
// (VecAXPY, VecDot, VecMAXPY, ...), which are optimised. SUNDIALS lets a user replace a vector's
// operations; the ops table is copied to every clone, and the results agree to round-off.

#include <sundials/sundials_nvector.h>

namespace segmix::numerics2d::detail {

/// Install the optimised weighted-square-sum, WRMS-norm and scale-add-multi kernels into the
/// NVECTOR_PETSC vector `v` (and hence into all its clones).
void install_fast_petsc_ops(N_Vector v);

}  // namespace segmix::numerics2d::detail
