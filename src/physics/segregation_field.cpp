#include "segmix/physics/segregation_field.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "segmix/physics/closures.hpp"

namespace segmix::physics {

SegregationField::SegregationField(const SegregationFieldParams& p) : p_(p) {}

double SegregationField::pressure_used(double y) const {
  return p_.mode == PressureMode::Mean ? mid_height_pressure(p_.P_top, p_.rho_B, p_.g, p_.h)
                                       : local_pressure(p_.P_top, p_.rho_B, p_.g, p_.h, y);
}

double SegregationField::cutoff_height() const {
  if (!p_.P_crit) return 0.0;
  if (p_.mode == PressureMode::Mean) return pressure_used(0.0) > *p_.P_crit ? p_.h : 0.0;
  // P(y) = P_crit  <=>  y_c = h - (P_crit - P_top) / (rho_B g); S = 0 below y_c.
  const double y_c = p_.h - (*p_.P_crit - p_.P_top) / (p_.rho_B * p_.g);
  return std::clamp(y_c, 0.0, p_.h);
}

double SegregationField::S(double y) const {
  if (y < cutoff_height()) return 0.0;
  const double P = pressure_used(y);
  return P > 0.0 ? p_.K / std::sqrt(P) : std::numeric_limits<double>::infinity();
}

double SegregationField::integral(double a, double b) const {
  const double lo = std::max(a, cutoff_height());
  if (!(b > lo)) return 0.0;
  if (p_.mode == PressureMode::Mean) return (b - lo) * p_.K / std::sqrt(pressure_used(0.0));
  const double Pa = pressure_used(lo), Pb = pressure_used(b);
  // sqrt(Pa) - sqrt(Pb) = (Pa - Pb) / (sqrt(Pa) + sqrt(Pb)) avoids cancellation for short
  // intervals; Pa - Pb = rho_B g (b - lo) exactly.
  const double diff = p_.rho_B * p_.g * (b - lo) / (std::sqrt(Pa) + std::sqrt(Pb));
  return p_.K * 2.0 / (p_.rho_B * p_.g) * diff;
}

}  // namespace segmix::physics
