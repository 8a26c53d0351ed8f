#include "segmix/compare/calibration.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <stdexcept>

#include "segmix/compare/least_squares.hpp"
#include "segmix/numerics/continuum_1d.hpp"
#include "segmix/physics/closures.hpp"

namespace segmix::compare {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Levenberg-Marquardt in q = ln theta. The residuals carry the continuum's tolerance (capped at
// 1e-8 by prepare_run), so the differences step 1e-4 in q (a relative 1e-4 in theta, the floor
// 1 making it relative also near q = 0): the residuals' noise is then ~1e-4 of the step's effect.
// Converged when a step changes every q by less than 1e-7 (1e-7 relative in theta).
LeastSquaresOptions fit_options() {
  LeastSquaresOptions o;
  o.max_iterations = 100;
  o.tol = 1e-7;
  o.relative_step = 1e-4;
  o.step_floor = 1.0;
  o.known_errors = true;
  return o;
}

// A figure of the DEM (value, standard error) and of the continuum.
Estimate dem_figure(const CalibrationRun& r, Figure f) {
  if (f == Figure::YRFinal) return r.dem.yR_f;
  if (f == Figure::Tau) return {r.dem.relaxation.tau, r.dem.relaxation.tau_error};
  if (f == Figure::YRInterior) return r.dem.yR_f_interior;
  return f == Figure::Dz ? r.dem.D_z : r.dem.D_y;
}
double model_value(const Prediction& p, Figure f) {
  if (f == Figure::YRInterior) return p.yR_interior;
  return f == Figure::YRFinal ? p.yR_f : f == Figure::Tau ? p.tau : p.D;
}

// The fit's variables q and the constants theta: q = ln theta for the positive constants, q =
// theta for the one of either sign (fitted_in_log_space).
Eigen::VectorXd theta_of(const Eigen::VectorXd& q, std::span<const Constant> constants) {
  Eigen::VectorXd theta = q;
  for (Eigen::Index j = 0; j < q.size(); ++j)
    if (fitted_in_log_space(constants[static_cast<std::size_t>(j)])) theta[j] = std::exp(q[j]);
  return theta;
}
Eigen::VectorXd q_of(const Eigen::VectorXd& theta, std::span<const Constant> constants) {
  Eigen::VectorXd q = theta;
  for (Eigen::Index j = 0; j < q.size(); ++j)
    if (fitted_in_log_space(constants[static_cast<std::size_t>(j)])) q[j] = std::log(theta[j]);
  return q;
}
// d theta / d q, for the covariance of theta from that of q.
Eigen::VectorXd dtheta_dq(const Eigen::VectorXd& theta, std::span<const Constant> constants) {
  Eigen::VectorXd d = Eigen::VectorXd::Ones(theta.size());
  for (Eigen::Index j = 0; j < theta.size(); ++j)
    if (fitted_in_log_space(constants[static_cast<std::size_t>(j)])) d[j] = theta[j];
  return d;
}

// The residuals of `runs` at q, and the predictions behind them.
Eigen::VectorXd residuals(const CalibrationProblem& pb, std::span<const std::size_t> runs,
                          const Eigen::VectorXd& q, std::vector<Prediction>* predictions) {
  Eigen::VectorXd r(static_cast<Eigen::Index>(runs.size() * pb.figures.size()));
  if (!q.allFinite()) {  // a failed trial (no finite step), not a model to build
    r.setConstant(std::numeric_limits<double>::quiet_NaN());
    return r;
  }
  const config::ModelParams model =
      with_constants(pb.model, pb.constants, theta_of(q, pb.constants));
  const bool needs_relaxation =
      std::find(pb.figures.begin(), pb.figures.end(), Figure::Tau) != pb.figures.end();
  Eigen::Index k = 0;
  if (predictions) predictions->clear();
  for (const std::size_t i : runs) {
    const CalibrationRun& run = pb.runs[i];
    const Prediction p = predict(run, model, needs_relaxation);
    if (predictions) predictions->push_back(p);
    for (const Figure f : pb.figures) {
      const Estimate d = dem_figure(run, f);
      r[k++] = (model_value(p, f) - d.value) / d.error;
    }
  }
  return r;
}

// Constants the data cannot constrain: a Jacobian column that vanishes, or those that dominate
// the direction of a near-null singular vector of the column-scaled Jacobian (a combination the
// data leave free, e.g. A_s and C_D from yR_f alone, which depends on their ratio only).
std::vector<Constant> unconstrained_of(const Eigen::MatrixXd& J, std::span<const Constant> ks) {
  std::vector<Constant> out;
  const Eigen::Index n = J.cols();
  Eigen::VectorXd norms(n);
  for (Eigen::Index j = 0; j < n; ++j) norms[j] = J.col(j).norm();
  const double largest = norms.maxCoeff();
  Eigen::MatrixXd scaled = J;
  bool zero = false;
  for (Eigen::Index j = 0; j < n; ++j) {
    if (!(norms[j] > 1e-10 * largest)) {
      out.push_back(ks[static_cast<std::size_t>(j)]);
      zero = true;
    } else {
      scaled.col(j) /= norms[j];
    }
  }
  if (zero || n < 2) return out;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled, Eigen::ComputeThinV);
  const auto& s = svd.singularValues();
  if (s[n - 1] > 1e-6 * s[0]) return out;
  const Eigen::VectorXd v = svd.matrixV().col(n - 1);
  for (Eigen::Index j = 0; j < n; ++j)
    if (std::fabs(v[j]) >= 0.3) out.push_back(ks[static_cast<std::size_t>(j)]);
  return out;
}

}  // namespace

std::string_view name_of(Constant k) { return kConstantNames[static_cast<int>(k)]; }
std::string_view key_of(Constant k) { return kConstantKeys[static_cast<int>(k)]; }
std::string_view name_of(Figure f) { return kFigureNames[static_cast<int>(f)]; }

std::optional<double> value_of(const config::ModelParams& m, Constant k) {
  switch (k) {
    case Constant::SSizePrefactor:
      return m.S_size_prefactor;
    case Constant::SDensityPrefactor:
      return m.S_density_prefactor;
    case Constant::CD:
      return m.C_D;
    case Constant::PCrit:
      return m.p_crit_lithostatic;
    case Constant::InertialCritical:
      return m.I_c;
    case Constant::SPressureExponent:
      return m.S_pressure_exponent;
    case Constant::SShearExponent:
      return m.S_shear_exponent;
    case Constant::DWallRatio:
      return m.D_wall_ratio;
    case Constant::SPressureExponentSlope:
      return m.S_pressure_exponent_slope;
    case Constant::SShearExponentGrowth:
      return m.S_shear_exponent_growth;
  }
  return std::nullopt;
}

double starting_value(const config::ModelParams& m, Constant k) {
  if (k == Constant::SShearExponent && m.S_shear_exponent == 0.0) return kShearExponentStart;
  if (k == Constant::DWallRatio && m.D_wall_ratio == 1.0) return kWallRatioStart;
  if (k == Constant::SShearExponentGrowth && m.S_shear_exponent_growth == 0.0)
    return kShearExponentGrowthStart;
  if (k == Constant::SPressureExponentSlope && !(m.S_pressure_exponent_slope > 0.0))
    return kExponentSlopeStart;
  return value_of(m, k).value_or(k == Constant::InertialCritical
                                     ? kInertialCriticalStart
                                     : physics::kDefaultCriticalPressureLithostatic);
}

config::ModelParams with_constants(config::ModelParams m, std::span<const Constant> constants,
                                   const Eigen::VectorXd& theta) {
  for (std::size_t j = 0; j < constants.size(); ++j) {
    const double v = theta[static_cast<Eigen::Index>(j)];
    switch (constants[j]) {
      case Constant::SSizePrefactor:
        m.S_size_prefactor = v;
        break;
      case Constant::SDensityPrefactor:
        m.S_density_prefactor = v;
        break;
      case Constant::CD:
        m.C_D = v;
        break;
      case Constant::PCrit:
        m.p_crit_lithostatic = v;
        m.p_crit.reset();
        break;
      case Constant::InertialCritical:
        m.I_c = v;
        break;
      case Constant::SPressureExponent:
        m.S_pressure_exponent = v;
        break;
      case Constant::SShearExponent:
        m.S_shear_exponent = v;
        break;
      case Constant::DWallRatio:
        m.D_wall_ratio = v;
        break;
      case Constant::SPressureExponentSlope:
        m.S_pressure_exponent_slope = v;
        break;
      case Constant::SShearExponentGrowth:
        m.S_shear_exponent_growth = v;
        break;
    }
  }
  return m;
}

CalibrationRun prepare_run(std::span<const DemRecord> fills, const config::ModelParams& model,
                           std::span<const Figure> figures, double rtol_cap,
                           const CompareOptions& options) {
  if (fills.empty()) throw std::invalid_argument("prepare_run needs at least one DEM run");
  CalibrationRun run;
  for (const auto& f : fills) run.source += (run.source.empty() ? "" : "+") + f.source;
  run.name = std::filesystem::path(fills.front().source).stem().string();
  run.fills = fills.size();
  run.stored = stored_case(fills.front());
  run.stored.model = model;
  run.dem = measure_runs(run.stored, fills, options);
  run.dem.relaxation.tau_error *= relaxation_correlation_factor(run.dem);
  run.bed = continuum_on_bed(run.stored, run.dem);
  run.bed.c.numerics.rtol = std::min(run.bed.c.numerics.rtol, rtol_cap);
  run.bed.c.numerics.atol = std::min(run.bed.c.numerics.atol, 1e-3 * rtol_cap);
  const double d_bar = run.stored.mixture.d_bar();
  run.D_scale = run.stored.flow.shear_rate * d_bar * d_bar;
  for (const Figure f : figures) {
    if (f == Figure::Dy && !run.dem.has_D_y) {
      throw config::InputError(
          run.source, "--dem",
          fmt::format("has no D_y: fewer than 2 MSD_y windows in [{:.4g}, {:.4g}] s of sheared "
                      "time (a run of a segmix before D_y, or too short; leave D_y out with "
                      "--residuals)",
                      run.dem.diffusion_start, run.dem.diffusion_end));
    }
    // A relaxation fit that did not converge (a run given its plateau window by hand) leaves
    // its last iterate as tau: not a measurement to weight.
    if (f == Figure::Tau && !run.dem.relaxation.converged) {
      throw config::InputError(
          run.source, "--dem",
          fmt::format("has no tau: its relaxation yR(t) = a + (b - a) exp(-t/tau) does not fit "
                      "(the fit did not converge; last tau {:.3g} s): leave tau out with "
                      "--residuals",
                      run.dem.relaxation.tau));
    }
    // An error below 1e-9 of the value is round-off of an exact series (a synthetic run).
    const double s = dem_figure(run, f).error, v = dem_figure(run, f).value;
    if (!(s > 1e-9 * std::fabs(v)) || !std::isfinite(s)) {
      throw config::InputError(
          run.source, "--dem",
          fmt::format("the DEM's {} = {:.4g} has no uncertainty (none, or below 1e-9 of it): its "
                      "residual cannot be weighted (leave it out with --residuals)",
                      name_of(f), v));
    }
  }
  return run;
}

void add_fill_spread(CalibrationRun& run, double relative_sd) {
  const double per_fill = relative_sd / std::sqrt(static_cast<double>(run.fills));
  for (Estimate* e : {&run.dem.yR_f, &run.dem.yR_f_interior})
    if (std::isfinite(e->value)) e->error = std::hypot(e->error, per_fill * e->value);
}

Prediction predict(const CalibrationRun& run, const config::ModelParams& model,
                   bool with_relaxation) {
  Prediction p{kNaN, kNaN, model.C_D * run.D_scale, kNaN};
  // A step of the fit outside the closure's domain (the pressure exponent, fitted in log space,
  // has no upper bound there; docs/model.md section 7.2) is a failed trial, which the
  // Levenberg-Marquardt loop rejects by its non-finite chi^2, not an error of the run.
  if (!(model.D_wall_ratio > 0.0 && model.D_wall_ratio <= 10.0)) return p;
  config::Case c = run.bed.c;
  c.model = model;
  const double exponent = c.pressure_exponent();  // at this run's shear rate
  if (!(exponent >= 0.0 && exponent < 2.0)) return p;
  try {
    const auto steady = numerics::solve_steady_case(c);
    p.yR_f = steady.yR;
    if (std::isfinite(run.dem.yR_f_interior.value))
      p.yR_interior = continuum_interior_index(run.dem, steady.grid, steady.c);
  } catch (const std::runtime_error&) {
    return p;  // Newton failed at these constants: a failed trial, as above
  }
  if (!with_relaxation) return p;
  const auto transient = numerics::run_transient_case(c, run.bed.initial);
  const auto& t = run.dem.t;
  if (transient.failure || transient.times.size() < 2 ||
      transient.times.back() < t.back() - 1e-9 * t.back())
    return p;
  const Relaxation rel = fit_relaxation(t, continuum_yR_at(transient.times, transient.yR, t));
  if (rel.converged) p.tau = rel.tau;
  return p;
}

double CalibrationFit::scale() const {
  return dof > 0 && chi2 > static_cast<double>(dof) ? std::sqrt(chi2 / static_cast<double>(dof))
                                                    : 1.0;
}

CalibrationFit fit_constants(const CalibrationProblem& pb, std::span<const std::size_t> runs,
                             const Eigen::VectorXd& theta0) {
  CalibrationFit out;
  out.runs.assign(runs.begin(), runs.end());
  const Eigen::VectorXd q0 = q_of(theta0, pb.constants);
  if (!residuals(pb, runs, q0, nullptr).allFinite())
    throw std::runtime_error("the continuum fails at the starting constants");
  const Residuals r = [&](const Eigen::VectorXd& q) { return residuals(pb, runs, q, nullptr); };
  const LeastSquaresFit f = levenberg_marquardt(r, q0, fit_options());
  out.theta = theta_of(f.p, pb.constants);
  out.chi2 = f.rss;
  out.dof =
      static_cast<long>(runs.size() * pb.figures.size()) - static_cast<long>(pb.constants.size());
  out.iterations = f.iterations;
  out.converged = f.converged;
  const Eigen::Index n = out.theta.size();
  out.error = Eigen::VectorXd::Constant(n, kNaN);
  if (f.covariance.size() > 0) {
    const Eigen::MatrixXd D = dtheta_dq(out.theta, pb.constants).asDiagonal();
    out.covariance = D * f.covariance * D;
    out.error = out.covariance.diagonal().cwiseSqrt();
  }
  if (f.jacobian.size() > 0) out.unconstrained = unconstrained_of(f.jacobian, pb.constants);
  if (f.covariance.size() == 0 && out.unconstrained.empty())
    out.unconstrained = pb.constants;  // singular without a culprit: none is trustworthy
  residuals(pb, runs, f.p, &out.predictions);
  return out;
}

BootstrapResult bootstrap_runs(const CalibrationProblem& pb, const CalibrationFit& full,
                               int replicates, std::uint64_t seed) {
  BootstrapResult out;
  out.replicates = replicates;
  out.seed = seed;
  const std::size_t K = full.runs.size();
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, K - 1);
  std::vector<Eigen::VectorXd> thetas;
  for (int b = 0; b < replicates; ++b) {
    std::vector<std::size_t> sample(K);
    for (auto& s : sample) s = full.runs[pick(rng)];
    if (std::set<std::size_t>(sample.begin(), sample.end()).size() < pb.constants.size()) continue;
    const CalibrationFit f = fit_constants(pb, sample, full.theta);
    if (f.converged && f.theta.allFinite()) thetas.push_back(f.theta);
  }
  out.used = static_cast<int>(thetas.size());
  const Eigen::Index n = full.theta.size();
  out.mean = Eigen::VectorXd::Constant(n, kNaN);
  out.sd = Eigen::VectorXd::Constant(n, kNaN);
  if (thetas.size() >= 2) {
    out.mean.setZero();
    for (const auto& t : thetas) out.mean += t / static_cast<double>(thetas.size());
    Eigen::VectorXd ss = Eigen::VectorXd::Zero(n);
    for (const auto& t : thetas) ss += (t - out.mean).cwiseAbs2();
    out.sd = (ss / static_cast<double>(thetas.size() - 1)).cwiseSqrt();
  }
  return out;
}

HoldoutSummary summarise_holdout(std::vector<HeldOutRun> runs) {
  HoldoutSummary out;
  std::vector<Estimate> signed_errors, absolute_errors;
  for (const auto& r : runs) {
    signed_errors.push_back({r.relative_error, r.relative_error_error});
    absolute_errors.push_back({std::fabs(r.relative_error), r.relative_error_error});
  }
  out.mean_relative_error = combine(signed_errors);
  out.mean_absolute_relative_error = combine(absolute_errors);
  out.runs = std::move(runs);
  return out;
}

HoldoutSummary holdout(const CalibrationProblem& pb,
                       std::span<const std::vector<std::size_t>> folds,
                       const Eigen::VectorXd& theta0) {
  const auto has = [&](Figure f) {
    return std::find(pb.figures.begin(), pb.figures.end(), f) != pb.figures.end();
  };
  const Figure figure =
      has(Figure::YRInterior) && !has(Figure::YRFinal) ? Figure::YRInterior : Figure::YRFinal;
  std::vector<HeldOutRun> held;
  for (const auto& fold : folds) {
    std::vector<std::size_t> train;
    for (std::size_t i = 0; i < pb.runs.size(); ++i)
      if (std::find(fold.begin(), fold.end(), i) == fold.end()) train.push_back(i);
    const CalibrationFit f = fit_constants(pb, train, theta0);
    const Eigen::Index n = f.theta.size();
    for (const std::size_t k : fold) {
      const CalibrationRun& run = pb.runs[k];
      auto yR_at = [&](const Eigen::VectorXd& theta) {
        return model_value(
            predict(run, with_constants(pb.model, pb.constants, theta), /*with_relaxation=*/false),
            figure);
      };
      HeldOutRun h;
      h.run = k;
      h.theta = f.theta;
      h.yR_f_dem = dem_figure(run, figure).value;
      h.yR_f_dem_error = dem_figure(run, figure).error;
      h.yR_f_model = yR_at(f.theta);
      // sigma_pred^2 = g^T C g, g by central differences of relative step 1e-4.
      double var = kNaN;
      if (f.covariance.size() > 0) {
        Eigen::VectorXd g(n);
        for (Eigen::Index j = 0; j < n; ++j) {
          // relative steps; a signed constant's at least 1e-4 (it may sit at or near 0)
          const double size = std::fabs(f.theta[j]);
          const bool signed_constant =
              !fitted_in_log_space(pb.constants[static_cast<std::size_t>(j)]);
          const double step = 1e-4 * (signed_constant ? std::max(size, 1.0) : size);
          Eigen::VectorXd up = f.theta, down = f.theta;
          up[j] += step;
          down[j] -= step;
          g[j] = (yR_at(up) - yR_at(down)) / (up[j] - down[j]);
        }
        var = g.dot(f.covariance * g);
      }
      h.yR_f_model_error = std::sqrt(var);
      h.relative_error = h.yR_f_model / h.yR_f_dem - 1.0;
      const double a = h.yR_f_model_error / h.yR_f_dem;
      const double b = h.yR_f_model * h.yR_f_dem_error / (h.yR_f_dem * h.yR_f_dem);
      h.relative_error_error = std::sqrt(a * a + b * b);
      held.push_back(std::move(h));
    }
  }
  HoldoutSummary out = summarise_holdout(std::move(held));
  out.figure = figure;
  return out;
}

}  // namespace segmix::compare
