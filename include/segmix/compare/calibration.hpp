#pragma once
// Calibration of the closure constants against a set of DEM runs (`segmix calibrate`;
// docs/validation.md section 4 has the equations in words).
//
// Constants theta (any subset): A_s = model.S_size_prefactor, A_d = model.S_density_prefactor,
// C_D = model.C_D, P_c = model.p_crit_lithostatic (the cutoff in multiples of each run's
// rho_B g h; fittable with model.cutoff = "smooth" or "knee", docs/model.md sections 2 and 7.4;
// with the knee, n is its exponent above P_c), I_c = model.I_c
// (the inertial weakening S = K P^(-1/2) / (1 + I/I_c), docs/model.md section 7), n and alpha of
// the power law (section 7.2), r = model.D_wall_ratio (the walls' damping of D, section 7.3,
// its length model.D_wall_length fixed at the case's). They are fitted
// as q = ln theta: theta stays positive, and a difference step in q is relative in theta.
//
// Each run i is measured once, as `segmix compare` measures it (comparison.hpp), on its own
// stored case with the calibration's [model]; the continuum runs on the DEM's bed from the
// DEM's initial profile with theta. Residuals, each weighted by the DEM figure's own standard
// error (the figures chosen, default all three):
//   r_i,yR  = (yR_f,i(theta) - yR_f,i^DEM) / sigma(yR_f,i^DEM)
//             yR_f,i(theta): the continuum's steady yR on the DEM's bed. The DEM's plateau (its
//             window settled, comparison.hpp) stands for its steady state, and the model's
//             prediction of that is its own steady state. (Until 2026-12-24 the continuum's
//             yR(t) was averaged over the DEM's window instead; that carries the model's own
//             relaxation into the figure: where the model relaxes three times slower than
//             the DEM, the window starts at 1.3 of the model's tau, not 4, and the mean fell
//             7 % short of the model's steady value, docs/validation.md section 4.)
//   r_i,tau = (tau_i(theta) - tau_i^DEM) / sigma(tau_i^DEM)       (relaxation fit of yR(t));
//             sigma(tau) is the fit's error times sqrt(n / n_eff) >= 1, the ratio of the blocked
//             to the naive standard error of the fit's residuals (the fit assumes independent
//             samples; a DEM's yR(t) is correlated: 13 for the shipped 60 s run)
//   r_i,Dz  = (C_D gdot_i d_bar_i^2 - D_z,i^DEM) / sigma(D_z,i^DEM)
//   r_i,Dy  = (C_D gdot_i d_bar_i^2 - D_y,i^DEM) / sigma(D_y,i^DEM)   (the model's one, isotropic
//             diffusivity against the DEM's across the flow, where the model's diffusion acts)
//   r_i,int = (yR_int,i(theta) - yR_int,i^DEM) / sigma(yR_int,i^DEM)  (the interior index,
//             comparison.hpp: the bulk without the wall layers); yR_int,i(theta) that of the
//             steady profile on the DEM's bins
//   D_z and D_y over each run's [dem.fit_start, dem.fit_end], or over its plateau window
//   (CompareOptions::diffusion_on_plateau: the segregation drift biases D_y before it)
//   chi^2(q) = sum r^2, minimised by Levenberg-Marquardt (least_squares.hpp, known errors).
// Uncertainties:
//   covariance  C_q = (J^T J)^-1 at the minimum, C_theta = diag(theta) C_q diag(theta); with
//               dof = m - n, chi^2/dof > 1 says the model cannot meet the DEM within its errors,
//               and the errors scaled by sqrt(chi^2/dof) are reported beside them;
//   bootstrap   B resamples of the runs with replacement (std::mt19937_64 from the seed), each
//               refitted from the full fit: the standard deviation of the refitted theta;
//               resamples with fewer distinct runs than constants are skipped (counted).
// Hold-out: each held-out run k is predicted by the constants fitted without it, in yR_f (or,
// when the objective holds the interior index and not yR_f, in the interior index):
//   e_k = yR_f,k(theta_-k) / yR_f,k^DEM - 1,
//   sigma(e_k)^2 = (sigma_pred / yR_f^DEM)^2 + (yR_f,k(theta) sigma(yR_f^DEM) / (yR_f^DEM)^2)^2,
//   sigma_pred^2 = g^T C_theta g,  g = d yR_f,k / d theta (central differences);
//   the mean of e_k and of |e_k| over the held-out runs, each with the larger of the scatter
//   and the propagated errors (combine(), comparison.hpp).

#include <Eigen/Dense>

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "segmix/compare/comparison.hpp"
#include "segmix/compare/dem_record.hpp"
#include "segmix/config/case.hpp"

namespace segmix::compare {

enum class Constant {
  SSizePrefactor,
  SDensityPrefactor,
  CD,
  PCrit,
  InertialCritical,
  SPressureExponent,
  SShearExponent,
  DWallRatio,
  SPressureExponentSlope,
  SShearExponentGrowth
};
/// Names on the command line (--fit) and the case keys they set, in enum order.
inline constexpr std::string_view kConstantNames[] = {"S_size_prefactor",
                                                      "S_density_prefactor",
                                                      "C_D",
                                                      "p_crit",
                                                      "I_c",
                                                      "S_pressure_exponent",
                                                      "S_shear_exponent",
                                                      "D_wall_ratio",
                                                      "S_pressure_exponent_slope",
                                                      "S_shear_exponent_growth"};
inline constexpr std::string_view kConstantKeys[] = {"model.S_size_prefactor",
                                                     "model.S_density_prefactor",
                                                     "model.C_D",
                                                     "model.p_crit_lithostatic",
                                                     "model.I_c",
                                                     "model.S_pressure_exponent",
                                                     "model.S_shear_exponent",
                                                     "model.D_wall_ratio",
                                                     "model.S_pressure_exponent_slope",
                                                     "model.S_shear_exponent_growth"};
/// Where a fit of the shear-rate exponent starts when the case has the manuscript's 0. Every
/// other constant is fitted in log space, so stays positive; this one is fitted as it is, of
/// either sign: alpha > 0 is S falling with gdot (the size runs), alpha < 0 S growing with it
/// (the density runs; docs/validation.md).
inline constexpr double kShearExponentStart = 0.25;
/// Where a fit of the shear exponent's growth with the shear rate starts when the case has
/// none: beta = 0.25 (fitted as it is, of either sign, like alpha).
inline constexpr double kShearExponentGrowthStart = 0.25;
/// Whether calibrate fits a constant in log space (a positive constant) or as it is (the
/// shear-rate exponent and its growth, of either sign).
constexpr bool fitted_in_log_space(Constant k) {
  return k != Constant::SShearExponent && k != Constant::SShearExponentGrowth;
}
/// Where a fit of the pressure exponent's slope with ln(gdot) starts when the case has none: 0.1
/// (log space: a fitted slope is > 0, the exponent growing with the shear rate).
inline constexpr double kExponentSlopeStart = 0.1;
/// Where a fit of the walls' damping of D starts when the case has none (r = 1): r = 0.5.
inline constexpr double kWallRatioStart = 0.5;
/// Where a fit of an optional constant the case leaves unset starts: the manuscript's cutoff
/// of 20 rho_B g h, and I_c = 0.1, mid-way through the dense range 0.01 < I < 0.3.
inline constexpr double kInertialCriticalStart = 0.1;

enum class Figure { YRFinal, Tau, Dz, Dy, YRInterior };
inline constexpr std::string_view kFigureNames[] = {"yR_f", "tau", "D_z", "D_y", "yR_f_interior"};

std::string_view name_of(Constant k);
std::string_view key_of(Constant k);
std::string_view name_of(Figure f);

/// The value of constant k in `model` (p_crit: the lithostatic multiple; nullopt when unset).
std::optional<double> value_of(const config::ModelParams& model, Constant k);
/// value_of, or where the fit of an unset optional constant starts.
double starting_value(const config::ModelParams& model, Constant k);
/// `model` with the constants set to theta (p_crit sets p_crit_lithostatic, clears p_crit).
config::ModelParams with_constants(config::ModelParams model, std::span<const Constant> constants,
                                   const Eigen::VectorXd& theta);

/// One DEM run (or the pooled seeds of one condition), measured once.
struct CalibrationRun {
  std::string source;     // the file, as given (seeds joined by '+')
  std::string name;       // its stem, the first seed's (for --holdout-runs)
  std::size_t fills = 1;  // the seeds pooled
  config::Case stored;    // the run's own case, with the calibration's [model]
  Comparison dem;         // the DEM side (measure_runs)
  BedSetup bed;           // the continuum on the DEM's bed
  double D_scale = 0.0;   // m^2/s per unit C_D: gdot d_bar^2
};

/// Continuum figures of one run for the constants in `model`; NaN where the solve failed.
struct Prediction {
  double yR_f = 0.0;         // -, of the steady profile on the DEM's bed
  double tau = 0.0;          // s, relaxation time of yR(t) (NaN when not asked for)
  double D = 0.0;            // m^2/s, C_D gdot d_bar^2: the model's diffusivity, the same every way
  double yR_interior = 0.0;  // -, interior index of the steady profile on the DEM's bins
};

struct CalibrationProblem {
  std::vector<CalibrationRun> runs;
  std::vector<Constant> constants;  // fitted, in the order given
  std::vector<Figure> figures;      // in the objective
  config::ModelParams model;        // starting values and the settings that are not fitted
};

/// Measure `fills` (one DEM run, or several seeds of one condition, pooled as measure_runs
/// pools them: each figure's error the larger of their scatter and their own) on the first's
/// stored case with `model`. `rtol_cap`: the continuum's relative tolerance is at most this
/// (the differences of the Jacobian need residuals smooth to well below their step).
/// InputError for a run the comparison refuses, or a figure in `figures` whose uncertainty is
/// zero or not finite (its residual cannot be weighted), or D_y of a run without MSD_y
/// windows. `options`: the diffusion window (the plateau window is detected).
CalibrationRun prepare_run(std::span<const DemRecord> fills, const config::ModelParams& model,
                           std::span<const Figure> figures, double rtol_cap = 1e-8,
                           const CompareOptions& options = {});

/// The spread between fills of one condition, added to a run's plateau figures: two seeds of
/// one case differ by more than either run's own (time-series) error states (docs/validation.md,
/// "a second seed"), so a fit weighted by those errors alone treats the fill's luck as signal.
///   sigma(yR_f)^2     <- sigma(yR_f)^2     + (s yR_f)^2 / n
///   sigma(yR_int)^2   <- sigma(yR_int)^2   + (s yR_int)^2 / n
/// with s the relative standard deviation between fills (measured from seed runs; 0: none) and
/// n the fills pooled in the run: the scatter two or three seeds show is too uncertain to
/// stand for it alone (two seeds of size_X4_g25 agree to 0.9 %, three of size_X1_g25 spread
/// by 2.3 %), so a pooled run gets the floor s / sqrt(n) as well (counting part of its
/// scatter twice: conservative).
void add_fill_spread(CalibrationRun& run, double relative_sd);

/// The continuum's figures of `run` with `model`: the steady state (yR_f, the interior index);
/// with `with_relaxation`, also the transient from the DEM's first profile, for tau.
Prediction predict(const CalibrationRun& run, const config::ModelParams& model,
                   bool with_relaxation = true);

struct CalibrationFit {
  std::vector<std::size_t> runs;  // indices into the problem's runs
  Eigen::VectorXd theta;          // fitted constants
  Eigen::MatrixXd covariance;     // of theta; empty when singular
  Eigen::VectorXd error;          // sqrt of its diagonal (NaN when singular)
  double chi2 = 0.0;              // -, sum of squared weighted residuals
  long dof = 0;                   // residuals minus constants
  int iterations = 0;
  bool converged = false;
  std::vector<Constant> unconstrained;  // constants the data cannot constrain
  std::vector<Prediction> predictions;  // per run of `runs`, at theta
  /// sqrt(chi^2/dof) when above 1 (and dof > 0), else 1: the factor of the scaled errors.
  double scale() const;
};

/// Fit the constants to the runs `runs` of `problem` from theta0. Throws std::runtime_error when
/// the continuum fails at theta0.
CalibrationFit fit_constants(const CalibrationProblem& problem, std::span<const std::size_t> runs,
                             const Eigen::VectorXd& theta0);

struct BootstrapResult {
  int replicates = 0;  // requested
  int used = 0;        // refitted (the others had fewer distinct runs than constants)
  std::uint64_t seed = 0;
  Eigen::VectorXd mean, sd;  // of the refitted theta
};

BootstrapResult bootstrap_runs(const CalibrationProblem& problem, const CalibrationFit& full,
                               int replicates, std::uint64_t seed);

struct HeldOutRun {
  std::size_t run = 0;  // index into the problem's runs
  // the held-out figure (HoldoutSummary::figure), of the DEM and of the model
  double yR_f_dem = 0.0, yR_f_dem_error = 0.0;
  double yR_f_model = 0.0, yR_f_model_error = 0.0;  // with the fold's constants
  double relative_error = 0.0, relative_error_error = 0.0;
  Eigen::VectorXd theta;  // the fold's constants
};

struct HoldoutSummary {
  Figure figure = Figure::YRFinal;  // the figure predicted (yR_f or its interior index)
  std::vector<HeldOutRun> runs;
  Estimate mean_relative_error;           // mean of e_k
  Estimate mean_absolute_relative_error;  // mean of |e_k|
};

/// The two means of the held-out errors (see above), from the runs' e_k and sigma(e_k).
HoldoutSummary summarise_holdout(std::vector<HeldOutRun> runs);

/// Hold each fold out in turn, fit the others from theta0, predict the fold's runs.
HoldoutSummary holdout(const CalibrationProblem& problem,
                       std::span<const std::vector<std::size_t>> folds,
                       const Eigen::VectorXd& theta0);

}  // namespace segmix::compare
