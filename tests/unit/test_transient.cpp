// Transients against exact solutions.
//
// E3 (Cole-Hopf): nondimensional c_t + [c(1-c)]_y = lam c_yy on 0 < y < 1, zero total flux,
//    c(y, 0) = c0. Built directly in these units: h = 1, S gdot = 1 (tt = t), D = lam.
//    Checked at several times for lam = 0.05 and lam = 0.02; observed order in space >= 1.9.
// E4: S = 0, c(y, 0) = 1/2 + a cos(pi y/h): the mode decays as exp(-D (pi/h)^2 t).

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "segmix/numerics/continuum_1d.hpp"
#include "segmix/physics/exact_solutions.hpp"
#include "support.hpp"

using namespace segmix;

namespace {

// Constant S = 1 in mean mode: P_bar = P_top + rho_B g h / 2 = 0.5 + 0.5 = 1, K = 1.
numerics::SegregationDiffusion1D unit_operator(std::size_t cells, double lam) {
  physics::SegregationFieldParams p{1.0,         0.5, 1.0, 1.0, 1.0, physics::PressureMode::Mean,
                                    std::nullopt};
  return numerics::SegregationDiffusion1D(numerics::Grid1D{cells, 1.0},
                                          physics::SegregationField(p), 1.0, lam);
}

// Max error against E3 at each of `times`, for one N.
std::vector<double> e3_errors(std::size_t cells, double lam, double c0,
                              const std::vector<double>& times) {
  const auto op = unit_operator(cells, lam);
  std::vector<double> c = numerics::uniform_profile(op.grid(), c0);
  numerics::CvodeOptions opts;
  opts.rtol = 1e-11;
  opts.atol = 1e-13;
  numerics::CvodeBdf cv(op, c, 0.0, opts);
  const exact::TransientConstantS ex(lam, c0);
  std::vector<double> errs;
  for (double t : times) {
    cv.advance_to(t, c);
    errs.push_back(test_support::max_error(op.grid(), c, [&](double y) { return ex.c(y, t); }));
  }
  return errs;
}

}  // namespace

TEST(ExactSolutions, E3TendsToE1AndSatisfiesThePde) {
  const double lam = 0.05, c0 = 0.5;
  const exact::TransientConstantS e3(lam, c0);
  const exact::SteadyConstantS e1(lam, c0);
  for (double y : {0.0, 0.2, 0.5, 0.8, 1.0}) EXPECT_NEAR(e3.c(y, 40.0), e1.c(y), 1e-12);
  // PDE residual by centred differences at an interior point (second-order FD, h = 1e-3).
  const double y = 0.37, t = 0.4, d = 1e-3;
  const double ct = (e3.c(y, t + d) - e3.c(y, t - d)) / (2 * d);
  auto flux = [&](double yy) { return e3.c(yy, t) * (1 - e3.c(yy, t)); };
  const double fy = (flux(y + d) - flux(y - d)) / (2 * d);
  const double cyy = (e3.c(y + d, t) - 2 * e3.c(y, t) + e3.c(y - d, t)) / (d * d);
  EXPECT_NEAR(ct + fy, lam * cyy, 1e-5);
  // Mass is conserved by the exact solution too.
  const double m = exact::gauss_legendre([&](double yy) { return e3.c(yy, 0.3); }, 0, 1, 64);
  EXPECT_NEAR(m, c0, 1e-10);
}

TEST(TransientConvergence, E3Lambda005SecondOrderInSpace) {
  const std::vector<double> times{0.25, 0.5, 1.0, 2.0};
  std::vector<double> n;
  std::vector<std::vector<double>> err(times.size());
  for (std::size_t cells : {25, 50, 100, 200}) {
    const auto e = e3_errors(cells, 0.05, 0.5, times);
    n.push_back(static_cast<double>(cells));
    for (std::size_t k = 0; k < times.size(); ++k) err[k].push_back(e[k]);
  }
  for (std::size_t k = 0; k < times.size(); ++k) {
    EXPECT_GT(test_support::fitted_order(n, err[k]), 1.9)
        << "t = " << times[k] << ::testing::PrintToString(err[k]);
    // docs/model.md section 3 quotes about 1e-4 for "a 200-cell second-order scheme"; this flux
    // gives 1.0e-4 at t = 1 in the max norm (reported in the notes; the order, the real check,
    // is 2.0).
    EXPECT_LT(err[k].back(), 1.5e-4) << "t = " << times[k];
  }
}

TEST(TransientConvergence, E3SmallerLambdaAndUnequalMix) {
  const std::vector<double> times{0.5, 1.5};
  std::vector<double> n;
  std::vector<std::vector<double>> err(times.size());
  for (std::size_t cells : {50, 100, 200, 400}) {
    const auto e = e3_errors(cells, 0.02, 0.4, times);
    n.push_back(static_cast<double>(cells));
    for (std::size_t k = 0; k < times.size(); ++k) err[k].push_back(e[k]);
  }
  for (std::size_t k = 0; k < times.size(); ++k) {
    EXPECT_GT(test_support::fitted_order(n, err[k]), 1.9)
        << "t = " << times[k] << ::testing::PrintToString(err[k]);
  }
}

TEST(TransientConvergence, E4PureDiffusionDecayRate) {
  // S = 0 via a cutoff below every pressure in the bed (mean mode, P_crit < P_bar).
  std::vector<double> n, err;
  for (long cells : {25, 50, 100, 200}) {
    const auto c = test_support::make_case({"model.p_crit=1", "flow.shear_rate=25",
                                            "numerics.cells=" + std::to_string(cells),
                                            "numerics.rtol=1e-11", "numerics.atol=1e-14"});
    const auto op = numerics::operator_of(c);
    const auto& g = op.grid();
    const double h = g.height, a = 0.1, t = 5.0;
    std::vector<double> state(g.cells);
    // Exact cell averages of cos(pi y/h), so the initial mode is exactly the discrete datum.
    for (std::size_t i = 0; i < g.cells; ++i) {
      state[i] = 0.5 + a *
                           (std::sin(std::numbers::pi * g.face(i + 1) / h) -
                            std::sin(std::numbers::pi * g.face(i) / h)) /
                           (std::numbers::pi * g.dy() / h);
    }
    const double amp0 = state[0] - 0.5;
    numerics::CvodeOptions opts{1e-11, 1e-14};
    numerics::CvodeBdf cv(op, state, 0.0, opts);
    cv.advance_to(t, state);
    const double rate_num = -std::log((state[0] - 0.5) / amp0) / t;
    const double rate_exact = -std::log(exact::diffusion_mode_decay(c.diffusivity(), h, 1, t)) / t;
    n.push_back(static_cast<double>(cells));
    err.push_back(std::fabs(rate_num - rate_exact) / rate_exact);
    // Seed numbers: first-mode e-folding time h^2/(D pi^2) ~ 6.7 s at gdot = 25 (docs/model.md E4).
    EXPECT_NEAR(1.0 / rate_exact, 6.70, 0.01);
  }
  EXPECT_LT(err.back(), 1e-4);
  EXPECT_GT(test_support::fitted_order(n, err), 1.9);
}
