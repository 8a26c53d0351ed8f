#include "segmix/numerics2d/cvode_petsc.hpp"

#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <fmt/format.h>
#include <nvector/nvector_petsc.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_spgmr.h>

#include <vector>

#include "../numerics/detail/cvode_stats.hpp"
#include "detail/petsc_vector_kernels.hpp"

namespace segmix::numerics2d {

namespace {

struct ContextDeleter {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct VectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }  // N_VMake_Petsc: the Vec is not freed
};
struct SolverDeleter {
  void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
};
struct CvodeDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};

// -log_view events, registered once per process.
struct Events {
  PetscLogEvent rhs = 0, jac = 0, psolve = 0;
  Events() {
    PetscClassId id = 0;
    PetscClassIdRegister("segmix", &id);
    PetscLogEventRegister("SegmixRHS", id, &rhs);
    PetscLogEventRegister("SegmixPrecSetup", id, &jac);
    PetscLogEventRegister("SegmixPrecSolve", id, &psolve);
  }
};
const Events& events() {
  static const Events e;
  return e;
}

}  // namespace

struct CvodePetsc::Impl {
  const Transport2D& op;
  const DistributedGrid& grid;
  MPI_Comm comm;  // SUNContext_Create keeps a pointer to it
  PetscVec state, local;
  PetscMat J, P;
  PetscKSP ksp;
  std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter> ctx;
  std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter> y;
  std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, SolverDeleter> LS;
  std::unique_ptr<void, CvodeDeleter> mem;
  std::vector<MatStencil> cols;
  std::vector<PetscScalar> vals;
  double t = 0.0;
  std::string last_error;
  Forcing forcing;

  Impl(const Transport2D& o, const DistributedGrid& g) : op(o), grid(g), comm(g.comm()) {}

  // Ghosted copy of a global vector in `local`; returns its read-only array.
  const PetscScalar* ghosted(Vec global) {
    petsc_check(DMGlobalToLocalBegin(grid.dm(), global, INSERT_VALUES, local.get()),
                "DMGlobalToLocalBegin");
    petsc_check(DMGlobalToLocalEnd(grid.dm(), global, INSERT_VALUES, local.get()),
                "DMGlobalToLocalEnd");
    const PetscScalar* a = nullptr;
    petsc_check(VecGetArrayRead(local.get(), &a), "VecGetArrayRead");
    return a;
  }
  void release(const PetscScalar* a) {
    petsc_check(VecRestoreArrayRead(local.get(), &a), "VecRestoreArrayRead");
  }

  // SUNDIALS callbacks: a thrown exception must not cross the C frames; report failure as an
  // unrecoverable return value and keep the message.
  static int rhs(sunrealtype t, N_Vector yv, N_Vector ydot, void* user) {
    auto* self = static_cast<Impl*>(user);
    try {
      PetscLogEventBegin(events().rhs, 0, 0, 0, 0);
      const PetscScalar* c = self->ghosted(N_VGetVector_Petsc(yv));
      PetscScalar* f = nullptr;
      Vec fv = N_VGetVector_Petsc(ydot);
      petsc_check(VecGetArray(fv, &f), "VecGetArray");
      self->op.rhs(c, self->grid.ghosted(), f);
      if (self->forcing) self->forcing(t, self->grid.owned(), f);
      petsc_check(VecRestoreArray(fv, &f), "VecRestoreArray");
      self->release(c);
      PetscLogEventEnd(events().rhs, 0, 0, 0, 0);
      return 0;
    } catch (const std::exception& e) {
      self->last_error = e.what();
      return -1;
    }
  }

  static int psetup(sunrealtype, N_Vector yv, N_Vector, sunbooleantype jok, sunbooleantype* jcur,
                    sunrealtype gamma, void* user) {
    auto* self = static_cast<Impl*>(user);
    try {
      PetscLogEventBegin(events().jac, 0, 0, 0, 0);
      if (!jok) {
        const PetscScalar* c = self->ghosted(N_VGetVector_Petsc(yv));
        Mat J = self->J.get();
        self->op.jacobian(
            c, self->grid.ghosted(), [&](long i, long j, std::span<const StencilEntry> e) {
              MatStencil row{};
              row.i = static_cast<PetscInt>(i);
              row.j = static_cast<PetscInt>(j);
              self->cols.resize(e.size());
              self->vals.resize(e.size());
              for (std::size_t k = 0; k < e.size(); ++k) {
                self->cols[k] = MatStencil{};
                self->cols[k].i = static_cast<PetscInt>(e[k].i);
                self->cols[k].j = static_cast<PetscInt>(e[k].j);
                self->vals[k] = e[k].value;
              }
              petsc_check(MatSetValuesStencil(J, 1, &row, static_cast<PetscInt>(e.size()),
                                              self->cols.data(), self->vals.data(), INSERT_VALUES),
                          "MatSetValuesStencil");
            });
        self->release(c);
        petsc_check(MatAssemblyBegin(J, MAT_FINAL_ASSEMBLY), "MatAssemblyBegin");
        petsc_check(MatAssemblyEnd(J, MAT_FINAL_ASSEMBLY), "MatAssemblyEnd");
        *jcur = SUNTRUE;
      } else {
        *jcur = SUNFALSE;
      }
      // P = I - gamma J on J's pattern.
      if (!self->P) {
        petsc_check(MatDuplicate(self->J.get(), MAT_COPY_VALUES, self->P.out()), "MatDuplicate");
      } else {
        petsc_check(MatCopy(self->J.get(), self->P.get(), SAME_NONZERO_PATTERN), "MatCopy");
      }
      petsc_check(MatScale(self->P.get(), -gamma), "MatScale");
      petsc_check(MatShift(self->P.get(), 1.0), "MatShift");
      petsc_check(KSPSetOperators(self->ksp.get(), self->P.get(), self->P.get()),
                  "KSPSetOperators");
      petsc_check(KSPSetUp(self->ksp.get()), "KSPSetUp");
      PetscLogEventEnd(events().jac, 0, 0, 0, 0);
      return 0;
    } catch (const std::exception& e) {
      self->last_error = e.what();
      return -1;
    }
  }

  static int psolve(sunrealtype, N_Vector, N_Vector, N_Vector r, N_Vector z, sunrealtype,
                    sunrealtype, int, void* user) {
    auto* self = static_cast<Impl*>(user);
    try {
      PetscLogEventBegin(events().psolve, 0, 0, 0, 0);
      Vec rv = N_VGetVector_Petsc(r), zv = N_VGetVector_Petsc(z);
      petsc_check(KSPSolve(self->ksp.get(), rv, zv), "KSPSolve");
      // Keep the preconditioner conservative: 1^T z = 1^T r. (I - gamma J) has unit column sums
      // (the fluxes cancel in pairs), so the Newton corrections of the unpreconditioned Krylov
      // space keep sum(c); ILU's inverse does not, by O(drop) amounts that showed as 1e-11
      // relative mass drift. The uniform shift of each rank's block, z_b += (1^T r_b - 1^T z_b)
      // / N_b, makes every block's sums agree, hence the global ones: the map stays fixed and
      // linear, as SPGMR requires, and needs no reduction (a synchronisation point at every
      // Krylov iteration; a global shift measured 0.5 s of waiting in 8.8 s on 2 ranks). On one
      // rank it is the global shift.
      const PetscScalar* ra = nullptr;
      PetscScalar* za = nullptr;
      PetscInt n = 0;
      petsc_check(VecGetLocalSize(rv, &n), "VecGetLocalSize");
      petsc_check(VecGetArrayRead(rv, &ra), "VecGetArrayRead");
      petsc_check(VecGetArray(zv, &za), "VecGetArray");
      detail::shift_to_equal_sum(ra, za, n);
      petsc_check(VecRestoreArray(zv, &za), "VecRestoreArray");
      petsc_check(VecRestoreArrayRead(rv, &ra), "VecRestoreArrayRead");
      PetscLogEventEnd(events().psolve, 0, 0, 0, 0);
      return 0;
    } catch (const std::exception& e) {
      self->last_error = e.what();
      return -1;
    }
  }

  static void on_error(int, const char*, const char* function, char* msg, void* user) {
    static_cast<Impl*>(user)->last_error = fmt::format("{}: {}", function, msg);
  }
};

static void check_flag(int flag, const char* call) {
  if (flag < 0) {
    throw numerics::IntegrationFailure(fmt::format("CVODE: {} failed (flag {})", call, flag), 0);
  }
}

CvodePetsc::CvodePetsc(const Transport2D& op, const DistributedGrid& grid, Vec c0, double t0,
                       const CvodePetscOptions& options)
    : impl_(std::make_unique<Impl>(op, grid)) {
  auto& m = *impl_;
  (void)events();
  m.state = grid.create_global();
  m.local = grid.create_local();
  petsc_check(VecCopy(c0, m.state.get()), "VecCopy");

  SUNContext ctx = nullptr;
  check_flag(SUNContext_Create(&m.comm, &ctx), "SUNContext_Create");
  m.ctx.reset(ctx);
  m.y.reset(N_VMake_Petsc(m.state.get(), ctx));
  if (m.y) {
    check_flag(N_VEnableFusedOps_Petsc(m.y.get(), SUNTRUE), "N_VEnableFusedOps_Petsc");
    detail::install_fast_petsc_ops(m.y.get());
  }
  m.mem.reset(CVodeCreate(CV_BDF, ctx));
  if (!m.y || !m.mem) throw numerics::IntegrationFailure("CVODE: allocation failed", t0);
  void* mem = m.mem.get();
  check_flag(CVodeInit(mem, &Impl::rhs, t0, m.y.get()), "CVodeInit");
  check_flag(CVodeSetUserData(mem, &m), "CVodeSetUserData");
  check_flag(CVodeSetErrHandlerFn(mem, &Impl::on_error, &m), "CVodeSetErrHandlerFn");
  check_flag(CVodeSStolerances(mem, options.rtol, options.atol), "CVodeSStolerances");
  check_flag(CVodeSetMaxNumSteps(mem, options.max_steps), "CVodeSetMaxNumSteps");
  // Advection puts eigenvalues near the imaginary axis, where BDF orders 3-5 are not stable:
  // let CVODE detect it and lower the order.
  check_flag(CVodeSetStabLimDet(mem, options.solver.stability_limit_detection ? SUNTRUE : SUNFALSE),
             "CVodeSetStabLimDet");
  check_flag(CVodeSetMaxOrd(mem, options.solver.max_order), "CVodeSetMaxOrd");

  m.LS.reset(SUNLinSol_SPGMR(m.y.get(), options.solver.precondition ? SUN_PREC_LEFT : SUN_PREC_NONE,
                             options.solver.krylov_dim, ctx));
  if (!m.LS) throw numerics::IntegrationFailure("SUNLinSol_SPGMR failed", t0);
  // Classical Gram-Schmidt uses NVECTOR_PETSC's fused dot products (VecMDot, enabled above on y
  // and inherited by every clone): one reduction per Krylov iteration instead of one per basis
  // vector. Modified Gram-Schmidt is the default: the solves are short (about 1.8 Krylov
  // iterations per Newton iteration), and with BDF order <= 2 the two measured the same on
  // 2 ranks (400 x 100, 0-10 s: 3575 vs 3677 steps, 5.4-6.8 s either way; docs/numerics2d.md).
  check_flag(
      SUNLinSol_SPGMRSetGSType(m.LS.get(), options.solver.gram_schmidt == GramSchmidt::Classical
                                               ? SUN_CLASSICAL_GS
                                               : SUN_MODIFIED_GS),
      "SUNLinSol_SPGMRSetGSType");
  check_flag(CVodeSetLinearSolver(mem, m.LS.get(), nullptr), "CVodeSetLinearSolver");
  check_flag(CVodeSetEpsLin(mem, options.solver.eps_lin), "CVodeSetEpsLin");
  if (options.solver.precondition) {
    petsc_check(DMCreateMatrix(grid.matrix_dm(), m.J.out()), "DMCreateMatrix");
    // Every rank sets its own rows only: assembly then skips the exchange of off-process values
    // (a two-sided handshake at each of the ~60 assemblies).
    petsc_check(MatSetOption(m.J.get(), MAT_NO_OFF_PROC_ENTRIES, PETSC_TRUE), "MatSetOption");
    petsc_check(KSPCreate(grid.comm(), m.ksp.out()), "KSPCreate");
    petsc_check(KSPSetType(m.ksp.get(), KSPPREONLY), "KSPSetType");
    petsc_check_options(KSPSetFromOptions(m.ksp.get()), "KSPSetFromOptions");
    check_flag(CVodeSetPreconditioner(mem, &Impl::psetup, &Impl::psolve), "CVodeSetPreconditioner");
  }
  m.t = t0;
}

CvodePetsc::~CvodePetsc() = default;

void CvodePetsc::advance_to(double tout) {
  auto& m = *impl_;
  sunrealtype t_reached = m.t;
  const int flag = CVode(m.mem.get(), tout, m.y.get(), &t_reached, CV_NORMAL);
  if (flag < 0) {
    CVodeGetCurrentTime(m.mem.get(), &t_reached);
    m.t = t_reached;
    throw numerics::detail::cvode_failure(flag, t_reached, tout, m.last_error);
  }
  m.t = t_reached;
}

void CvodePetsc::set_forcing(Forcing g) { impl_->forcing = std::move(g); }

Vec CvodePetsc::state() const { return impl_->state.get(); }
double CvodePetsc::time() const { return impl_->t; }

CvodePetscStats CvodePetsc::stats() const {
  void* mem = impl_->mem.get();
  CvodePetscStats s;
  numerics::detail::read_common_cvode_stats(mem, s);
  CVodeGetNumLinRhsEvals(mem, &s.lin_rhs_evals);
  CVodeGetNumLinIters(mem, &s.lin_iters);
  CVodeGetNumLinConvFails(mem, &s.lin_conv_fails);
  CVodeGetNumPrecEvals(mem, &s.prec_evals);
  CVodeGetNumPrecSolves(mem, &s.prec_solves);
  return s;
}

}  // namespace segmix::numerics2d
