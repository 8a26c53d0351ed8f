#pragma once
// Optimised replacements for the hot N_Vector operations of NVECTOR_SERIAL, and a tridiagonal
// direct linear solver (Thomas algorithm) for CVODE.
//
// Why: Debian 12's libsundials 6.4.1 is compiled without optimisation (its object code keeps
// every loop counter on the stack: see docs/numerics.md, "Performance"), so its vector kernels
// cost ~20 instructions per element and its band LU ~150 per row. SUNDIALS lets a user replace
// a vector's operations (the ops table is copied to every clone) and plug in a custom
// SUNLinearSolver; the integrator's logic is untouched, and the results agree to round-off.

#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nvector.h>

namespace segmix::numerics::detail {

/// Install the optimised kernels into serial vector `v` (and hence into all its clones).
void install_fast_serial_ops(N_Vector v);

/// Install optimised zero / copy / scale-add-identity / clone operations into band matrix `A`.
void install_fast_band_ops(SUNMatrix A);

/// A direct solver for the tridiagonal systems (I - gamma J) x = b, J stored in a SUNBandMatrix
/// with mu = ml = 1. LU without pivoting: I - gamma J is column diagonally dominant here
/// (J has non-negative off-diagonals and zero column sums, docs/numerics.md).
SUNLinearSolver make_tridiagonal_solver(N_Vector y, SUNContext ctx);

}  // namespace segmix::numerics::detail
