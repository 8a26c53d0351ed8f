// Closures of docs/model.md section 2 against hand-computed values (python3, math module, recorded
// in the comments), and the exact integral of S(y) used by the face Peclet numbers.
//   S_size    = 0.26  d_S ln(d_L/d_S) sqrt(rho_bar g d_bar / P)
//   S_density = 0.081 d_bar ln(rho_H/rho_L) sqrt(rho_bar g d_bar / P)
//   D = C_D gdot d_bar^2,  P(y) = P_top + rho_B g (h - y),  rho_B = phi rho_bar

#include <gtest/gtest.h>

#include <cmath>

#include "segmix/physics/closures.hpp"
#include "segmix/physics/exact_solutions.hpp"
#include "segmix/physics/segregation_field.hpp"

using namespace segmix::physics;

TEST(Closures, SizeSegregationCoefficientMatchesHandValue) {
  // d = 2/4 mm, rho = 2500, g = 9.8, P = 551.25 Pa (the default case's P_bar): 1.3161281344e-4 m
  EXPECT_NEAR(
      segregation_coefficient_size(kSizeSegregationPrefactor, 0.002, 0.004, 2500.0, 9.8, 551.25),
      1.3161281344077998e-4, 1e-17);
}

TEST(Closures, DensitySegregationCoefficientMatchesHandValue) {
  // d = 3 mm, rho_L/rho_H = 500/4500 (ratio 9, rho_bar 2500), P = 551.25 Pa: 1.949620533e-4 m
  EXPECT_NEAR(segregation_coefficient_density(kDensitySegregationPrefactor, 0.003, 500.0, 4500.0,
                                              9.8, 551.25),
              1.949620533157119e-4, 1e-17);
}

TEST(Closures, SegregationScalesAsInverseSquareRootOfPressure) {
  const double s1 =
      segregation_coefficient_size(kSizeSegregationPrefactor, 0.002, 0.004, 2500.0, 9.8, 100.0);
  const double s4 =
      segregation_coefficient_size(kSizeSegregationPrefactor, 0.002, 0.004, 2500.0, 9.8, 400.0);
  EXPECT_NEAR(s1 / s4, 2.0, 1e-14);
}

TEST(Closures, DiffusionBulkDensityAndPressures) {
  EXPECT_NEAR(diffusion_coefficient(0.042, 5.0, 0.003), 1.89e-6, 1e-20);  // 0.042*5*9e-6
  EXPECT_DOUBLE_EQ(bulk_density(0.6, 2500.0), 1500.0);
  EXPECT_NEAR(lithostatic_pressure(1500.0, 9.8, 0.025), 367.5, 1e-12);
  EXPECT_NEAR(local_pressure(367.5, 1500.0, 9.8, 0.025, 0.0), 735.0, 1e-12);
  EXPECT_NEAR(local_pressure(367.5, 1500.0, 9.8, 0.025, 0.025), 367.5, 1e-12);
  EXPECT_NEAR(mid_height_pressure(367.5, 1500.0, 9.8, 0.025), 551.25, 1e-12);
  // lam = C_D d_bar^2 / (S h) = 0.042 * 9e-6 / (1.3161281344e-4 * 0.025) = 0.114883...
  EXPECT_NEAR(segregation_lambda(0.042, 0.003, 1.3161281344077998e-4, 0.025),
              0.042 * 9e-6 / (1.3161281344077998e-4 * 0.025), 1e-15);
}

TEST(Closures, BernoulliFunction) {
  EXPECT_DOUBLE_EQ(bernoulli(0.0), 1.0);
  EXPECT_NEAR(bernoulli(1.0), 0.5819767068693265, 1e-15);   // 1/(e-1)
  EXPECT_NEAR(bernoulli(-1.0), 1.5819767068693265, 1e-15);  // B(-x) = B(x) + x
  // Continuity across the series cut at |x| = 1e-3.
  EXPECT_NEAR(bernoulli(0.999e-3), bernoulli(1.001e-3), 1.1e-6);
  for (double x : {1e-8, 1e-4, 0.3, 5.0, 40.0})
    EXPECT_NEAR(bernoulli(-x) - bernoulli(x), x, 1e-13 * (1 + x));
  EXPECT_NEAR(bernoulli(800.0), 0.0, 1e-300);  // 800 e^-800: underflows to 0, no NaN
  EXPECT_FALSE(std::isnan(bernoulli(800.0)));
  EXPECT_NEAR(bernoulli(-800.0), 800.0, 1e-10);
}

TEST(SegregationField, LocalIntegralMatchesQuadrature) {
  SegregationFieldParams p{1.0e-3, 200.0, 1500.0, 9.8, 0.025, PressureMode::Local, std::nullopt};
  const SegregationField f(p);
  const double exact = f.integral(0.003, 0.021);
  const double quad =
      segmix::exact::gauss_legendre([&](double y) { return f.S(y); }, 0.003, 0.021, 64);
  EXPECT_NEAR(exact, quad, 1e-15 * std::fabs(quad) + 1e-18);
}

TEST(SegregationField, CutoffRemovesTheDeepLayerInLocalMode) {
  // P_top = 367.5, rho_B g h = 367.5, P_crit = 1.5 * 367.5: P(y_c) = P_crit at y_c = h/2.
  SegregationFieldParams p{1.0e-3, 367.5, 1500.0, 9.8, 0.025, PressureMode::Local, 551.25};
  const SegregationField f(p);
  EXPECT_NEAR(f.cutoff_height(), 0.0125, 1e-15);
  EXPECT_EQ(f.S(0.01), 0.0);
  EXPECT_GT(f.S(0.015), 0.0);
  EXPECT_EQ(f.integral(0.0, 0.0125), 0.0);
  EXPECT_NEAR(f.integral(0.0, 0.02), f.integral(0.0125, 0.02), 1e-18);
}

TEST(SegregationField, MeanModeCutoffIsAllOrNothing) {
  SegregationFieldParams p{1.0e-3, 367.5, 1500.0, 9.8, 0.025, PressureMode::Mean, 500.0};
  EXPECT_EQ(SegregationField(p).integral(0.0, 0.025), 0.0);  // P_bar = 551.25 > 500
  p.P_crit = 600.0;
  EXPECT_NEAR(SegregationField(p).integral(0.0, 0.025), 0.025 * 1e-3 / std::sqrt(551.25), 1e-18);
}

// Inertial weakening S = K P^(-1/2) / (1 + I/I_c) = K / (sqrt(P) + a), I = gdot d_bar
// sqrt(rho_bar / P), a = gdot d_bar sqrt(rho_bar) / I_c. Hand values (python3, math module):
// I(25 1/s, 3 mm, 2500 kg/m^3, 367.5 Pa) = 0.1956151991089879; a(25, 3 mm, 2500, I_c = 0.1) =
// 37.5 Pa^(1/2); mean mode, K = 1e-3, P_bar = 551.25: 0.025 K / (sqrt(P_bar) + a) =
// 4.099791297149769e-07 m^2. The closed-form local integral against quadrature on long and
// short intervals (P_top = 200 Pa); up to a top wall at P = 0, where S = K/a is finite but
// S'(y) is not (quadrature converges slowly there), against the antiderivative
// (2 K / (rho_B g)) [F(u_a) - F(u_b)], F(u) = u - a ln(u + a), u = sqrt(P), in long double;
// a -> 0 recovers the plain law.
TEST(SegregationField, InertialWeakeningMatchesHandValuesAndQuadrature) {
  EXPECT_NEAR(inertial_number(25.0, 0.003, 2500.0, 367.5), 0.1956151991089879, 1e-15);
  const double a = inertial_weakening_scale(25.0, 0.003, 2500.0, 0.1);
  EXPECT_NEAR(a, 37.5, 1e-12);
  // 1 + I/I_c = 1 + a / sqrt(P): the two forms agree
  EXPECT_NEAR(1.0 + inertial_number(25.0, 0.003, 2500.0, 367.5) / 0.1, 1.0 + a / std::sqrt(367.5),
              1e-14);
  SegregationFieldParams mean{1.0e-3, 367.5, 1500.0, 9.8, 0.025, PressureMode::Mean, std::nullopt};
  mean.inertial_scale = a;
  EXPECT_NEAR(SegregationField(mean).integral(0.0, 0.025), 4.099791297149769e-07, 1e-21);
  for (const double P_top : {200.0, 0.0}) {
    SegregationFieldParams p{1.0e-3, P_top, 1500.0, 9.8, 0.025, PressureMode::Local, std::nullopt};
    p.inertial_scale = a;
    const SegregationField f(p);
    EXPECT_NEAR(f.S(0.01), 1.0e-3 / (std::sqrt(f.pressure_used(0.01)) + a), 1e-18);
    for (const auto& [lo, hi] : {std::pair{0.003, 0.021}, std::pair{0.010, 0.010125},
                                 std::pair{0.0, 0.025}, std::pair{0.024999, 0.025}}) {
      double ref = 0.0;
      if (P_top > 0.0) {
        ref = segmix::exact::gauss_legendre([&](double y) { return f.S(y); }, lo, hi, 64);
      } else {
        // P = rho_B g (h - y) exactly as the field computes it, then in long double
        auto F = [&](double yy) {
          const long double u = std::sqrt(static_cast<long double>(f.pressure_used(yy)));
          return u - static_cast<long double>(a) * std::log(u + static_cast<long double>(a));
        };
        ref = static_cast<double>(2.0L * 1.0e-3L / (1500.0L * 9.8L) * (F(lo) - F(hi)));
      }
      EXPECT_NEAR(f.integral(lo, hi), ref, 1e-13 * std::fabs(ref)) << P_top << " " << lo;
    }
  }
  SegregationFieldParams tiny{1.0e-3, 200.0, 1500.0, 9.8, 0.025, PressureMode::Local, std::nullopt};
  tiny.inertial_scale = 1e-9;
  SegregationFieldParams none = tiny;
  none.inertial_scale = 0.0;
  EXPECT_NEAR(SegregationField(tiny).integral(0.0, 0.025),
              SegregationField(none).integral(0.0, 0.025),
              1e-9 * SegregationField(none).integral(0.0, 0.025));
}

// Power law S = K P^(-n) (docs/model.md section 7.2): the closed form
// (P_a^(1-n) - P_b^(1-n)) / ((1-n) rho_B g), computed through log1p/expm1, against quadrature on
// long and short intervals, with a step cutoff inside the interval, and up to a top wall at
// P = 0 (there against the antiderivative in long double); n = 1/2 is the manuscript's law to
// round-off; the smooth cutoff and the inertial weakening are refused with n != 1/2.
TEST(SegregationField, PowerLawIntegralMatchesQuadrature) {
  for (const double n : {0.0, 0.3, 0.85, 0.99}) {  // (n >= 1 diverges at P = 0: below)
    for (const double P_top : {200.0, 0.0}) {
      SegregationFieldParams p{1.0e-3,      P_top, 1500.0, 9.8, 0.025, PressureMode::Local,
                               std::nullopt};
      p.pressure_exponent = n;
      const SegregationField f(p);
      EXPECT_NEAR(f.S(0.01), 1.0e-3 * std::pow(f.pressure_used(0.01), -n), 1e-15 * f.S(0.01));
      for (const auto& [lo, hi] : {std::pair{0.003, 0.021}, std::pair{0.010, 0.010125},
                                   std::pair{0.0, 0.025}, std::pair{0.024, 0.025}}) {
        double ref = 0.0;
        if (P_top > 0.0) {
          ref = segmix::exact::gauss_legendre([&](double y) { return f.S(y); }, lo, hi, 64);
        } else {
          auto F = [&](double yy) {
            return std::pow(static_cast<long double>(f.pressure_used(yy)), 1.0L - n) / (1.0L - n);
          };
          ref = static_cast<double>(1.0e-3L / (1500.0L * 9.8L) * (F(lo) - F(hi)));
        }
        EXPECT_NEAR(f.integral(lo, hi), ref, 1e-12 * std::fabs(ref))
            << "n " << n << " P_top " << P_top << " [" << lo << ", " << hi << "]";
      }
    }
  }
  // a step cutoff inside the interval: the integral starts at y_c = h/2 (as in the test above)
  SegregationFieldParams c{1.0e-3, 367.5, 1500.0, 9.8, 0.025, PressureMode::Local, 551.25};
  c.pressure_exponent = 0.85;
  const SegregationField fc(c);
  EXPECT_NEAR(fc.integral(0.0, 0.02),
              segmix::exact::gauss_legendre([&](double y) { return fc.S(y); }, 0.0125, 0.02, 64),
              1e-13 * fc.integral(0.0, 0.02));
  // n -> 1/2 recovers the manuscript's closed form
  SegregationFieldParams half{1.0e-3, 200.0, 1500.0, 9.8, 0.025, PressureMode::Local, std::nullopt};
  SegregationFieldParams near = half;
  near.pressure_exponent = 0.5 + 1e-9;
  EXPECT_NEAR(SegregationField(near).integral(0.0, 0.025),
              SegregationField(half).integral(0.0, 0.025),
              1e-7 * SegregationField(half).integral(0.0, 0.025));
  SegregationFieldParams smooth{
      1.0e-3, 200.0, 1500.0, 9.8, 0.025, PressureMode::Local, 500.0, CutoffShape::Smooth};
  smooth.pressure_exponent = 0.6;
  EXPECT_THROW(SegregationField{smooth}, std::invalid_argument);
  SegregationFieldParams inertial = near;
  inertial.inertial_scale = 10.0;
  EXPECT_THROW(SegregationField{inertial}, std::invalid_argument);
  near.pressure_exponent = 2.0;
  EXPECT_THROW(SegregationField{near}, std::invalid_argument);
  // n = 1 and beyond (with overburden): ln(P_a/P_b) / (rho_B g), and the general form
  for (const double n : {1.0, 1.3}) {
    SegregationFieldParams q{1.0e-3, 200.0, 1500.0, 9.8, 0.025, PressureMode::Local, std::nullopt};
    q.pressure_exponent = n;
    const SegregationField f(q);
    const double ref =
        segmix::exact::gauss_legendre([&](double y) { return f.S(y); }, 0.003, 0.021, 64);
    EXPECT_NEAR(f.integral(0.003, 0.021), ref, 1e-12 * ref) << n;
  }
}

// Smooth cutoff S = K P^(-1/2) exp(-P/P_crit): the closed form (erf, erfc past u = 1/2) against
// quadrature, both branches; P_crit -> infinity recovers the plain law; in mean mode the hand
// value 0.025 K / sqrt(551.25) exp(-551.25/735) = 5.0297e-7 m^2 (python3, math module).
TEST(SegregationField, SmoothCutoffIntegralMatchesQuadrature) {
  for (const double P_crit : {300.0, 2000.0}) {  // u_b above and below 1/2 over [0.003, 0.021]
    SegregationFieldParams p{
        1.0e-3, 200.0, 1500.0, 9.8, 0.025, PressureMode::Local, P_crit, CutoffShape::Smooth};
    const SegregationField f(p);
    EXPECT_EQ(f.cutoff_height(), 0.0);
    EXPECT_NEAR(
        f.S(0.01),
        1.0e-3 / std::sqrt(f.pressure_used(0.01)) * std::exp(-f.pressure_used(0.01) / P_crit),
        1e-18);
    for (const auto& [a, b] : {std::pair{0.003, 0.021}, std::pair{0.010, 0.010125}}) {
      const double quad = segmix::exact::gauss_legendre([&](double y) { return f.S(y); }, a, b, 64);
      EXPECT_NEAR(f.integral(a, b), quad, 1e-13 * std::fabs(quad)) << P_crit << " " << a;
    }
  }
  SegregationFieldParams far{
      1.0e-3, 200.0, 1500.0, 9.8, 0.025, PressureMode::Local, 1e12, CutoffShape::Smooth};
  SegregationFieldParams none = far;
  none.P_crit.reset();
  EXPECT_NEAR(SegregationField(far).integral(0.0, 0.025),
              SegregationField(none).integral(0.0, 0.025),
              1e-9 * SegregationField(none).integral(0.0, 0.025));
  SegregationFieldParams mean{
      1.0e-3, 367.5, 1500.0, 9.8, 0.025, PressureMode::Mean, 735.0, CutoffShape::Smooth};
  EXPECT_NEAR(SegregationField(mean).integral(0.0, 0.025), 5.029732010600707e-07, 1e-20);
}

// The knee S = K P^(-1/2) [1 + (P/P_crit)^k]^(-(m - 1/2)/k), k = 4 (docs/model.md section 7.4):
// the manuscript's law far below P_crit, K P_crit^(m - 1/2) P^(-m) far above, 2^(-(m - 1/2)/k)
// of the manuscript's at P_crit; in mean mode the hand value 0.025 K / sqrt(551.25)
// (1 + (551.25/735)^4)^(-0.33/4) = 1.0409e-6 m^2 (python3, math module); local mode and the
// inertial weakening refused.
TEST(SegregationField, KneeTurnsTheManuscriptsLawIntoAPowerAbovePCrit) {
  const double K = 1.0e-3, m = 0.83, h = 0.025;
  auto field = [&](double P_top, double P_crit) {
    SegregationFieldParams p{
        K, P_top, 1500.0, 9.8, h, PressureMode::Mean, P_crit, CutoffShape::Knee};
    p.knee_exponent = m;
    return SegregationField(p);
  };
  const double P_half = 0.5 * 1500.0 * 9.8 * h;  // the bed's own half weight
  const auto at_crit = field(1000.0, 1000.0 + P_half);
  EXPECT_NEAR(at_crit.S(0.01),
              K / std::sqrt(1000.0 + P_half) * std::pow(2.0, -(m - 0.5) / kKneeSharpness),
              1e-15 * at_crit.S(0.01));
  const auto below = field(100.0, 1e6);  // P_bar / P_crit = 2.8e-4
  EXPECT_NEAR(below.S(0.0), K / std::sqrt(100.0 + P_half), 1e-12 * below.S(0.0));
  const auto above = field(1e6, 100.0);  // P_bar / P_crit = 1e4
  const double P_bar = 1e6 + P_half;
  EXPECT_NEAR(above.S(0.0), K * std::pow(100.0, m - 0.5) * std::pow(P_bar, -m),
              1e-12 * above.S(0.0));
  EXPECT_EQ(above.cutoff_height(), 0.0);
  EXPECT_NEAR(field(367.5, 735.0).integral(0.0, h), 1.0409168474816052e-06, 1e-19);
  SegregationFieldParams local{
      K, 200.0, 1500.0, 9.8, h, PressureMode::Local, 500.0, CutoffShape::Knee};
  EXPECT_THROW(SegregationField{local}, std::invalid_argument);
  SegregationFieldParams inertial{
      K, 200.0, 1500.0, 9.8, h, PressureMode::Mean, 500.0, CutoffShape::Knee};
  inertial.inertial_scale = 10.0;
  EXPECT_THROW(SegregationField{inertial}, std::invalid_argument);
}
