// The exact solutions themselves (docs/model.md section 3), before anything is compared with them:
// E1 holds the mean concentration and satisfies the zero-flux ODE lam c' = c (1 - c);
// E1's log form survives lam = 0.002 (where e^{1/lam} overflows); E2 holds c0 with a cutoff.

#include <gtest/gtest.h>

#include <cmath>

#include "segmix/physics/exact_solutions.hpp"

using namespace segmix::exact;

TEST(ExactSolutions, E1HoldsMeanAndSolvesZeroFluxOde) {
  for (double lam : {0.5, 0.1, 0.02, 0.002}) {
    for (double c0 : {0.5, 0.3}) {
      const SteadyConstantS e(lam, c0);
      EXPECT_NEAR(gauss_legendre([&](double y) { return e.c(y); }, 0.0, 1.0, 512), c0, 1e-12)
          << lam;
      const double y = 0.4, d = 1e-6;
      const double dc = (e.c(y + d) - e.c(y - d)) / (2 * d);
      EXPECT_NEAR(lam * dc, e.c(y) * (1 - e.c(y)), 1e-7) << lam;
    }
  }
  EXPECT_NEAR(SteadyConstantS(0.1, 0.5).log_A(), 5.0, 1e-12);  // A = exp(1/(2 lam))
}

TEST(ExactSolutions, E1SegregationIndexLimits) {
  EXPECT_NEAR(SteadyConstantS(1e-3, 0.5).segregation_index(), 1.0, 5e-3);  // sharp: segregated
  EXPECT_NEAR(SteadyConstantS(50.0, 0.5).segregation_index(), 0.0, 5e-3);  // diffuse: mixed
}

TEST(ExactSolutions, E2WithCutoffHoldsMeanAndIsFlatBelowTheCutoff) {
  VariableSParams p{};
  p.K = 3.0e-3;
  p.P_top = 367.5;
  p.rho_B = 1500.0;
  p.g = 9.8;
  p.h = 0.025;
  p.C_D = 0.042;
  p.d_bar = 0.003;
  p.local = true;
  p.P_crit = 1.5 * 367.5;  // cuts below y = h/2
  p.c0 = 0.5;
  const SteadyVariableS e(p);
  EXPECT_NEAR(gauss_legendre([&](double y) { return e.c(y); }, 0.0, 0.0125, 64) +
                  gauss_legendre([&](double y) { return e.c(y); }, 0.0125, 0.025, 256),
              0.5 * 0.025, 1e-13);
  EXPECT_DOUBLE_EQ(e.c(0.001), e.c(0.012));  // S = 0: no gradient in the cut layer
  EXPECT_GT(e.c(0.024), e.c(0.013));
}
