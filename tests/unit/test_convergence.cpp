// Steady profiles against the exact solutions, with the observed order of accuracy asserted.
//
//   0 = d/dy[S(y) gdot c (1 - c) - D dc/dy], zero flux at y = 0, h, (1/h) int c dy = c0.
//   E1 (mean mode, constant S):  c = 1 / (1 + A exp(-yt/lam))
//   E2 (local mode, S = K P(y)^(-1/2), optionally S = 0 where P > P_crit):
//       logit c(y) = Phi(y) - ln A,  Phi(y) = (1/(C_D d_bar^2)) int_0^y S dy'
// Error: max over cell centres of |c_i - c_exact(y_i)|, N = 25, 50, 100, 200, 400; the fitted
// order must exceed 1.9 (the scheme is second order).

#include <gtest/gtest.h>

#include "segmix/numerics/continuum_1d.hpp"
#include "segmix/physics/closures.hpp"
#include "segmix/physics/exact_solutions.hpp"
#include "support.hpp"

using namespace segmix;

namespace {

exact::VariableSParams exact_params(const config::Case& c) {
  exact::VariableSParams p{};
  p.K = c.segregation_prefactor();
  p.P_top = c.overburden();
  p.rho_B = c.rho_B();
  p.g = c.flow.gravity;
  p.h = c.flow.height;
  p.C_D = c.model.C_D;
  p.d_bar = c.mixture.d_bar();
  p.local = c.model.pressure == config::PressureMode::Local;
  p.P_crit = c.p_crit();
  p.c0 = c.initial.c0;
  return p;
}

struct Study {
  std::vector<double> n, err;
  double order() const { return test_support::fitted_order(n, err); }
};

Study steady_study(std::vector<std::string> overrides) {
  Study s;
  for (long cells : {25, 50, 100, 200, 400}) {
    auto o = overrides;
    o.push_back("numerics.cells=" + std::to_string(cells));
    const auto c = test_support::make_case(o);
    const auto num = numerics::solve_steady_case(c);
    const exact::SteadyVariableS ex(exact_params(c));
    s.n.push_back(static_cast<double>(cells));
    s.err.push_back(test_support::max_error(num.grid, num.c, [&](double y) { return ex.c(y); }));
  }
  return s;
}

}  // namespace

TEST(SteadyConvergence, E1MeanModeSecondOrder) {
  for (const char* P : {"flow.overburden_lithostatic=0.2", "flow.overburden_lithostatic=1",
                        "flow.overburden_lithostatic=10"}) {
    const auto s = steady_study({P, "model.pressure=mean"});
    // Cross-check the E2 machinery against the closed-form E1 in mean mode.
    const auto c = test_support::make_case({P});
    const double lam = physics::segregation_lambda(
        c.model.C_D, c.mixture.d_bar(), numerics::segregation_field_of(c).S(0.0), c.flow.height);
    const exact::SteadyConstantS e1(lam, 0.5);
    const exact::SteadyVariableS e2(exact_params(c));
    for (double yt : {0.0, 0.3, 0.5, 0.9, 1.0}) EXPECT_NEAR(e1.c(yt), e2.c(yt * c.flow.height), 1e-12);
    EXPECT_GT(s.order(), 1.9) << P;
    EXPECT_LT(s.err.back(), 1e-4) << P;
  }
}

TEST(SteadyConvergence, E1AtUnequalMeanConcentration) {
  const auto s = steady_study({"initial.c0=0.3"});
  EXPECT_GT(s.order(), 1.9);
}

TEST(SteadyConvergence, E2LocalModeSecondOrder) {
  for (const char* P : {"flow.overburden=0", "flow.overburden_lithostatic=1",
                        "flow.overburden_lithostatic=10"}) {
    const auto s = steady_study({P, "model.pressure=local"});
    EXPECT_GT(s.order(), 1.9) << P;
  }
}

TEST(SteadyConvergence, E2LocalModeWithCutoffInsideTheBed) {
  // P_top = rho_B g h, P(0) = 2 rho_B g h; P_crit = 1.45 rho_B g h cuts S below y = 0.55 h
  // (a y_c that is not a cell face at any N of the study).
  const auto c = test_support::make_case({"model.pressure=local", "model.p_crit_lithostatic=1.45"});
  const physics::SegregationField f = numerics::segregation_field_of(c);
  EXPECT_NEAR(f.cutoff_height() / c.flow.height, 0.55, 1e-12);
  const auto s = steady_study({"model.pressure=local", "model.p_crit_lithostatic=1.45"});
  EXPECT_GT(s.order(), 1.9);
}

TEST(SteadyConvergence, SegregationIndexMatchesManuscriptScale) {
  // MODEL.md section 4 sanity numbers: yR_f ~ 0.84 at P = rho_B g h, ~ 0.49 at 10 rho_B g h.
  const auto c1 = test_support::make_case({"numerics.cells=400"});
  const auto c10 = test_support::make_case({"numerics.cells=400", "flow.overburden_lithostatic=10"});
  const double e1 = numerics::analytic_mean_pressure_yR(c1);
  const double e10 = numerics::analytic_mean_pressure_yR(c10);
  EXPECT_NEAR(e1, 0.84, 0.01);
  EXPECT_NEAR(e10, 0.49, 0.01);
  EXPECT_NEAR(numerics::solve_steady_case(c1).yR, e1, 1e-4);
  EXPECT_NEAR(numerics::solve_steady_case(c10).yR, e10, 1e-4);
}
