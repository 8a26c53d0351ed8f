#include "segmix/numerics/cvode_bdf.hpp"

#include <cvode/cvode.h>
#include <fmt/format.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunmatrix/sunmatrix_band.h>

#include <algorithm>
#include <cstdlib>

#include <vector>
#include "detail/cvode_stats.hpp"
#include "detail/fast_serial_kernels.hpp"

namespace segmix::numerics {

namespace {

// RAII holders for the SUNDIALS C objects (STYLE: every error path releases them).
struct ContextDeleter {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct VectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix m) const { SUNMatDestroy(m); }
};
struct SolverDeleter {
  void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
};
struct CvodeDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};

}  // namespace

struct CvodeBdf::Impl {
  const TridiagonalOperator& op;
  std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter> ctx;
  std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter> y;
  std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter> A;
  std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, SolverDeleter> LS;
  std::unique_ptr<void, CvodeDeleter> mem;
  std::vector<double> lower, diag, upper;  // Jacobian scratch, allocated once
  double t = 0.0;
  std::string last_error;  // CVODE's own message, kept for our exception instead of stderr

  explicit Impl(const TridiagonalOperator& o) : op(o) {}

  static int rhs(sunrealtype, N_Vector y, N_Vector ydot, void* user) {
    auto* self = static_cast<Impl*>(user);
    const auto n = self->op.size();
    self->op.rhs({N_VGetArrayPointer(y), n}, {N_VGetArrayPointer(ydot), n});
    return 0;
  }

  static void on_error(int, const char*, const char* function, char* msg, void* user) {
    static_cast<Impl*>(user)->last_error = fmt::format("{}: {}", function, msg);
  }

  static int jac(sunrealtype, N_Vector y, N_Vector, SUNMatrix J, void* user, N_Vector, N_Vector,
                 N_Vector) {
    auto* self = static_cast<Impl*>(user);
    const auto n = self->op.size();
    self->op.jacobian({N_VGetArrayPointer(y), n}, self->lower, self->diag, self->upper);
    for (std::size_t i = 0; i < n; ++i) {
      const auto ii = static_cast<sunindextype>(i);
      SM_ELEMENT_B(J, ii, ii) = self->diag[i];
      if (i > 0) SM_ELEMENT_B(J, ii, ii - 1) = self->lower[i];
      if (i + 1 < n) SM_ELEMENT_B(J, ii, ii + 1) = self->upper[i];
    }
    return 0;
  }
};

static void check_flag(int flag, const char* call) {
  if (flag < 0) throw IntegrationFailure(fmt::format("CVODE: {} failed (flag {})", call, flag), 0);
}

CvodeBdf::CvodeBdf(const TridiagonalOperator& op, std::span<const double> c0, double t0,
                   const CvodeOptions& options)
    : impl_(std::make_unique<Impl>(op)) {
  auto& m = *impl_;
  const auto n = static_cast<sunindextype>(op.size());
  m.lower.resize(op.size());
  m.diag.resize(op.size());
  m.upper.resize(op.size());
  SUNContext ctx = nullptr;
  check_flag(SUNContext_Create(nullptr, &ctx), "SUNContext_Create");
  m.ctx.reset(ctx);
  m.y.reset(N_VNew_Serial(n, ctx));
  if (m.y && options.optimized_vector_ops) detail::install_fast_serial_ops(m.y.get());
  std::copy(c0.begin(), c0.end(), N_VGetArrayPointer(m.y.get()));
  m.mem.reset(CVodeCreate(CV_BDF, ctx));
  if (!m.y || !m.mem) throw IntegrationFailure("CVODE: allocation failed", t0);
  void* mem = m.mem.get();
  check_flag(CVodeInit(mem, &Impl::rhs, t0, m.y.get()), "CVodeInit");
  check_flag(CVodeSetUserData(mem, &m), "CVodeSetUserData");
  check_flag(CVodeSetErrHandlerFn(mem, &Impl::on_error, &m), "CVodeSetErrHandlerFn");
  check_flag(CVodeSStolerances(mem, options.rtol, options.atol), "CVodeSStolerances");
  check_flag(CVodeSetMaxNumSteps(mem, options.max_steps), "CVodeSetMaxNumSteps");
  if (options.max_step > 0) check_flag(CVodeSetMaxStep(mem, options.max_step), "CVodeSetMaxStep");
  m.A.reset(SUNBandMatrix(n, 1, 1, ctx));
  if (m.A && options.optimized_vector_ops) detail::install_fast_band_ops(m.A.get());
  m.LS.reset(options.linear_solver == LinearSolverKind::Thomas
                 ? detail::make_tridiagonal_solver(m.y.get(), ctx)
                 : SUNLinSol_Band(m.y.get(), m.A.get(), ctx));
  check_flag(CVodeSetLinearSolver(mem, m.LS.get(), m.A.get()), "CVodeSetLinearSolver");
  if (options.analytic_jacobian) check_flag(CVodeSetJacFn(mem, &Impl::jac), "CVodeSetJacFn");
  m.t = t0;
}

CvodeBdf::~CvodeBdf() = default;

void CvodeBdf::advance_to(double tout, std::span<double> c_out) {
  auto& m = *impl_;
  sunrealtype t_reached = m.t;
  const int flag = CVode(m.mem.get(), tout, m.y.get(), &t_reached, CV_NORMAL);
  if (flag < 0) {
    CVodeGetCurrentTime(m.mem.get(), &t_reached);
    m.t = t_reached;
    throw detail::cvode_failure(flag, t_reached, tout, m.last_error);
  }
  m.t = t_reached;
  const double* y = N_VGetArrayPointer(m.y.get());
  std::copy(y, y + m.op.size(), c_out.begin());
}

double CvodeBdf::time() const { return impl_->t; }

CvodeStats CvodeBdf::stats() const {
  void* mem = impl_->mem.get();
  CvodeStats s;
  detail::read_common_cvode_stats(mem, s);
  CVodeGetNumJacEvals(mem, &s.jac_evals);
  CVodeGetNumLinSolvSetups(mem, &s.lin_setups);
  return s;
}

}  // namespace segmix::numerics
