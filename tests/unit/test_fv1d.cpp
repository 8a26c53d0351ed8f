// The 1D finite-volume operator  dc_i/dt = -(F_{i+1/2} - F_{i-1/2})/dy  (face_flux.hpp):
//  * analytic tridiagonal Jacobian against central finite differences of the right-hand side;
//  * conservation: sum_i rhs_i = 0 (zero-flux walls), so CVODE keeps int c dy to round-off;
//  * bounds: a sharp fully segregated start stays in [0, 1] (to the integration tolerance);
//  * the direct Newton steady solve agrees with time integration to steady state.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "segmix/numerics/continuum_1d.hpp"
#include "support.hpp"

using namespace segmix;

namespace {
// A local-pressure case with a cutoff inside the bed, so every kind of face appears.
config::Case varied_case(long cells) {
  return test_support::make_case({"model.pressure=local", "model.p_crit_lithostatic=1.6",
                                  "numerics.cells=" + std::to_string(cells)});
}
}  // namespace

TEST(FiniteVolume1D, AnalyticJacobianMatchesFiniteDifferences) {
  const auto c = varied_case(40);
  const auto op = numerics::operator_of(c);
  const std::size_t n = op.size();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  std::vector<double> state(n), lower(n), diag(n), upper(n), fp(n), fm(n);
  for (auto& v : state) v = u(rng);
  op.jacobian(state, lower, diag, upper);
  double max_rel = 0.0;
  const double eps = 1e-6;
  for (std::size_t j = 0; j < n; ++j) {
    auto sp = state, sm = state;
    sp[j] += eps;
    sm[j] -= eps;
    op.rhs(sp, fp);
    op.rhs(sm, fm);
    for (std::size_t i = 0; i < n; ++i) {
      const double fd = (fp[i] - fm[i]) / (2 * eps);
      double an = 0.0;
      if (i == j) an = diag[i];
      if (j + 1 == i) an = lower[i];
      if (i + 1 == j) an = upper[i];
      const double scale = std::fabs(diag[j]) + 1e-30;
      max_rel = std::max(max_rel, std::fabs(fd - an) / scale);
    }
  }
  // Central differences of a quadratic-in-c rhs are exact up to round-off (~1e-10 relative).
  EXPECT_LT(max_rel, 1e-8);
}

TEST(FiniteVolume1D, RightHandSideSumsToZero) {
  const auto c = varied_case(100);
  const auto op = numerics::operator_of(c);
  std::vector<double> state = numerics::rising_bottom_profile(op.grid(), 0.5), f(op.size());
  op.rhs(state, f);
  double sum = 0.0, scale = 0.0;
  for (double v : f) sum += v, scale = std::max(scale, std::fabs(v));
  EXPECT_LT(std::fabs(sum), 1e-14 * scale * static_cast<double>(op.size()));
}

TEST(FiniteVolume1D, MassConservedToRoundOffOver50Seconds) {
  // rising_bottom: the unstable order, so the whole bed overturns during the run.
  const auto c = test_support::make_case({"initial.kind=rising_bottom", "numerics.cells=200",
                                          "run.t_end=50", "run.output_interval=1"});
  const auto r = numerics::run_transient_case(c);
  ASSERT_FALSE(r.failure.has_value());
  EXPECT_LT(r.mass_drift, 1e-12);
  EXPECT_GT(r.yR.back(), 0.5);  // it did segregate (the stable order was reached)
}

TEST(FiniteVolume1D, SharpSegregatedStartStaysInBounds) {
  // Small lam (steep interface) at the fully segregated unstable start: the scheme's face
  // coefficients are positive at any cell Peclet number, so no over/undershoot beyond the
  // integration tolerance atol = 1e-10 may appear.
  for (const char* start : {"initial.kind=rising_bottom", "initial.kind=rising_top"}) {
    const auto c = test_support::make_case({start, "flow.overburden=0", "numerics.cells=100",
                                            "model.pressure=local", "run.t_end=20",
                                            "run.output_interval=0.05"});
    const auto r = numerics::run_transient_case(c);
    ASSERT_FALSE(r.failure.has_value());
    double lo = 1.0, hi = 0.0;
    for (const auto& row : r.c) {
      lo = std::min(lo, *std::min_element(row.begin(), row.end()));
      hi = std::max(hi, *std::max_element(row.begin(), row.end()));
    }
    EXPECT_GE(lo, -10 * c.numerics.atol) << start;
    EXPECT_LE(hi, 1.0 + 10 * c.numerics.atol) << start;
  }
}

TEST(FiniteVolume1D, NewtonSteadyStateEqualsLongTimeIntegration) {
  for (const char* mode : {"model.pressure=mean", "model.pressure=local"}) {
    auto c = test_support::make_case({mode, "numerics.cells=120", "model.p_crit_lithostatic=1.7",
                                      "run.t_end=2000", "run.output_interval=2000",
                                      "numerics.rtol=1e-10", "numerics.atol=1e-13"});
    const auto steady = numerics::solve_steady_case(c);
    const auto r = numerics::run_transient_case(c);
    ASSERT_FALSE(r.failure.has_value());
    double diff = 0.0;
    for (std::size_t i = 0; i < steady.c.size(); ++i) {
      diff = std::max(diff, std::fabs(steady.c[i] - r.c.back()[i]));
    }
    EXPECT_LT(diff, 1e-8) << mode;
    EXPECT_LT(std::fabs(steady.yR - r.yR.back()), 1e-8) << mode;
  }
}

TEST(FiniteVolume1D, SteadyTimeIsFirstTimeWithinOnePercent) {
  const std::vector<double> t{0, 1, 2, 3, 4, 5};
  const std::vector<double> yR{0.0, 0.5, 0.7, 0.795, 0.801, 0.8};
  EXPECT_DOUBLE_EQ(*numerics::steady_time(t, yR), 3.0);  // 0.795 is within 0.008 of 0.8
}

TEST(CvodeAdapter, OptimisedKernelsAndThomasSolverMatchSundialsOwn) {
  // Same integration with segmix's kernels + Thomas solver and with SUNDIALS' serial vector ops
  // + band LU: identical algorithm, so the trajectories agree to round-off amplified by the
  // step-size control (far below the tolerances), and the step counts are the same.
  const auto c = test_support::make_case({"initial.kind=rising_bottom", "numerics.cells=100"});
  const auto op = numerics::operator_of(c);
  auto run = [&](bool fast) {
    numerics::CvodeOptions o;
    o.optimized_vector_ops = fast;
    o.linear_solver =
        fast ? numerics::LinearSolverKind::Thomas : numerics::LinearSolverKind::SundialsBand;
    auto y = numerics::rising_bottom_profile(op.grid(), 0.5);
    numerics::CvodeBdf cv(op, y, 0.0, o);
    cv.advance_to(20.0, y);
    return std::make_pair(y, cv.stats().steps);
  };
  const auto [fast, fast_steps] = run(true);
  const auto [ref, ref_steps] = run(false);
  double diff = 0.0;
  for (std::size_t i = 0; i < fast.size(); ++i) diff = std::max(diff, std::fabs(fast[i] - ref[i]));
  EXPECT_LT(diff, 1e-9);
  EXPECT_NEAR(static_cast<double>(fast_steps), static_cast<double>(ref_steps), 3.0);
}
