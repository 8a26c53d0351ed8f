#pragma once
// SegregationField: the depth profile S(y) of the segregation coefficient for one case, and its
// exact integral over an interval (needed by the exponentially fitted face flux and by E2).
//
//   mean  mode: S(y) = K / sqrt(P_bar),     P_bar = P_top + rho_B g h / 2   (constant)
//   local mode: S(y) = K / sqrt(P(y)),      P(y)  = P_top + rho_B g (h - y)
//   cutoff, step (default): S = 0 where the pressure used exceeds P_crit (whole bed in mean
//               mode, the deep layer y < y_c with P(y_c) = P_crit in local mode).
//   cutoff, smooth: S = K P^(-1/2) exp(-P / P_crit) with P the pressure used: differentiable in
//               P_crit, so that `segmix calibrate` can fit it (docs/model.md section 2).
//   cutoff, knee (docs/model.md section 7.4): S = K P^(-1/2) [1 + (P/P_crit)^k]^(-(m - 1/2)/k),
//               k = kKneeSharpness: the manuscript's law below P_crit, S ~ P^(-m) above it
//               (the density beds, docs/validation.md). Mean mode only (no closed-form
//               integral over a cell in local mode; the case refuses it).
//   inertial weakening (docs/model.md section 7): S = K / (sqrt(P) + a) = K P^(-1/2) / (1 + I/I_c)
//               with a = gdot d_bar sqrt(rho_bar) / I_c; a = 0 is the manuscript's law. Not
//               combined with the smooth cutoff (no closed-form integral; the case refuses it).
//
//   power law (docs/model.md section 7.2): S = K P^(-n), n = 1/2 the manuscript's law; the
//               case folds the reference pressure and the shear-rate factor into K. Not
//               combined with the smooth cutoff or the inertial weakening for n != 1/2.
//
//   integral_a^b P(y)^(-1/2) dy = (2 / (rho_B g)) (sqrt(P(a)) - sqrt(P(b)))   (P linear in y)
//   integral_a^b P(y)^(-n) dy   = (P(a)^(1-n) - P(b)^(1-n)) / ((1 - n) rho_B g),  0 <= n < 1,
//                                 as P(b)^(1-n) expm1((1-n) ln(P(a)/P(b))) / ((1-n) rho_B g)
//   integral_a^b P^(-1/2) e^(-P/P_c) dy = (sqrt(pi P_c) / (rho_B g)) (erf u_a - erf u_b),
//                                          u = sqrt(P / P_c)   (P = P_c u^2, dP = -rho_B g dy)
//   integral_a^b 1 / (sqrt(P(y)) + a) dy = (2 / (rho_B g)) [u_b x + a (x - ln(1 + x))],
//                                          u = sqrt(P), x = (u_a - u_b) / (u_b + a)
//      (dy = -2 u du / (rho_B g), and int u / (u + a) du = u - a ln(u + a); both terms of the
//      bracket are >= 0, so nothing cancels)

#include <optional>

namespace segmix::physics {

enum class PressureMode { Mean, Local };
enum class CutoffShape { Step, Smooth, Knee };

/// k of the knee: how sharply S turns from P^(-1/2) to P^(-m) around P_crit (at P = P_crit it
/// is 2^(-(m - 1/2)/k) below the manuscript's law). Fixed, not fitted: the density runs' local
/// exponents step from 0.5 to 0.8 between X = 1-2 and 2-4 (docs/validation.md), sharper than
/// k = 1 allows; between k = 2 and 8 their fit changes by less than the spread between fills.
inline constexpr double kKneeSharpness = 4.0;

struct SegregationFieldParams {
  double K = 0.0;      // m Pa^n, prefactor of S = K P^(-n) (size/density correlation)
  double P_top = 0.0;  // Pa, overburden at the top wall, >= 0
  double rho_B = 0.0;  // kg/m^3, bulk density, > 0
  double g = 9.8;      // m/s^2, gravity, > 0
  double h = 0.0;      // m, bed height, > 0
  PressureMode mode = PressureMode::Mean;
  std::optional<double> P_crit;  // Pa; nullopt = no cutoff
  CutoffShape cutoff = CutoffShape::Step;
  double inertial_scale = 0.0;     // Pa^(1/2), a of the inertial weakening; 0 = none
  double pressure_exponent = 0.5;  // -, n of S = K P^(-n), 0 <= n < 2; 0.5 = the manuscript's
  double knee_exponent = 0.5;      // -, m of the knee's S ~ P^(-m) above P_crit, 0 <= m < 2
};

class SegregationField {
 public:
  explicit SegregationField(const SegregationFieldParams& p);

  /// S(y) in m. In local mode with P_top = 0, S(h) is infinite (integrable singularity).
  double S(double y) const;
  /// integral_a^b S(y') dy' in m^2, exact (closed form), for 0 <= a <= b <= h.
  double integral(double a, double b) const;
  /// Pressure used by S at height y (P_bar in mean mode, P(y) in local mode), Pa.
  double pressure_used(double y) const;
  /// Height below which the step cutoff sets S = 0 (0 when nothing is cut, h when all is cut;
  /// always 0 for the smooth cutoff, which cuts nothing entirely).
  double cutoff_height() const;
  const SegregationFieldParams& params() const { return p_; }

 private:
  bool smooth() const;     // a smooth cutoff is in effect
  bool knee() const;       // the knee is in effect
  bool power_law() const;  // S = K P^(-n) with n != 1/2
  SegregationFieldParams p_;
};

}  // namespace segmix::physics
