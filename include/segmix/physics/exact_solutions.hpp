#pragma once
// Exact solutions of the 1D segregation-diffusion equation (docs/model.md section 3), used by the
// tests and by the CLI's analytic comparison. Written from docs/model.md's formulas independently
// of the solver's discretisation (they share no code with numerics/, only the pointwise logistic).
//
// Nondimensional form: yt = y/h, tt = t S gdot / h, lam = C_D d_bar^2 / (S h):
//   c_t + d/dyt[c (1 - c)] = lam c_yt yt,   zero total flux at yt = 0, 1.

#include <functional>
#include <optional>

namespace segmix::exact {

/// E1: steady profile for constant S, mean concentration c0 in (0, 1):
///   c(yt) = 1 / (1 + A exp(-yt/lam)),  A = (e^{1/lam} - e^{c0/lam}) / (e^{c0/lam} - 1),
/// evaluated in log form (no overflow for small lam).
class SteadyConstantS {
 public:
  SteadyConstantS(double lam, double c0);
  double c(double yt) const;
  double log_A() const { return log_A_; }
  /// yR of this profile (docs/model.md section 4), by 16-point Gauss-Legendre on 256 panels.
  double segregation_index() const;

 private:
  double lam_;
  double log_A_;
};

/// E2: steady profile for S(y) = K P(y)^(-1/2), P(y) = P_top + rho_B g (h - y), with an optional
/// cutoff S = 0 where P > P_crit (local-pressure mode), or S = K P_bar^(-1/2) (mean mode).
///   logit c(y) = Phi(y) - ln A,  Phi(y) = (1/(C_D d_bar^2)) integral_0^y S dy',
/// ln A from the mean c0 by a bracketed scalar root-find (bisection to round-off).
struct VariableSParams {
  double K;                      // m Pa^(1/2)
  double P_top;                  // Pa
  double rho_B;                  // kg/m^3
  double g;                      // m/s^2
  double h;                      // m
  double C_D;                    // -
  double d_bar;                  // m
  bool local = true;             // false: S constant at the mid-height pressure
  std::optional<double> P_crit;  // Pa
  double c0 = 0.5;               // -, mean concentration in (0, 1)
  double inertial_scale = 0.0;   // Pa^(1/2), S = K / (sqrt(P) + a) (docs/model.md section 7)
};

class SteadyVariableS {
 public:
  explicit SteadyVariableS(const VariableSParams& p);
  double c(double y) const;    // y in m
  double phi(double y) const;  // Phi(y), dimensionless
  double log_A() const { return log_A_; }
  double segregation_index() const;

 private:
  double mass(double log_A) const;  // integral_0^h c dy / h for a trial ln A
  VariableSParams p_;
  double y_cut_ = 0.0;  // S = 0 below y_cut_
  double log_A_ = 0.0;
};

/// E3: transient from a uniform start c(y, 0) = c0 for constant S (Cole-Hopf, Gray & Chugunov
/// 2006), series in sin(n pi yt), all hyperbolic terms scaled by exp(-m) against overflow.
class TransientConstantS {
 public:
  TransientConstantS(double lam, double c0);
  /// c(yt, tt) for tt > 0 (tt = 0 returns c0).
  double c(double yt, double tt) const;

 private:
  double lam_, c0_, m_, a_;  // m = 1/(2 lam), a = (1 - 2 c0)/(2 lam)
};

/// E4: pure diffusion (S = 0): the amplitude of cos(n pi y/h) decays as exp(-D (n pi/h)^2 t).
double diffusion_mode_decay(double D, double h, int n, double t);

/// integral_0^1 f by composite 16-point Gauss-Legendre on `panels` equal panels of [a, b].
double gauss_legendre(const std::function<double(double)>& f, double a, double b, int panels);

}  // namespace segmix::exact
