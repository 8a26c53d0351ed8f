#pragma once
// Pointwise physics closures of the segregation-diffusion model (docs/model.md sections 1-2).
//
// All functions take and return SI units and plain scalars so that they can be unit-tested
// alone and reused by the 1D solver, the 2D solver, the exact solutions and the DEM.
//
//   S_size    = A_s d_S   ln(d_L/d_S)   sqrt(rho_bar g d_bar / P),  A_s = 0.26  (manuscript eq. 5)
//   S_density = A_d d_bar ln(rho_H/rho_L) sqrt(rho_bar g d_bar / P),  A_d = 0.081 (manuscript eq.
//   6) D         = C_D gdot d_bar^2                                        (pressure independent)
//   P(y)      = P_top + rho_B g (h - y),   rho_B = phi rho_bar
//
// The prefactors A_s, A_d and C_D are arguments (case keys model.S_size_prefactor,
// model.S_density_prefactor, model.C_D, fitted by `segmix calibrate`); the constants below are
// their defaults.
//
// Preconditions are checked by the case parser; these kernels assume physical inputs.

namespace segmix::physics {

/// Empirical prefactor of the size-segregation correlation (Schlick et al. 2015, Fry et al. 2018).
inline constexpr double kSizeSegregationPrefactor = 0.26;
/// Empirical prefactor of the density-segregation correlation (Xiao et al. 2016, Fry et al. 2018).
inline constexpr double kDensitySegregationPrefactor = 0.081;
/// Diffusion prefactor C_D measured by the manuscript (0.0427 size, 0.0413 density, 0.042 used).
inline constexpr double kDefaultDiffusionPrefactor = 0.042;
/// Default critical pressure of the optional cutoff, in multiples of rho_B g h (Fry et al. 2018).
inline constexpr double kDefaultCriticalPressureLithostatic = 20.0;

/// Pressure-free part K of a segregation law S(P) = K / sqrt(P), size mixture.
/// A_s: -, the correlation's prefactor (kSizeSegregationPrefactor); d_S, d_L: m
/// (d_L > d_S > 0); rho_bar: kg/m^3; g: m/s^2. Returns K in m Pa^(1/2).
double size_segregation_prefactor(double A_s, double d_S, double d_L, double rho_bar, double g);

/// Pressure-free part K of S(P) = K / sqrt(P), density mixture. A_d: -, the correlation's
/// prefactor (kDensitySegregationPrefactor); d_bar: m; rho_L < rho_H: kg/m^3; g: m/s^2.
/// rho_bar = (rho_L + rho_H)/2. Returns m Pa^(1/2).
double density_segregation_prefactor(double A_d, double d_bar, double rho_L, double rho_H,
                                     double g);

/// S_size(P) in m (manuscript eq. 5). P > 0 in Pa.
double segregation_coefficient_size(double A_s, double d_S, double d_L, double rho_bar, double g,
                                    double P);

/// S_density(P) in m (manuscript eq. 6). P > 0 in Pa.
double segregation_coefficient_density(double A_d, double d_bar, double rho_L, double rho_H,
                                       double g, double P);

/// Inertial number I = gdot d_bar / sqrt(P / rho_bar) (-): the ratio of the time a grain takes
/// to fall into a hole under the pressure P to the shear time 1/gdot. shear_rate: 1/s; d_bar:
/// m; rho_bar: intrinsic particle density, kg/m^3; P > 0 in Pa.
double inertial_number(double shear_rate, double d_bar, double rho_bar, double P);

/// The inertial weakening of the segregation law (docs/model.md section 7),
///   S = K P^(-1/2) / (1 + I / I_c) = K / (sqrt(P) + a),   a = gdot d_bar sqrt(rho_bar) / I_c,
/// returns a in Pa^(1/2), the pressure scale below which inertia weakens segregation. I_c > 0.
double inertial_weakening_scale(double shear_rate, double d_bar, double rho_bar, double I_c);

/// D = C_D gdot d_bar^2 in m^2/s.
double diffusion_coefficient(double C_D, double shear_rate, double d_bar);

/// The walls' damping of the diffusivity (docs/model.md section 7.3), D(y) = D f(y) in a bed
/// 0 <= y <= h:
///   f(y) = 1 - (1 - r) [exp(-y/l) + exp(-(h - y)/l)],  bounded by r and 1,
/// r = D at a wall / D in the bulk, l the decay length. r = 1: no damping (the manuscript's).
struct WallDamping {
  double ratio = 1.0;   // -, r > 0
  double length = 0.0;  // m, l > 0 (unused when r = 1)
  double height = 0.0;  // m, h
  bool damped() const noexcept { return ratio != 1.0; }
  double factor(double y) const;
  /// (b - a) / integral_a^b dy / f: the harmonic mean of f over [a, b], the conductance of a
  /// finite-volume face between centres a and b (Gauss-Legendre, 4 points, on 1/f).
  double harmonic_mean(double a, double b) const;
};

/// rho_B = phi rho_bar in kg/m^3.
double bulk_density(double phi, double rho_bar);

/// rho_B g h in Pa: the lithostatic pressure scale of a bed of height h.
double lithostatic_pressure(double rho_B, double g, double h);

/// P(y) = P_top + rho_B g (h - y) in Pa, y measured up from the bottom wall.
double local_pressure(double P_top, double rho_B, double g, double h, double y);

/// Mid-height pressure P_bar = P_top + rho_B g h / 2 (the manuscript's `mean` mode).
double mid_height_pressure(double P_top, double rho_B, double g, double h);

/// lam = C_D d_bar^2 / (S h): ratio of diffusive to segregation length scales (manuscript).
double segregation_lambda(double C_D, double d_bar, double S, double h);

/// Logistic function 1 / (1 + e^{-x}), evaluated without overflow for any x.
double logistic(double x);

/// Bernoulli function B(x) = x / (e^x - 1), B(0) = 1, evaluated without cancellation or overflow.
/// Used by the exponentially fitted face flux (docs/numerics.md).
double bernoulli(double x);

}  // namespace segmix::physics
