// Steady profiles against the exact solutions, with the observed order of accuracy asserted.
//
//   0 = d/dy[S(y) gdot c (1 - c) - D dc/dy], zero flux at y = 0, h, (1/h) int c dy = c0.
//   E1 (mean mode, constant S):  c = 1 / (1 + A exp(-yt/lam))
//   E2 (local mode, S = K P(y)^(-1/2), optionally S = 0 where P > P_crit):
//       logit c(y) = Phi(y) - ln A,  Phi(y) = (1/(C_D d_bar^2)) int_0^y S dy'
//   E3 (the walls' damping of D, D(y) = D f(y), docs/model.md section 7.3):
//       zero flux gives D f(y) dc/dy = S(y) gdot c (1 - c), so
//       logit c(y) = L0 + (gdot / D) F(y),  F(y) = int_0^y S(y') / f(y') dy'
//       (F by composite Simpson on 20,000 intervals, L0 by bisection on the mean c0). In mean
//       mode (S uniform) the exponentially fitted flux is exact at the centres up to the face's
//       Gauss rule for int dy / f (errors ~1e-12); in local mode it is second order.
// Error: max over cell centres of |c_i - c_exact(y_i)|, N = 25, 50, 100, 200, 400; the fitted
// order must exceed 1.9 (the scheme is second order).

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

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
  p.inertial_scale = c.segregation_field_params().inertial_scale;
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
    for (const char* c0 : {"initial.c0=0.3", "initial.c0=0.7"}) {
      const auto s = steady_study({P, c0, "model.pressure=mean"});
      EXPECT_GT(s.order(), 1.9) << P << " " << c0 << ::testing::PrintToString(s.err);
      EXPECT_LT(s.err.back(), 1e-4) << P;
    }
  }
}

TEST(SteadyConvergence, E1MeanModeEqualMixIsExactAtCellCentres) {
  // Constant S: the fitted flux makes logit(c_{i+1}) - logit(c_i) = Pe exactly, so the discrete
  // profile is E1 sampled at the centres up to the shift fixed by the discrete mass. For c0 = 1/2
  // the logistic is antisymmetric about the mid-height, the midpoint sum equals the integral,
  // and the shift is exact too: the error is round-off at every N (stronger than 2nd order).
  for (const char* P : {"flow.overburden_lithostatic=0.2", "flow.overburden_lithostatic=10"}) {
    const auto s = steady_study({P, "model.pressure=mean"});
    for (double e : s.err) EXPECT_LT(e, 1e-13) << P;
    // ... and E1 itself agrees with the E2 machinery in mean mode.
    const auto c = test_support::make_case({P});
    const double lam = physics::segregation_lambda(
        c.model.C_D, c.mixture.d_bar(), numerics::segregation_field_of(c).S(0.0), c.flow.height);
    const exact::SteadyConstantS e1(lam, 0.5);
    const exact::SteadyVariableS e2(exact_params(c));
    for (double yt : {0.0, 0.3, 0.5, 0.9, 1.0}) {
      EXPECT_NEAR(e1.c(yt), e2.c(yt * c.flow.height), 1e-12);
    }
  }
}

TEST(SteadyConvergence, E2LocalModeSecondOrder) {
  for (const char* P :
       {"flow.overburden=0", "flow.overburden_lithostatic=1", "flow.overburden_lithostatic=10"}) {
    const auto s = steady_study({P, "model.pressure=local"});
    EXPECT_GT(s.order(), 1.9) << P << ::testing::PrintToString(s.err);
  }
}

TEST(SteadyConvergence, E2LocalModeWithCutoffInsideTheBed) {
  // P_top = rho_B g h, P(0) = 2 rho_B g h. The cutoff makes S jump to 0 at y_c, so c has a kink
  // there; the error constant then depends on where y_c falls inside its cell.
  // (a) P_crit = 1.44 rho_B g h: y_c = 0.56 h, a cell face at every N = 25 * 2^k: the fitted
  //     order over N = 25..400 must exceed 1.9.
  // (b) P_crit = 1.45 rho_B g h: y_c = 0.55 h, mid-cell at N = 50 and a face beyond; fitted from
  //     N = 50 on (N = 25 puts y_c at 3/4 of a cell, where the error constant happens to be small).
  for (const char* pc : {"model.p_crit_lithostatic=1.44", "model.p_crit_lithostatic=1.45"}) {
    const auto c = test_support::make_case({"model.pressure=local", pc});
    const physics::SegregationField f = numerics::segregation_field_of(c);
    EXPECT_GT(f.cutoff_height(), 0.5 * c.flow.height);
    EXPECT_LT(f.cutoff_height(), 0.6 * c.flow.height);
    const auto s = steady_study({"model.pressure=local", pc});
    const bool face_aligned = std::string(pc).ends_with("1.44");
    const std::ptrdiff_t first = face_aligned ? 0 : 1;
    const std::vector<double> n(s.n.begin() + first, s.n.end());
    const std::vector<double> e(s.err.begin() + first, s.err.end());
    EXPECT_GT(test_support::fitted_order(n, e), 1.9) << pc << ::testing::PrintToString(s.err);
    EXPECT_LT(s.err.back(), 1e-5) << pc;
  }
}

// The inertial weakening S = K / (sqrt(P) + a), a = gdot d_bar sqrt(rho_bar) / I_c: the scheme
// (its exact cell integrals) against E2 with the same S (an antiderivative written
// independently), second order in local mode (also up to a top wall at P = 0), at I_c = 0.05
// and 0.5 (strong and mild weakening); in mean mode S is constant and the scheme exact at the
// cell centres (as for E1).
TEST(SteadyConvergence, E2WithInertialWeakeningSecondOrder) {
  for (const char* ic : {"model.I_c=0.05", "model.I_c=0.5"}) {
    for (const char* P : {"flow.overburden_lithostatic=1", "flow.overburden=0"}) {
      const auto s = steady_study({"model.pressure=local", ic, P});
      EXPECT_GT(s.order(), 1.9) << ic << P << ::testing::PrintToString(s.err);
      EXPECT_LT(s.err.back(), 1e-5) << ic << P;
    }
    const auto s = steady_study({"model.pressure=mean", ic, "flow.overburden_lithostatic=1"});
    EXPECT_LT(*std::max_element(s.err.begin(), s.err.end()), 1e-14) << ic;
  }
  const auto c = test_support::make_case({"model.I_c=0.05", "model.pressure=local"});
  const auto plain = test_support::make_case({"model.pressure=local"});
  // weaker segregation: the steady bed is less segregated than the manuscript's
  const exact::SteadyVariableS weak(exact_params(c)), full(exact_params(plain));
  EXPECT_LT(weak.segregation_index(), full.segregation_index());
}

TEST(SteadyConvergence, SegregationIndexMatchesManuscriptScale) {
  // docs/model.md section 4 sanity numbers: yR_f ~ 0.84 at P = rho_B g h, ~ 0.49 at 10 rho_B g h.
  const auto c1 = test_support::make_case({"numerics.cells=400"});
  const auto c10 =
      test_support::make_case({"numerics.cells=400", "flow.overburden_lithostatic=10"});
  const double e1 = numerics::analytic_mean_pressure_yR(c1);
  const double e10 = numerics::analytic_mean_pressure_yR(c10);
  EXPECT_NEAR(e1, 0.84, 0.01);
  EXPECT_NEAR(e10, 0.49, 0.01);
  EXPECT_NEAR(numerics::solve_steady_case(c1).yR, e1, 1e-4);
  EXPECT_NEAR(numerics::solve_steady_case(c10).yR, e10, 1e-4);
}

namespace {
// E3: the steady profile with the walls' damping of D, by quadrature (see the top).
struct SteadyDampedD {
  std::vector<double> y, F;  // the quadrature nodes and F(y) at them
  double K = 0.0, L0 = 0.0, h = 0.0;
  explicit SteadyDampedD(const config::Case& c) : h(c.flow.height) {
    const physics::WallDamping f = c.wall_damping();
    const physics::SegregationField field = numerics::segregation_field_of(c);
    K = c.flow.shear_rate / c.diffusivity();
    const int n = 20000;  // even
    const double dy = h / n;
    y.resize(n + 1);
    F.assign(n + 1, 0.0);
    for (int i = 0; i <= n; ++i) y[i] = i * dy;
    for (int i = 0; i + 2 <= n; i += 2) {  // Simpson over each pair of intervals
      const double a = field.S(y[i]) / f.factor(y[i]);
      const double m = field.S(y[i + 1]) / f.factor(y[i + 1]);
      const double b = field.S(y[i + 2]) / f.factor(y[i + 2]);
      F[i + 1] = F[i] + dy / 12.0 * (5.0 * a + 8.0 * m - b);  // the first half, exact to O(dy^4)
      F[i + 2] = F[i] + dy / 3.0 * (a + 4.0 * m + b);
    }
    auto mean_c = [&](double l0) {
      double s = 0.0;
      for (int i = 0; i + 2 <= n; i += 2)
        s += dy / 3.0 * (at(l0, i) + 4.0 * at(l0, i + 1) + at(l0, i + 2));
      return s / h;
    };
    double lo = -K * F.back() - 50.0, hi = 50.0;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      (mean_c(mid) < c.initial.c0 ? lo : hi) = mid;
    }
    L0 = 0.5 * (lo + hi);
  }
  double at(double l0, int i) const { return 1.0 / (1.0 + std::exp(-(l0 + K * F[i]))); }
  double c(double yy) const {  // F interpolated by a cubic through the four nearest nodes
    const double dy = y[1] - y[0];
    const int i = std::clamp(static_cast<int>(yy / dy) - 1, 0, static_cast<int>(y.size()) - 4);
    double Fy = 0.0;
    for (int a = 0; a < 4; ++a) {
      double w = 1.0;
      for (int b = 0; b < 4; ++b)
        if (b != a) w *= (yy - y[i + b]) / (y[i + a] - y[i + b]);
      Fy += w * F[i + a];
    }
    return 1.0 / (1.0 + std::exp(-(L0 + K * Fy)));
  }
};
}  // namespace

// D tenfold smaller at the walls, decaying over l = 2 mm (the DEM's measured D_y falls about
// tenfold within three grain diameters of a flat wall): second order once the decay length is
// resolved (N = 100 .. 800: l / dy = 8 .. 64; from N = 25, l = 2 dy, the local mode's errors
// fall slower, pre-asymptotically); the order fitted over the four must exceed 1.8. Mean
// mode: exact at the centres (see the top).
TEST(SteadyConvergence, E3DampedDiffusivityAtTheWallsSecondOrder) {
  for (const char* mode : {"model.pressure=mean", "model.pressure=local"}) {
    for (const char* P : {"flow.overburden_lithostatic=1", "flow.overburden_lithostatic=10"}) {
      Study s;
      for (long cells : {100, 200, 400, 800}) {
        const auto c =
            test_support::make_case({P, mode, "model.D_wall_ratio=0.1", "model.D_wall_length=0.002",
                                     "numerics.cells=" + std::to_string(cells)});
        const auto num = numerics::solve_steady_case(c);
        const SteadyDampedD ex(c);
        s.n.push_back(static_cast<double>(cells));
        s.err.push_back(
            test_support::max_error(num.grid, num.c, [&](double y) { return ex.c(y); }));
      }
      std::printf("%s %s: order %.3f, max error %.3g at N = 800\n", mode, P, s.order(),
                  s.err.back());
      EXPECT_GT(s.order(), 1.8) << mode << " " << P << ::testing::PrintToString(s.err);
      std::printf("  errors %s\n", ::testing::PrintToString(s.err).c_str());
      EXPECT_LT(s.err.back(), 1e-4) << mode << " " << P;
    }
  }
  // r = 1 is the manuscript's uniform D, bitwise
  const auto a = numerics::solve_steady_case(test_support::make_case({"model.D_wall_ratio=1"}));
  const auto b = numerics::solve_steady_case(test_support::make_case({}));
  EXPECT_TRUE(a.c == b.c);
}
