#include "segmix/physics/segregation_field.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "segmix/physics/closures.hpp"

namespace segmix::physics {

SegregationField::SegregationField(const SegregationFieldParams& p) : p_(p) {
  if (!(p_.pressure_exponent >= 0.0 && p_.pressure_exponent < 2.0))
    throw std::invalid_argument("SegregationField: the pressure exponent must be in [0, 2)");
  if (power_law() && (smooth() || knee() || p_.inertial_scale > 0.0))
    throw std::invalid_argument(
        "SegregationField: a pressure exponent other than 1/2 has no closed-form integral with "
        "the smooth cutoff, the knee or the inertial weakening");
  if (knee() && (p_.mode != PressureMode::Mean || p_.inertial_scale > 0.0))
    throw std::invalid_argument(
        "SegregationField: the knee is for the mean pressure, without the inertial weakening");
  if (!(p_.knee_exponent >= 0.0 && p_.knee_exponent < 2.0))
    throw std::invalid_argument("SegregationField: the knee's exponent must be in [0, 2)");
}

bool SegregationField::power_law() const { return p_.pressure_exponent != 0.5; }

double SegregationField::pressure_used(double y) const {
  return p_.mode == PressureMode::Mean ? mid_height_pressure(p_.P_top, p_.rho_B, p_.g, p_.h)
                                       : local_pressure(p_.P_top, p_.rho_B, p_.g, p_.h, y);
}

bool SegregationField::smooth() const {
  return p_.P_crit.has_value() && p_.cutoff == CutoffShape::Smooth;
}

bool SegregationField::knee() const {
  return p_.P_crit.has_value() && p_.cutoff == CutoffShape::Knee;
}

double SegregationField::cutoff_height() const {
  if (!p_.P_crit || smooth() || knee()) return 0.0;
  if (p_.mode == PressureMode::Mean) return pressure_used(0.0) > *p_.P_crit ? p_.h : 0.0;
  // P(y) = P_crit  <=>  y_c = h - (P_crit - P_top) / (rho_B g); S = 0 below y_c.
  const double y_c = p_.h - (*p_.P_crit - p_.P_top) / (p_.rho_B * p_.g);
  return std::clamp(y_c, 0.0, p_.h);
}

namespace {

/// x - ln(1 + x) for x >= 0 without the cancellation of the difference at small x (series
/// x^2/2 - x^3/3 + ... to round-off below 0.01).
double x_minus_log1p(double x) {
  if (x >= 0.01) return x - std::log1p(x);
  double term = x, sum = 0.0;
  for (int k = 2; k <= 9; ++k) {
    term *= -x;
    sum -= term / k;
  }
  return sum;
}

}  // namespace

double SegregationField::S(double y) const {
  if (y < cutoff_height()) return 0.0;
  const double P = pressure_used(y);
  if (!(P > 0.0))
    return p_.inertial_scale > 0.0 ? p_.K / p_.inertial_scale
                                   : std::numeric_limits<double>::infinity();
  if (smooth()) return p_.K / std::sqrt(P) * std::exp(-P / *p_.P_crit);
  if (knee()) {
    const double k = kKneeSharpness;
    return p_.K / std::sqrt(P) *
           std::pow(1.0 + std::pow(P / *p_.P_crit, k), -(p_.knee_exponent - 0.5) / k);
  }
  if (power_law()) return p_.K * std::pow(P, -p_.pressure_exponent);
  return p_.K / (std::sqrt(P) + p_.inertial_scale);
}

double SegregationField::integral(double a, double b) const {
  const double lo = std::max(a, cutoff_height());
  if (!(b > lo)) return 0.0;
  if (p_.mode == PressureMode::Mean) return (b - lo) * S(0.0);
  const double Pa = pressure_used(lo), Pb = pressure_used(b);
  if (smooth()) {
    // sqrt(pi P_c) / (rho_B g) (erf u_a - erf u_b), u = sqrt(P/P_c); u_b <= u_a. Past u = 1/2
    // the difference of erfc keeps the digits that erf, close to 1, would lose.
    const double Pc = *p_.P_crit, ua = std::sqrt(Pa / Pc), ub = std::sqrt(Pb / Pc);
    const double diff = ub > 0.5 ? std::erfc(ub) - std::erfc(ua) : std::erf(ua) - std::erf(ub);
    return p_.K * std::sqrt(std::numbers::pi * Pc) / (p_.rho_B * p_.g) * diff;
  }
  if (power_law()) {
    // (Pa^(1-n) - Pb^(1-n)) / (1-n) = Pb^(1-n) expm1((1-n) L) / (1-n), L = ln(Pa/Pb) =
    // log1p((Pa - Pb)/Pb): no cancellation for short intervals (Pa - Pb = rho_B g (b - lo))
    // (n >= 1: the integral up to P = 0 diverges; the case refuses n >= 1 without overburden)
    const double m = 1.0 - p_.pressure_exponent;  // in (-1, 1]
    if (!(Pb > 0.0))
      return m > 0.0 ? p_.K * std::pow(Pa, m) / (m * p_.rho_B * p_.g)
                     : std::numeric_limits<double>::infinity();
    const double L = std::log1p(p_.rho_B * p_.g * (b - lo) / Pb);
    const double ratio = std::fabs(m) < 1e-12 ? L : std::expm1(m * L) / m;
    return p_.K * std::pow(Pb, m) * ratio / (p_.rho_B * p_.g);
  }
  // sqrt(Pa) - sqrt(Pb) = (Pa - Pb) / (sqrt(Pa) + sqrt(Pb)) avoids cancellation for short
  // intervals; Pa - Pb = rho_B g (b - lo) exactly.
  const double diff = p_.rho_B * p_.g * (b - lo) / (std::sqrt(Pa) + std::sqrt(Pb));
  const double s = p_.inertial_scale;
  if (s > 0.0) {
    const double ub = std::sqrt(Pb), x = diff / (ub + s);
    return p_.K * 2.0 / (p_.rho_B * p_.g) * (ub * x + s * x_minus_log1p(x));
  }
  return p_.K * 2.0 / (p_.rho_B * p_.g) * diff;
}

}  // namespace segmix::physics
