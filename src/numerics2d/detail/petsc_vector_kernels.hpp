#pragma once
// Optimised replacements for the NVECTOR_PETSC operations that Debian 12's libsundials 6.4.1
// implements as its own loops (compiled without optimisation) instead of forwarding to PETSc.
//
// Why: a profile of the 400 x 100 benchmark on one rank (perf, docs/numerics2d.md "Performance")
// put 19 % of the run in N_VWSqrSumLocal_Petsc (every WRMS norm: CVODE's error and Newton
// tests, and one per J v product) and 5 % in N_VScaleAddMulti_Petsc (the Nordsieck history
// update at every step). The other operations CVODE and SPGMR use call PETSc's Vec kernels
// (VecAXPY, VecMAXPY, ...); VecDot, the modified Gram-Schmidt dot products of SPGMR, ends in the
// reference BLAS ddot (7-9 % of the run), replaced too. SUNDIALS lets a user replace a vector's
// operations; the ops table is copied to every clone, and the results agree to round-off.

#include <petscsys.h>
#include <sundials/sundials_nvector.h>

namespace segmix::numerics2d::detail {

/// Install the optimised weighted-square-sum, WRMS-norm, dot-product and scale-add-multi kernels
/// into the NVECTOR_PETSC vector `v` (and hence into all its clones).
void install_fast_petsc_ops(N_Vector v);

/// z_k += (sum_k r_k - sum_k z_k) / n for k < n: the uniform shift that gives z the sum of r.
/// Vectorised (the preconditioner applies it after every solve; a plain running sum is bound by
/// the latency of one addition per element).
void shift_to_equal_sum(const double* r, double* z, PetscInt n);

}  // namespace segmix::numerics2d::detail
