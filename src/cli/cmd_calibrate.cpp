// segmix calibrate: fit the closure constants to a set of DEM runs by weighted nonlinear least
// squares (compare/calibration.hpp has the objective, the weights and the uncertainties).
//
//   segmix calibrate [CASE.toml] --dem RUN.h5 [RUN.h5 ...] [--fit S_prefactor,C_D,p_crit]
//                    [--residuals yR_f,tau,D_z,D_y,yR_f_interior] [--diffusion-window
//                    T0:T1|plateau] [--window [NAME=]T0:T1|settled|detected ...]
//                    [--holdout N | --holdout-runs NAME,...]
//                    [--bootstrap B] [--seed S] [--json] [-o CALIBRATED.toml]
//
// Each run is measured on its own stored case; CASE (default: the built-in case) gives the
// [model] (starting values and the settings not fitted, --set applies) and, when given, the
// mixture every run must have. -o writes a case file: the calibrated [model] first, then
// [calibration] (the ranges of shear rate, overburden and height of the runs fitted, and the
// held-out error of yR_f: config/case.hpp), then the other sections of CASE (or of the first
// run's stored case; an earlier calibration's section left out), so that `segmix steady` and
// `segmix run` accept it as it is and note a case outside those ranges; its header gives the runs,
// the command, the commit and the same constants as --set arguments for merging into another case.
// Exit statuses: 2 for bad input (nothing written), 3 when the fit does not converge or a constant
// is not constrained by the data (the summary and the file are written, the message names the
// constants).

#include <fmt/format.h>

#include <toml++/toml.h>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <numeric>
#include <sstream>

#include "segmix/cli/common.hpp"
#include "segmix/compare/calibration.hpp"
#include "segmix/io/atomic_output.hpp"
#include "segmix/io/output_guard.hpp"
#include "segmix/io/schema.hpp"

namespace segmix::cli {

namespace {

using compare::Constant;
using compare::Figure;

struct CalibrateCliOptions {
  std::optional<std::filesystem::path> case_path;
  std::vector<std::string> overrides;
  std::vector<std::filesystem::path> dem;
  std::vector<std::string> fit{"S_prefactor", "C_D"};
  std::vector<std::string> residuals{"yR_f", "tau", "D_z"};
  std::optional<std::string> diffusion_window;
  std::vector<std::string> windows;  // [NAME=]T0:T1: plateau windows, all runs' or one run's
  std::optional<long> holdout;
  std::vector<std::string> holdout_runs;
  long bootstrap = 0;
  std::uint64_t seed = 1;
  double fill_spread = 0.0;  // -, relative sd between fills, added to yR_f's errors
  bool json = false;
  std::optional<std::filesystem::path> output;
};

std::string joined(std::span<const std::string> v, std::string_view sep = ",") {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : std::string(sep)) + x;
  return s;
}

template <typename Enum, std::size_t N>
std::vector<Enum> parse_names(std::span<const std::string> given,
                              const std::string_view (&names)[N], const char* option) {
  std::vector<Enum> out;
  for (const auto& g : given) {
    const auto* it = std::find(std::begin(names), std::end(names), g);
    if (it == std::end(names)) {
      std::vector<std::string> accepted(std::begin(names), std::end(names));
      throw config::InputError(option, g,
                               "unknown name (accepted: " + joined(accepted, ", ") + ")");
    }
    const auto e = static_cast<Enum>(it - std::begin(names));
    if (std::find(out.begin(), out.end(), e) != out.end())
      throw config::InputError(option, g, "given twice");
    out.push_back(e);
  }
  if (out.empty()) throw config::InputError(option, "", "needs at least one name");
  return out;
}

// --fit: S_prefactor is the prefactor of the runs' mixture kind (all runs of one kind).
std::vector<Constant> parse_constants(const CalibrateCliOptions& o,
                                      std::span<const config::Case> stored) {
  bool any_size = false, any_density = false;
  for (const auto& c : stored)
    (c.mixture.kind == config::MixtureKind::Size ? any_size : any_density) = true;
  std::vector<std::string> names;
  for (const auto& n : o.fit) {
    if (n != "S_prefactor") {
      if (std::find(std::begin(compare::kConstantNames), std::end(compare::kConstantNames), n) ==
          std::end(compare::kConstantNames)) {
        std::vector<std::string> accepted{"S_prefactor"};
        accepted.insert(accepted.end(), std::begin(compare::kConstantNames),
                        std::end(compare::kConstantNames));
        throw config::InputError("--fit", n,
                                 "unknown constant (accepted: " + joined(accepted, ", ") + ")");
      }
      names.push_back(n);
      continue;
    }
    if (any_size && any_density) {
      throw config::InputError("--fit", n,
                               "the runs mix size and density mixtures: name "
                               "S_size_prefactor and/or S_density_prefactor");
    }
    names.emplace_back(any_size ? "S_size_prefactor" : "S_density_prefactor");
  }
  auto constants = parse_names<Constant>(names, compare::kConstantNames, "--fit");
  for (const Constant k : constants) {
    if ((k == Constant::SSizePrefactor && !any_size) ||
        (k == Constant::SDensityPrefactor && !any_density)) {
      throw config::InputError(
          "--fit", std::string(compare::name_of(k)),
          fmt::format("no DEM run is a {} mixture: the data cannot constrain it",
                      k == Constant::SSizePrefactor ? "size" : "density"));
    }
  }
  return constants;
}

// The folds of the hold-out: --holdout N: consecutive groups of N runs, each held out in turn
// (N = 1: leave-one-out); --holdout-runs: the named runs, as one fold.
std::vector<std::vector<std::size_t>> folds_of(const CalibrateCliOptions& o,
                                               std::span<const compare::CalibrationRun> runs,
                                               std::size_t constants) {
  std::vector<std::vector<std::size_t>> folds;
  const std::size_t K = runs.size();
  if (o.holdout) {
    const long N = *o.holdout;
    if (N < 1 || static_cast<std::size_t>(N) + constants > K) {
      throw config::InputError(
          "--holdout", std::to_string(N),
          fmt::format("must be at least 1 and leave at least as many runs as constants ({}) in "
                      "each fit: {} runs given",
                      constants, K));
    }
    for (std::size_t i = 0; i < K; i += static_cast<std::size_t>(N)) {
      folds.emplace_back();
      for (std::size_t k = i; k < std::min(K, i + static_cast<std::size_t>(N)); ++k)
        folds.back().push_back(k);
    }
  }
  return folds;
}

// The run whose file stem (or path) is `name`, among the runs read from `sources`; none is
// config::InputError(option, value, "<miss> (the stems)").
// One --dem argument: a run, or seeds of one condition joined by '+' (pooled).
std::vector<std::filesystem::path> fills_of(const std::filesystem::path& arg) {
  std::vector<std::filesystem::path> out;
  const std::string s = arg.string();
  for (std::size_t b = 0;;) {
    const std::size_t e = s.find('+', b);
    const std::string part = s.substr(b, e == std::string::npos ? std::string::npos : e - b);
    if (part.empty())
      throw config::InputError("--dem", s, "an empty name between '+' (seeds are A.h5+B.h5)");
    out.emplace_back(part);
    if (e == std::string::npos) return out;
    b = e + 1;
  }
}

// (Seeds pooled as one run, A.h5+B.h5, are named by the first's stem, or by the whole source.)
std::size_t run_named(const std::string& name, std::span<const std::string> sources,
                      const std::string& option, const std::string& value, const char* miss) {
  std::vector<std::string> stems;
  for (const auto& src : sources) stems.push_back(fills_of(src).front().stem().string());
  for (std::size_t i = sources.size(); i-- > 0;)  // the last match, as the options always took
    if (stems[i] == name || sources[i] == name) return i;
  throw config::InputError(option, value, std::string(miss) + " (" + joined(stems, ", ") + ")");
}

std::vector<std::size_t> named_holdout(const CalibrateCliOptions& o,
                                       std::span<const compare::CalibrationRun> runs) {
  std::vector<std::string> sources;
  for (const auto& r : runs) sources.push_back(r.source);
  std::vector<std::size_t> fold;
  for (const auto& name : o.holdout_runs)
    fold.push_back(run_named(name, sources, "--holdout-runs", name, "is none of the runs"));
  return fold;
}

// --window: T0:T1 sets the plateau window of every run, NAME=T0:T1 that of the run whose file
// stem (or path) is NAME, which overrides the former; a run named by none keeps its detected
// plateau, settled (the default) or as detected (--window detected; the rule of the fits
// recorded before settled was the default). A run whose relaxation does not fit (no plateau
// is detected) needs a window.
bool is_window_rule(const std::string& w) { return w == "settled" || w == "detected"; }

bool settled_rule(const CalibrateCliOptions& o) {
  std::optional<std::string> rule;
  for (const auto& w : o.windows) {
    if (!is_window_rule(w)) continue;
    if (rule) throw config::InputError("--window", w, "the plateau rule is given twice");
    rule = w;
  }
  return rule.value_or("settled") == "settled";
}

std::vector<std::optional<std::pair<double, double>>> plateau_windows(
    const CalibrateCliOptions& o, std::span<const std::string> sources) {
  std::optional<std::pair<double, double>> every;
  std::vector<std::optional<std::pair<double, double>>> out(sources.size());
  std::vector<bool> named(sources.size(), false);
  for (const auto& w : o.windows) {
    if (is_window_rule(w)) continue;
    const auto eq = w.find('=');
    if (eq == std::string::npos) {
      if (every) throw config::InputError("--window", w, "a window for every run is given twice");
      every = parse_window(w, "--window");
      continue;
    }
    const std::string name = w.substr(0, eq);
    std::pair<double, double> window;
    try {
      window = parse_window(w.substr(eq + 1), "--window");
    } catch (const config::InputError& e) {
      throw config::InputError("--window", w, e.reason());  // the whole NAME=T0:T1 named
    }
    const std::size_t found = run_named(name, sources, "--window", w, "names none of the runs");
    if (named[found]) throw config::InputError("--window", w, "gives " + name + " a second window");
    named[found] = true;
    out[found] = window;
  }
  for (std::size_t i = 0; i < sources.size(); ++i)
    if (!named[i]) out[i] = every;
  return out;
}

struct Outcome {
  std::vector<std::string> sources;
  std::vector<Constant> constants;
  std::vector<Figure> figures;
  Eigen::VectorXd start;
  compare::CalibrationFit fit;
  std::vector<compare::Prediction> predictions;  // every run, at the fitted constants
  std::vector<bool> in_fit;
  std::optional<compare::BootstrapResult> bootstrap;
  std::optional<compare::HoldoutSummary> holdout;
  std::string holdout_kind;
  double fill_spread = 0.0;
};

nlohmann::json number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json to_json(const config::Case& c, const compare::CalibrationProblem& pb,
                       const Outcome& r) {
  nlohmann::json j;
  j["command"] = "calibrate";
  j["case"] = c.source;
  j["dem_runs"] = r.sources;
  std::vector<std::string> figures;
  for (const Figure f : r.figures) figures.emplace_back(compare::name_of(f));
  j["residuals"] = figures;
  j["fill_spread"] = r.fill_spread;
  const auto& f = r.fit;
  nlohmann::json constants = nlohmann::json::array();
  for (std::size_t k = 0; k < r.constants.size(); ++k) {
    const auto e = static_cast<Eigen::Index>(k);
    constants.push_back({{"name", compare::name_of(r.constants[k])},
                         {"key", compare::key_of(r.constants[k])},
                         {"start", r.start[e]},
                         {"value", f.theta[e]},
                         {"error", number(f.error[e])},
                         {"error_scaled", number(f.error[e] * f.scale())},
                         {"bootstrap_sd", r.bootstrap ? number(r.bootstrap->sd[e]) : nullptr}});
  }
  j["constants"] = constants;
  nlohmann::json cov = nlohmann::json::array();
  for (Eigen::Index a = 0; a < f.covariance.rows(); ++a) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index b = 0; b < f.covariance.cols(); ++b) row.push_back(f.covariance(a, b));
    cov.push_back(row);
  }
  j["covariance"] = cov;
  j["chi2"] = f.chi2;
  j["dof"] = f.dof;
  j["chi2_per_dof"] = f.dof > 0 ? number(f.chi2 / static_cast<double>(f.dof)) : nullptr;
  j["iterations"] = f.iterations;
  j["converged"] = f.converged;
  std::vector<std::string> unconstrained;
  for (const Constant k : f.unconstrained) unconstrained.emplace_back(compare::name_of(k));
  j["unconstrained"] = unconstrained;
  nlohmann::json runs = nlohmann::json::array();
  for (std::size_t i = 0; i < pb.runs.size(); ++i) {
    const auto& run = pb.runs[i];
    const auto& p = r.predictions[i];
    runs.push_back({{"source", run.source},
                    {"name", run.name},
                    {"in_fit", static_cast<bool>(r.in_fit[i])},
                    {"dem",
                     {{"yR_final", run.dem.yR_f.value},
                      {"yR_final_error", run.dem.yR_f.error},
                      {"tau", run.dem.relaxation.tau},
                      {"tau_error", number(run.dem.relaxation.tau_error)},
                      {"D_z", run.dem.D_z.value},
                      {"D_z_error", run.dem.D_z.error},
                      {"D_y", number(run.dem.has_D_y ? run.dem.D_y.value : std::nan(""))},
                      {"D_y_error", number(run.dem.has_D_y ? run.dem.D_y.error : std::nan(""))},
                      {"yR_final_interior", number(run.dem.yR_f_interior.value)},
                      {"yR_final_interior_error", number(run.dem.yR_f_interior.error)},
                      {"diffusion_window", {run.dem.diffusion_start, run.dem.diffusion_end}},
                      {"window", {run.dem.window_start, run.dem.window_end}},
                      {"window_detected", run.dem.window_detected},
                      {"window_moves", run.dem.window_moves},
                      {"window_settled", run.dem.window_settled}}},
                    {"model",
                     {{"yR_final", number(p.yR_f)},
                      {"tau", number(p.tau)},
                      {"D_z", p.D},
                      {"D_y", p.D},
                      {"yR_final_interior", number(p.yR_interior)}}}});
  }
  j["runs"] = runs;
  if (r.bootstrap) {
    const auto& b = *r.bootstrap;
    j["bootstrap"] = {{"replicates", b.replicates}, {"used", b.used}, {"seed", b.seed}};
    j["bootstrap"]["mean"] = nlohmann::json::array();
    j["bootstrap"]["sd"] = nlohmann::json::array();
    for (Eigen::Index k = 0; k < b.sd.size(); ++k) {
      j["bootstrap"]["mean"].push_back(number(b.mean[k]));
      j["bootstrap"]["sd"].push_back(number(b.sd[k]));
    }
  } else {
    j["bootstrap"] = nullptr;
  }
  if (r.holdout) {
    const auto& h = *r.holdout;
    nlohmann::json held = nlohmann::json::array();
    for (const auto& x : h.runs) {
      std::vector<double> theta(x.theta.data(), x.theta.data() + x.theta.size());
      held.push_back({{"source", pb.runs[x.run].source},
                      {"yR_final_dem", x.yR_f_dem},
                      {"yR_final_dem_error", x.yR_f_dem_error},
                      {"yR_final_model", number(x.yR_f_model)},
                      {"yR_final_model_error", number(x.yR_f_model_error)},
                      {"relative_error", number(x.relative_error)},
                      {"relative_error_error", number(x.relative_error_error)},
                      {"constants", theta}});
    }
    // (the yR_final_* keys of each held-out run hold the figure named here)
    j["holdout"] = {
        {"kind", r.holdout_kind},
        {"figure", compare::name_of(h.figure)},
        {"runs", held},
        {"mean_relative_error", number(h.mean_relative_error.value)},
        {"mean_relative_error_error", number(h.mean_relative_error.error)},
        {"mean_absolute_relative_error", number(h.mean_absolute_relative_error.value)},
        {"mean_absolute_relative_error_error", number(h.mean_absolute_relative_error.error)}};
  } else {
    j["holdout"] = nullptr;
  }
  return j;
}

std::string shown(double v, const char* spec = "{:.4g}") {
  return std::isfinite(v) ? fmt::format(fmt::runtime(spec), v) : std::string("n/a");
}

void print_summary(const compare::CalibrationProblem& pb, const Outcome& r) {
  const auto& f = r.fit;
  std::vector<std::string> names, figures;
  for (const Constant k : r.constants) names.emplace_back(compare::name_of(k));
  for (const Figure g : r.figures) figures.emplace_back(compare::name_of(g));
  fmt::print("segmix calibrate: {} fitted to {} of {} DEM run{} ({})\n", joined(names, ", "),
             f.runs.size(), pb.runs.size(), pb.runs.size() > 1 ? "s" : "", joined(figures, ", "));
  if (r.fill_spread > 0.0)
    fmt::print("  yR_f errors include a spread between fills of {:.3g} % (--fill-spread)\n",
               100.0 * r.fill_spread);
  fmt::print("  {:<20} {:>10} {:>10} {:>12} {:>12} {:>12}\n", "constant", "start", "fitted",
             "+- cov", "+- scaled", "+- bootstrap");
  for (std::size_t k = 0; k < r.constants.size(); ++k) {
    const auto e = static_cast<Eigen::Index>(k);
    fmt::print("  {:<20} {:>10.4g} {:>10.5g} {:>12} {:>12} {:>12}\n", names[k], r.start[e],
               f.theta[e], shown(f.error[e], "{:.3g}"), shown(f.error[e] * f.scale(), "{:.3g}"),
               r.bootstrap ? shown(r.bootstrap->sd[e], "{:.3g}") : std::string("-"));
  }
  fmt::print("  chi^2 = {:.4g} for {} degrees of freedom{}; {} iterations, {}\n", f.chi2, f.dof,
             f.dof > 0 ? fmt::format(" (chi^2/dof = {:.3g})", f.chi2 / static_cast<double>(f.dof))
                       : std::string(),
             f.iterations, f.converged ? "converged" : "NOT converged");
  for (Eigen::Index a = 0; a < f.covariance.rows(); ++a)
    for (Eigen::Index b = a + 1; b < f.covariance.cols(); ++b)
      fmt::print("  correlation {} / {}: {:+.3f}\n", names[static_cast<std::size_t>(a)],
                 names[static_cast<std::size_t>(b)],
                 f.covariance(a, b) / std::sqrt(f.covariance(a, a) * f.covariance(b, b)));
  if (r.bootstrap)
    fmt::print("  bootstrap: {} of {} resamples of the runs refitted (seed {})\n",
               r.bootstrap->used, r.bootstrap->replicates, r.bootstrap->seed);
  // the diffusivity column: D_y where the objective holds it, else D_z
  const bool across = std::find(r.figures.begin(), r.figures.end(), Figure::Dy) != r.figures.end();
  fmt::print("  {:<28} {:>18} {:>9} {:>17} {:>9} {:>20} {:>10}\n", "run", "yR_f DEM", "model",
             "tau DEM (s)", "model", across ? "D_y DEM (m^2/s)" : "D_z DEM (m^2/s)", "model");
  for (std::size_t i = 0; i < pb.runs.size(); ++i) {
    const auto& run = pb.runs[i];
    const auto& p = r.predictions[i];
    fmt::print("  {:<28} {:>18} {:>9} {:>17} {:>9} {:>20} {:>10}\n",
               run.name + (r.in_fit[i] ? "" : " (held out)"),
               fmt::format("{:.4f} +- {:.4f}", run.dem.yR_f.value, run.dem.yR_f.error),
               shown(p.yR_f, "{:.4f}"),
               fmt::format("{:.4g} +- {}", run.dem.relaxation.tau,
                           shown(run.dem.relaxation.tau_error, "{:.2g}")),
               shown(p.tau),
               fmt::format("{:.4g} +- {:.2g}", across ? run.dem.D_y.value : run.dem.D_z.value,
                           across ? run.dem.D_y.error : run.dem.D_z.error),
               shown(p.D));
    if (std::find(r.figures.begin(), r.figures.end(), Figure::YRInterior) != r.figures.end())
      fmt::print(
          "  {:<28} {:>18} {:>9}   (interior index)\n", "",
          fmt::format("{:.4f} +- {:.4f}", run.dem.yR_f_interior.value, run.dem.yR_f_interior.error),
          shown(p.yR_interior, "{:.4f}"));
    if (!run.dem.window_detected)
      fmt::print("  {:<28} plateau window {:.4g}-{:.4g} s of sheared time (--window)\n", "",
                 run.dem.window_start, run.dem.window_end);
    else if (run.dem.window_moves > 0 || !run.dem.window_settled)
      fmt::print(
          "  {:<28} plateau window {:.4g}-{:.4g} s of sheared time ({}, moved on {} time{})\n", "",
          run.dem.window_start, run.dem.window_end,
          run.dem.window_settled ? "settled" : "NOT settled: yR still drifts", run.dem.window_moves,
          run.dem.window_moves == 1 ? "" : "s");
  }
  if (r.holdout) {
    const auto& h = *r.holdout;
    fmt::print("  hold-out ({}): {} mean relative error {} +- {} %, mean |error| {} +- {} %\n",
               r.holdout_kind, compare::name_of(h.figure),
               shown(100.0 * h.mean_relative_error.value, "{:+.2f}"),
               shown(100.0 * h.mean_relative_error.error, "{:.2f}"),
               shown(100.0 * h.mean_absolute_relative_error.value, "{:.2f}"),
               shown(100.0 * h.mean_absolute_relative_error.error, "{:.2f}"));
    for (const auto& x : h.runs)
      fmt::print("    {:<26} DEM {:.4f}, model {} +- {}: {} +- {} %\n", pb.runs[x.run].name,
                 x.yR_f_dem, shown(x.yR_f_model, "{:.4f}"), shown(x.yR_f_model_error, "{:.2g}"),
                 shown(100.0 * x.relative_error, "{:+.2f}"),
                 shown(100.0 * x.relative_error_error, "{:.2f}"));
  }
}

std::string command_line(const CalibrateCliOptions& o) {
  std::string s = "segmix calibrate";
  if (o.case_path) s += " " + o.case_path->string();
  for (const auto& x : o.overrides) s += " --set " + x;
  s += " --dem";
  for (const auto& d : o.dem) s += " " + d.string();
  s += " --fit " + joined(o.fit) + " --residuals " + joined(o.residuals);
  if (o.diffusion_window) s += " --diffusion-window " + *o.diffusion_window;
  for (const auto& w : o.windows) s += " --window " + w;
  if (o.holdout) s += fmt::format(" --holdout {}", *o.holdout);
  if (!o.holdout_runs.empty()) s += " --holdout-runs " + joined(o.holdout_runs);
  if (o.bootstrap > 0) s += fmt::format(" --bootstrap {} --seed {}", o.bootstrap, o.seed);
  if (o.fill_spread > 0.0) s += fmt::format(" --fill-spread {}", o.fill_spread);
  if (o.output) s += " -o " + o.output->string();
  return s;
}

// The [calibration] section of the calibrated case (config/case.hpp): the conditions of the
// runs in the fit, each from its stored case (a pooled run's is its first fill's: the fills
// share the condition), and the held-out mean |relative error| of yR_f when the hold-out
// predicted yR_f (not its interior index) and gave a number.
std::string calibration_section(std::span<const compare::CalibrationRun> runs, const Outcome& r) {
  struct Extent {
    double lo = std::numeric_limits<double>::infinity();
    double hi = -std::numeric_limits<double>::infinity();
    void add(double v) { lo = std::min(lo, v), hi = std::max(hi, v); }
  };
  Extent shear_rate, overburden, height;
  for (const std::size_t i : r.fit.runs) {
    const config::Case& c = runs[i].stored;
    shear_rate.add(c.flow.shear_rate);
    overburden.add(c.overburden_lithostatic());
    height.add(c.flow.height);
  }
  std::ostringstream os;
  os << "[calibration]\n";
  os << "runs = " << r.fit.runs.size() << "\n";
  auto range = [&](const char* quantity, const Extent& e) {
    os << quantity << "_min = " << config::format_value(e.lo) << "\n";
    os << quantity << "_max = " << config::format_value(e.hi) << "\n";
  };
  range("shear_rate", shear_rate);
  range("overburden_lithostatic", overburden);
  range("height", height);
  if (r.holdout && r.holdout->figure == Figure::YRFinal &&
      std::isfinite(r.holdout->mean_absolute_relative_error.value))
    os << "held_out_yR_f_error = "
       << config::format_value(r.holdout->mean_absolute_relative_error.value) << "\n";
  return os.str();
}

// The calibrated case file (see the top of this file).
void write_case(const std::filesystem::path& path, const CalibrateCliOptions& o,
                const config::Case& base, const config::ModelParams& m,
                std::span<const compare::CalibrationRun> runs, const Outcome& r) {
  const auto& f = r.fit;
  std::ostringstream os;
  os << "# segmix calibrate: closure constants fitted to " << f.runs.size() << " DEM run"
     << (f.runs.size() > 1 ? "s" : "") << "\n";
  for (const std::size_t i : f.runs) os << "#   run: " << r.sources[i] << "\n";
  os << "# command: " << command_line(o) << "\n";
  os << "# " << io::provenance_line() << "\n";
  std::string sets;
  for (std::size_t k = 0; k < r.constants.size(); ++k) {
    const auto e = static_cast<Eigen::Index>(k);
    os << fmt::format("# fitted: {} = {} +- {} (covariance; x{:.3g} scaled by sqrt(chi^2/dof)){}\n",
                      compare::key_of(r.constants[k]), config::format_value(f.theta[e]),
                      shown(f.error[e], "{:.3g}"), f.scale(),
                      r.bootstrap ? ", bootstrap sd " + shown(r.bootstrap->sd[e], "{:.3g}") : "");
    sets += fmt::format(" --set {}={}", compare::key_of(r.constants[k]),
                        config::format_value(f.theta[e]));
  }
  for (const Constant k : f.unconstrained)
    os << "# NOT CONSTRAINED by the data: " << compare::key_of(k) << "\n";
  os << "# chi^2 = " << fmt::format("{:.4g}", f.chi2) << " for " << f.dof
     << " degrees of freedom\n";
  os << "# merge into another case with:" << sets << "\n";
  os << "# [model] is the calibrated model; the other sections are those of " << base.source
     << ",\n# so that segmix steady and segmix run accept this file as it is.\n";
  os << "[model]\n";
  const bool size = base.mixture.kind == config::MixtureKind::Size;
  os << (size ? "S_size_prefactor = " : "S_density_prefactor = ")
     << config::format_value(size ? m.S_size_prefactor : m.S_density_prefactor) << "\n";
  os << "C_D = " << config::format_value(m.C_D) << "\n";
  os << "pressure = \"" << config::to_string(m.pressure) << "\"\n";
  if (m.p_crit) os << "p_crit = " << config::format_value(*m.p_crit) << "\n";
  if (m.p_crit_lithostatic)
    os << "p_crit_lithostatic = " << config::format_value(*m.p_crit_lithostatic) << "\n";
  if (m.p_crit || m.p_crit_lithostatic)
    os << "cutoff = \"" << config::to_string(m.cutoff) << "\"\n";
  if (m.I_c) os << "I_c = " << config::format_value(*m.I_c) << "\n";
  if (m.S_pressure_exponent != 0.5)
    os << "S_pressure_exponent = " << config::format_value(m.S_pressure_exponent) << "\n";
  if (m.S_shear_exponent != 0.0)
    os << "S_shear_exponent = " << config::format_value(m.S_shear_exponent) << "\n";
  if (m.S_shear_exponent_growth != 0.0)
    os << "S_shear_exponent_growth = " << config::format_value(m.S_shear_exponent_growth) << "\n";
  if (m.S_pressure_exponent_slope != 0.0)
    os << "S_pressure_exponent_slope = " << config::format_value(m.S_pressure_exponent_slope)
       << "\n";
  if (m.D_wall_ratio != 1.0)
    os << "D_wall_ratio = " << config::format_value(m.D_wall_ratio) << "\n";
  if (m.D_wall_length != 0.0)
    os << "D_wall_length = " << config::format_value(m.D_wall_length) << "\n";
  os << "\n" << calibration_section(runs, r);
  // (the base's own [calibration], when it is a calibrated case, is of other runs)
  toml::table rest = toml::parse(base.resolved_toml);
  rest.erase("model");
  rest.erase("calibration");
  os << "\n" << rest << "\n";
  io::AtomicOutput out(path);
  {
    std::ofstream file(out.temporary_path());
    file << os.str();
    file.close();
    if (!file) throw std::runtime_error("cannot write " + out.temporary_path().string());
  }
  out.publish();
}

int run_calibrate(const CalibrateCliOptions& o) {
  const config::Case c = load_shared_case(o.case_path, o.overrides);
  // -o checked and locked before any DEM run is read (io/output_guard.hpp): not an input, not
  // a device, not in use by another run.
  io::OutputGuard guard;
  if (o.case_path) guard.input(*o.case_path, "the case file");
  for (const auto& arg : o.dem)
    for (const auto& p : fills_of(arg)) guard.input(p, "a DEM run (--dem)");
  if (o.output) guard.output(*o.output, "-o");
  guard.check_and_lock();
  const auto figures = parse_names<Figure>(o.residuals, compare::kFigureNames, "--residuals");
  if (o.holdout && !o.holdout_runs.empty())
    throw config::InputError("--holdout", std::to_string(*o.holdout),
                             "give --holdout or --holdout-runs, not both");
  // each --dem: one run, or the seeds of one condition (A.h5+B.h5), pooled
  std::vector<std::vector<compare::DemRecord>> records;
  std::vector<config::Case> stored;
  Outcome r;
  for (const auto& arg : o.dem) {
    records.emplace_back();
    std::string source;
    for (const auto& p : fills_of(arg)) {
      records.back().push_back(compare::read_dem_record(p));
      stored.push_back(compare::stored_case(records.back().back()));
      if (o.case_path)
        compare::check_mixture_matches(c, stored.back(), records.back().back().source);
      source += (source.empty() ? "" : "+") + records.back().back().source;
    }
    r.sources.push_back(source);
  }
  r.figures = figures;
  r.fill_spread = o.fill_spread;
  r.constants = parse_constants(o, stored);
  const std::size_t n = r.constants.size();
  // Each run gives one residual per figure: one run's yR_f and tau can fix S and C_D (whether
  // they do, the normal matrix says: "the runs do not constrain" below).
  auto residuals = [&](std::size_t runs) { return runs * figures.size(); };
  if (residuals(records.size()) < n) {
    throw config::InputError(
        "--dem", fmt::format("{} run{}", records.size(), records.size() > 1 ? "s" : ""),
        fmt::format("{} residual{} ({} figure{} a run, --residuals), fewer than the {} constants "
                    "to fit: give more runs or figures",
                    residuals(records.size()), residuals(records.size()) > 1 ? "s" : "",
                    figures.size(), figures.size() > 1 ? "s" : "", n));
  }
  compare::CalibrationProblem pb;
  pb.constants = r.constants;
  pb.figures = figures;
  pb.model = c.model;
  r.start.resize(static_cast<Eigen::Index>(n));
  for (std::size_t k = 0; k < n; ++k) {
    if (r.constants[k] == Constant::PCrit && c.model.p_crit) {
      throw config::InputError(
          c.source, "model.p_crit",
          "--fit p_crit fits the cutoff in multiples of rho_B g h: give "
          "model.p_crit_lithostatic (its starting value) instead of model.p_crit (Pa)");
    }
    const bool smooth_cutoff =
        (c.model.p_crit || c.model.p_crit_lithostatic ||
         std::find(r.constants.begin(), r.constants.end(), Constant::PCrit) != r.constants.end()) &&
        c.model.cutoff == config::CutoffShape::Smooth;
    if (r.constants[k] == Constant::InertialCritical && smooth_cutoff) {
      throw config::InputError(c.source, "model.cutoff",
                               "--fit I_c needs the step cutoff or none: the inertial weakening "
                               "is not combined with model.cutoff = \"smooth\"");
    }
    const bool fits_I_c = std::find(r.constants.begin(), r.constants.end(),
                                    Constant::InertialCritical) != r.constants.end();
    if ((r.constants[k] == Constant::SPressureExponent ||
         r.constants[k] == Constant::SPressureExponentSlope) &&
        (smooth_cutoff || fits_I_c || c.model.I_c)) {
      throw config::InputError(c.source, smooth_cutoff ? "model.cutoff" : "model.I_c",
                               fmt::format("--fit {} needs the step cutoff or none and no "
                                           "inertial weakening (no closed-form integral otherwise)",
                                           compare::name_of(r.constants[k])));
    }
    r.start[static_cast<Eigen::Index>(k)] = compare::starting_value(c.model, r.constants[k]);
  }
  pb.model = compare::with_constants(c.model, r.constants, r.start);
  compare::CompareOptions measure;
  measure.settled_window = settled_rule(o);
  if (o.diffusion_window) set_diffusion_window(measure, *o.diffusion_window);
  const auto windows = plateau_windows(o, r.sources);
  if (!(o.fill_spread >= 0.0 && o.fill_spread < 1.0))
    throw config::InputError("--fill-spread", fmt::format("{}", o.fill_spread),
                             "must be a relative standard deviation, 0 <= S < 1");
  for (std::size_t i = 0; i < records.size(); ++i) {
    measure.window = windows[i];
    pb.runs.push_back(compare::prepare_run(records[i], pb.model, figures, 1e-8, measure));
    compare::add_fill_spread(pb.runs.back(), o.fill_spread);
  }

  const auto named = named_holdout(o, pb.runs);
  std::vector<std::size_t> train;
  for (std::size_t i = 0; i < pb.runs.size(); ++i)
    if (std::find(named.begin(), named.end(), i) == named.end()) train.push_back(i);
  if (residuals(train.size()) < n) {
    throw config::InputError("--holdout-runs", joined(o.holdout_runs),
                             fmt::format("leaves {} runs ({} residuals) to fit {} constants",
                                         train.size(), residuals(train.size()), n));
  }
  const auto folds = folds_of(o, pb.runs, n);
  if (o.bootstrap != 0 && (o.bootstrap < 2 || train.size() < 2)) {
    throw config::InputError("--bootstrap", std::to_string(o.bootstrap),
                             fmt::format("needs at least 2 resamples and 2 runs in the fit ({} "
                                         "given)",
                                         train.size()));
  }
  // A resample is refitted only if it holds at least as many distinct runs as constants; with
  // no more runs than constants, the only such resamples are the fitted set itself, whose
  // spread (zero) would read as an error.
  if (o.bootstrap != 0 && train.size() <= n) {
    throw config::InputError(
        "--bootstrap", std::to_string(o.bootstrap),
        fmt::format("needs more runs in the fit than constants ({} runs, {} constants): every "
                    "resample that can be refitted would be the same runs",
                    train.size(), n));
  }

  try {
    r.fit = compare::fit_constants(pb, train, r.start);
  } catch (const std::runtime_error& e) {
    throw NumericalFailure(std::string("calibrate: ") + e.what());
  }
  r.in_fit.assign(pb.runs.size(), false);
  for (const std::size_t i : train) r.in_fit[i] = true;
  const config::ModelParams fitted = compare::with_constants(pb.model, r.constants, r.fit.theta);
  for (const auto& run : pb.runs) r.predictions.push_back(compare::predict(run, fitted));
  if (o.bootstrap > 0)
    r.bootstrap = compare::bootstrap_runs(pb, r.fit, static_cast<int>(o.bootstrap), o.seed);
  if (!folds.empty()) {
    r.holdout = compare::holdout(pb, folds, r.start);
    r.holdout_kind = *o.holdout == 1 ? "leave-one-out" : fmt::format("groups of {}", *o.holdout);
  } else if (!named.empty()) {
    const std::vector<std::vector<std::size_t>> one{named};
    r.holdout = compare::holdout(pb, one, r.start);
    r.holdout_kind = "named runs";
  }

  if (o.json)
    print_json(to_json(c, pb, r));
  else
    print_summary(pb, r);
  if (o.output) write_case(*o.output, o, o.case_path ? c : stored.front(), fitted, pb.runs, r);
  if (!r.fit.unconstrained.empty()) {
    std::vector<std::string> names;
    for (const Constant k : r.fit.unconstrained) names.emplace_back(compare::name_of(k));
    throw NumericalFailure(fmt::format(
        "calibrate: the runs do not constrain {} (the normal matrix is singular in {}): fit "
        "fewer constants, or add runs or residuals that depend on them",
        joined(names, ", "), names.size() > 1 ? "their combination" : "it"));
  }
  if (!r.fit.converged) {
    throw NumericalFailure(fmt::format(
        "calibrate: Levenberg-Marquardt did not converge in {} iterations", r.fit.iterations));
  }
  return 0;
}

}  // namespace

void register_calibrate(CLI::App& app, int& exit_status) {
  auto opts = std::make_shared<CalibrateCliOptions>();
  auto* sub = app.add_subcommand(
      "calibrate",
      "Fit the closure constants (S prefactor, C_D, P_crit) to DEM runs by weighted least "
      "squares: values with covariance and bootstrap errors, hold-out errors, a calibrated case");
  sub->add_option("CASE", opts->case_path,
                  "Case whose [model] is the starting point (and whose mixture every run must "
                  "have); default: the built-in case, no mixture check");
  sub->add_option("--set", opts->overrides,
                  "Override a key of CASE, SECTION.KEY=VALUE (repeatable; `segmix keys`)")
      ->type_name("SECTION.KEY=VALUE")
      ->allow_extra_args(false);
  sub->add_option("--dem", opts->dem,
                  "DEM runs (segmix dem -o output), each measured on its own stored case; seeds "
                  "of one condition joined by '+' (A.h5+B.h5) are one run, pooled over the "
                  "time all of them hold, their scatter in its errors")
      ->required()
      ->type_name("RUN.h5 ...");
  sub->add_option(
         "--fit", opts->fit,
         "Constants to fit: S_prefactor (of the runs' mixture kind), S_size_prefactor, "
         "S_density_prefactor, C_D, p_crit (model.p_crit_lithostatic), I_c, S_pressure_exponent, "
         "S_shear_exponent, S_shear_exponent_growth, S_pressure_exponent_slope, D_wall_ratio")
      ->delimiter(',')
      ->capture_default_str()
      ->type_name("NAME,...");
  sub->add_option("--residuals", opts->residuals,
                  "DEM figures in the objective, each weighted by its standard error: yR_f, "
                  "tau, D_z, D_y (the diffusivity across the flow; C_D gdot d_bar^2 is "
                  "compared with D_z, D_y or both), yR_f_interior (the index over the bins a "
                  "largest diameter from the walls: the bulk without the wall layers)")
      ->delimiter(',')
      ->capture_default_str()
      ->type_name("NAME,...");
  sub->add_option("--diffusion-window", opts->diffusion_window,
                  "Sheared time over which each run's D_z and D_y are fitted (default: its "
                  "[dem.fit_start, dem.fit_end]), or \"plateau\": each run's plateau window")
      ->type_name("T0:T1|plateau");
  sub->add_option("--window", opts->windows,
                  "Plateau window in sheared time: T0:T1 for every run, NAME=T0:T1 for the run "
                  "of that file stem (repeatable; default: each run's settled plateau, as "
                  "compare finds it), or the rule for the runs without one: \"settled\" or "
                  "\"detected\" (from 4 relaxation times to the end, never moved)")
      ->type_name("[NAME=]T0:T1|settled|detected");
  sub->add_option("--holdout", opts->holdout,
                  "Hold out consecutive groups of N runs in turn and predict their yR_f (their "
                  "yR_f_interior when the residuals hold it and not yR_f) from "
                  "the others (1: leave-one-out)")
      ->type_name("N");
  sub->add_option("--holdout-runs", opts->holdout_runs,
                  "Leave these runs (file stems) out of the fit and predict their yR_f")
      ->delimiter(',')
      ->type_name("NAME,...");
  sub->add_option("--bootstrap", opts->bootstrap,
                  "Refit B resamples of the runs (with replacement) for bootstrap errors")
      ->type_name("B");
  sub->add_option("--seed", opts->seed, "Seed of the bootstrap's resampling")
      ->capture_default_str();
  sub->add_option("--fill-spread", opts->fill_spread,
                  "Relative standard deviation of yR_f between fills (seeds) of one condition, "
                  "added in quadrature to each run's yR_f and yR_f_interior errors (over sqrt(n) "
                  "for n pooled seeds), in the weights and in the held-out errors "
                  "(docs/validation.md)")
      ->capture_default_str()
      ->type_name("S");
  sub->add_flag("--json", opts->json, "Print one JSON object with the results on stdout");
  sub->add_option("-o,--output", opts->output,
                  "Write the calibrated case ([model] fitted, [calibration]: the ranges of "
                  "flow.shear_rate, overburden and flow.height of the runs fitted, their number "
                  "and the held-out error of yR_f; the rest of CASE) to this TOML file")
      ->type_name("FILE.toml");
  sub->callback(
      [opts, &exit_status] { exit_status = guarded([&] { return run_calibrate(*opts); }); });
}

}  // namespace segmix::cli
