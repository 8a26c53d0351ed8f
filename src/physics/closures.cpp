#include "segmix/physics/closures.hpp"

#include <algorithm>
#include <cmath>

namespace segmix::physics {

double size_segregation_prefactor(double A_s, double d_S, double d_L, double rho_bar, double g) {
  const double d_bar = 0.5 * (d_S + d_L);
  return A_s * d_S * std::log(d_L / d_S) * std::sqrt(rho_bar * g * d_bar);
}

double density_segregation_prefactor(double A_d, double d_bar, double rho_L, double rho_H,
                                     double g) {
  const double rho_bar = 0.5 * (rho_L + rho_H);
  return A_d * d_bar * std::log(rho_H / rho_L) * std::sqrt(rho_bar * g * d_bar);
}

double segregation_coefficient_size(double A_s, double d_S, double d_L, double rho_bar, double g,
                                    double P) {
  return size_segregation_prefactor(A_s, d_S, d_L, rho_bar, g) / std::sqrt(P);
}

double segregation_coefficient_density(double A_d, double d_bar, double rho_L, double rho_H,
                                       double g, double P) {
  return density_segregation_prefactor(A_d, d_bar, rho_L, rho_H, g) / std::sqrt(P);
}

double inertial_number(double shear_rate, double d_bar, double rho_bar, double P) {
  return shear_rate * d_bar * std::sqrt(rho_bar / P);
}

double inertial_weakening_scale(double shear_rate, double d_bar, double rho_bar, double I_c) {
  return shear_rate * d_bar * std::sqrt(rho_bar) / I_c;
}

double diffusion_coefficient(double C_D, double shear_rate, double d_bar) {
  return C_D * shear_rate * d_bar * d_bar;
}

double WallDamping::factor(double y) const {
  if (!damped()) return 1.0;
  const double f = 1.0 - (1.0 - ratio) * (std::exp(-y / length) + std::exp(-(height - y) / length));
  return std::clamp(f, std::min(ratio, 1.0), std::max(ratio, 1.0));
}

double WallDamping::harmonic_mean(double a, double b) const {
  if (!damped()) return 1.0;
  // 4-point Gauss-Legendre on [a, b]
  constexpr double x[2] = {0.3399810435848563, 0.8611363115940526};
  constexpr double w[2] = {0.6521451548625461, 0.3478548451374538};
  const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
  double s = 0.0;
  for (int k = 0; k < 2; ++k)
    s += w[k] * (1.0 / factor(mid - half * x[k]) + 1.0 / factor(mid + half * x[k]));
  return 2.0 / s;  // (b - a) / (half * s)
}

double bulk_density(double phi, double rho_bar) { return phi * rho_bar; }

double lithostatic_pressure(double rho_B, double g, double h) { return rho_B * g * h; }

double local_pressure(double P_top, double rho_B, double g, double h, double y) {
  return P_top + rho_B * g * (h - y);
}

double mid_height_pressure(double P_top, double rho_B, double g, double h) {
  return P_top + 0.5 * rho_B * g * h;
}

double segregation_lambda(double C_D, double d_bar, double S, double h) {
  return C_D * d_bar * d_bar / (S * h);
}

double logistic(double x) {
  if (x >= 0.0) return 1.0 / (1.0 + std::exp(-x));
  const double e = std::exp(x);  // x < 0: e^x / (1 + e^x) cannot overflow
  return e / (1.0 + e);
}

double bernoulli(double x) {
  // Near 0, x/(e^x - 1) = 1 - x/2 + x^2/12 - x^4/720: the series avoids 0/0. The cut at 1e-3
  // keeps the truncation error (x^6/30240 ~ 3e-23) far below round-off.
  if (std::fabs(x) < 1e-3) {
    const double x2 = x * x;
    return 1.0 - 0.5 * x + x2 / 12.0 - x2 * x2 / 720.0;
  }
  // For x > 0 write B(x) = x e^-x / (1 - e^-x): no overflow for large x, B -> 0 smoothly.
  if (x > 0.0) {
    const double e = std::exp(-x);
    return x * e / -std::expm1(-x);
  }
  return x / std::expm1(x);  // x < 0: B(x) = |x| / (1 - e^x) grows like |x|; no overflow
}

}  // namespace segmix::physics
