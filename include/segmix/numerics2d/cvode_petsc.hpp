#pragma once
// CvodePetsc: adapter that integrates a Transport2D operator with SUNDIALS CVODE (variable-order
// BDF, Newton iteration) on PETSc vectors (NVECTOR_PETSC around the DMDA's global Vec).
//
// Each Newton step solves (I - gamma J) dc = r with SUNDIALS SPGMR, J v by CVODE's difference
// quotient of the exact (limited) right-hand side. The preconditioner is a PETSc KSP on the
// assembled 5-point matrix P = I - gamma J_1, J_1 the operator's approximate Jacobian (first-
// order upwind advection, exact fitted-flux and diffusion derivatives): by default -ksp_type
// preonly with PETSc's default PC (ILU(0) on one rank, block Jacobi/ILU(0) on several); any
// -ksp_* / -pc_* option changes it (solver.precondition = false turns it off). Use a linear (fixed)
// preconditioner: an inner Krylov solve
// (-ksp_type gmres) makes it nonlinear, which SPGMR does not support; choose -ksp_rtol small or
// keep preonly.

#include <functional>
#include <memory>
#include <string_view>

#include "segmix/numerics/cvode_bdf.hpp"  // IntegrationFailure
#include "segmix/numerics2d/petsc_runtime.hpp"
#include "segmix/numerics2d/transport_2d.hpp"

namespace segmix::numerics2d {

/// SPGMR's Gram-Schmidt orthogonalisation: modified (stable) or classical (fused reductions).
enum class GramSchmidt { Modified, Classical };
inline constexpr std::string_view kGramSchmidtNames[] = {"modified", "classical"};

/// The integrator's switches; the [solver] keys of a 2D case (numerics2d/case_2d.cpp) take
/// their defaults from here.
struct SolverSettings {
  bool precondition = true;  // -, false: SPGMR without preconditioner (for comparison)
  int krylov_dim = 30;       // -, SPGMR maximum Krylov dimension (maxl)
  double eps_lin = 0.05;     // -, CVODE's linear-to-nonlinear tolerance ratio (eplifac)
  // -, modified by default: measured 1.4x faster than classical at 200 x 50 on one rank.
  GramSchmidt gram_schmidt = GramSchmidt::Modified;
  bool stability_limit_detection = true;  // -, CVODE's BDF stability limit detection
  // -, highest BDF order, 1..5. Default 2: BDF1/2 are A-stable, BDF3-5 are not near the
  // imaginary axis where the advection eigenvalues lie. Measured (400 x 100, 0-10 s, 1 rank):
  // order 5 took 4895 steps, 15343 Krylov iterations, 31.9 s; order 2: 3649, 6451, 14.6 s.
  int max_order = 2;
};

struct CvodePetscOptions {
  double rtol = 1e-8;       // -, relative tolerance
  double atol = 1e-10;      // -, absolute tolerance on c
  long max_steps = 100000;  // -, internal steps allowed between two outputs
  SolverSettings solver;
};

struct CvodePetscStats {
  long steps = 0;
  long rhs_evals = 0;      // f evaluations by the integrator
  long lin_rhs_evals = 0;  // f evaluations for difference-quotient J v
  long nonlin_iters = 0;   // Newton iterations
  long nonlin_conv_fails = 0;
  long err_test_fails = 0;
  long lin_iters = 0;  // SPGMR (Krylov) iterations
  long lin_conv_fails = 0;
  long prec_evals = 0;   // preconditioner matrix assemblies (Jacobian evaluations)
  long prec_solves = 0;  // preconditioner applications (KSPSolve calls)
  int last_order = 0;
  double last_step = 0.0;  // s
};

class CvodePetsc {
 public:
  /// op and grid must outlive the integrator; c0 (a global Vec of grid.dm()) is copied.
  CvodePetsc(const Transport2D& op, const DistributedGrid& grid, Vec c0, double t0,
             const CvodePetscOptions& options);
  ~CvodePetsc();
  CvodePetsc(const CvodePetsc&) = delete;
  CvodePetsc& operator=(const CvodePetsc&) = delete;

  /// Extra term g(t) on the owned box, dc/dt = f(c) + g(t): manufactured-solution tests. The
  /// callable adds g(t, x_i, y_j) to `f` (row-major over `owned`). Set before advance_to.
  using Forcing = std::function<void(double t, const Box& owned, double* f)>;
  void set_forcing(Forcing g);

  /// Integrate to tout (CV_NORMAL). Throws numerics::IntegrationFailure.
  void advance_to(double tout);
  /// The state c(time()), a global Vec of grid.dm() owned by the integrator.
  Vec state() const;
  double time() const;
  CvodePetscStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace segmix::numerics2d
