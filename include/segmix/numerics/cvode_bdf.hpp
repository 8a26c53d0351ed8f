#pragma once
// CvodeBdf: adapter that integrates a TridiagonalOperator with SUNDIALS CVODE (variable-order BDF,
// Newton iteration, banded direct linear solver with the operator's analytic Jacobian).
// The only file of the 1D solver that includes SUNDIALS headers is its implementation.

#include <memory>
#include <span>
#include <stdexcept>
#include <string>

#include "segmix/numerics/tridiagonal_operator.hpp"

namespace segmix::numerics {

/// Which direct solver factors I - gamma J. Both are exact for a tridiagonal J; `thomas` is ours
/// (O(N), optimised), `sundials_band` is SUNDIALS' band LU (kept as a cross-check).
enum class LinearSolverKind { Thomas, SundialsBand };

struct CvodeOptions {
  double rtol = 1e-8;             // -, relative tolerance
  double atol = 1e-10;            // -, absolute tolerance on c
  long max_steps = 1000000;       // -, internal steps allowed between two outputs
  double max_step = 0.0;          // s, 0 = unlimited
  bool analytic_jacobian = true;  // false: CVODE's difference-quotient band Jacobian
  LinearSolverKind linear_solver = LinearSolverKind::Thomas;
  /// Replace NVECTOR_SERIAL's hot operations and the band matrix's copy/zero/shift by segmix's
  /// optimised kernels (the Debian build of
  /// SUNDIALS is unoptimised; detail/fast_serial_kernels.hpp). false = SUNDIALS' own.
  bool optimized_vector_ops = true;
};

struct CvodeStats {
  long steps = 0;
  long rhs_evals = 0;     // f evaluations by the integrator
  long jac_evals = 0;     // Jacobian evaluations
  long lin_setups = 0;    // LU factorisations
  long nonlin_iters = 0;  // Newton iterations
  long nonlin_conv_fails = 0;
  long err_test_fails = 0;
  int last_order = 0;
  double last_step = 0.0;  // s
};

/// Thrown when CVODE cannot continue; `time_reached` is the last time it integrated to.
class IntegrationFailure : public std::runtime_error {
 public:
  IntegrationFailure(const std::string& what, double time_reached)
      : std::runtime_error(what), time_reached_(time_reached) {}
  double time_reached() const noexcept { return time_reached_; }

 private:
  double time_reached_;
};

class CvodeBdf {
 public:
  /// The operator must outlive the integrator. c0 is copied.
  CvodeBdf(const TridiagonalOperator& op, std::span<const double> c0, double t0,
           const CvodeOptions& options);
  ~CvodeBdf();
  CvodeBdf(const CvodeBdf&) = delete;
  CvodeBdf& operator=(const CvodeBdf&) = delete;

  /// Integrate to tout (interpolating past it is not allowed beyond tout: CVODE's normal mode)
  /// and write c(tout) into c_out. Throws IntegrationFailure.
  void advance_to(double tout, std::span<double> c_out);
  double time() const;
  CvodeStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace segmix::numerics
