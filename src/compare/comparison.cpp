#include "segmix/compare/comparison.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

#include "segmix/config/case_reader.hpp"
#include "segmix/dem/params.hpp"
#include "segmix/numerics/continuum_1d.hpp"
#include "segmix/physics/closures.hpp"
#include "segmix/physics/segregation_index.hpp"

namespace segmix::compare {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The piecewise-linear curve through (x_k, y_k) (x rising) at x, constant beyond its ends.
double piecewise_linear(std::span<const double> x, std::span<const double> y, double at) {
  const auto hi = std::upper_bound(x.begin(), x.end(), at);
  if (hi == x.begin()) return y.front();
  if (hi == x.end()) return y.back();
  const std::size_t k = static_cast<std::size_t>(hi - x.begin());
  const double w = (at - x[k - 1]) / (x[k] - x[k - 1]);
  return (1.0 - w) * y[k - 1] + w * y[k];
}

bool same(double a, double b) {
  return std::fabs(a - b) <= 1e-9 * std::max(std::fabs(a), std::fabs(b));
}

RunCase run_case(const DemRecord& r) {
  return parse_run_case(r.case_toml, r.source + " (stored case)");
}

// InputError naming `key` of case c when the run `file` has another value.
void check_same(const config::Case& c, const std::string& file, std::string_view key, double mine,
                double theirs) {
  if (same(mine, theirs)) return;
  throw config::InputError(
      c.source, std::string(key),
      fmt::format("= {} does not match the DEM run {} ({})", config::format_value(mine), file,
                  config::format_value(theirs)));
}

// The case must describe the run's mixture and flow: the comparison would otherwise answer
// another question than the user asked.
void check_matches(const config::Case& c, const config::Case& run, const std::string& file) {
  check_mixture_matches(c, run, file);
  auto mismatch = [&](std::string_view key, double mine, double theirs) {
    check_same(c, file, key, mine, theirs);
  };
  mismatch("flow.shear_rate", c.flow.shear_rate, run.flow.shear_rate);
  mismatch("flow.gravity", c.flow.gravity, run.flow.gravity);
  mismatch("flow.overburden", c.overburden(), run.overburden());
}

// Least-squares slope of y(t) over the samples with a <= t <= b.
double windowed_slope(std::span<const double> t, std::span<const double> y, double a, double b) {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k] < a || t[k] > b) continue;
    n += 1, sx += t[k], sy += y[k], sxx += t[k] * t[k], sxy += t[k] * y[k];
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

// D_z of one run over its fit window [t0, t1] (dem::fit_diffusivity, as the run computed it
// over [dem.fit_start, dem.fit_end]), with its error from the scatter of the slopes of the
// window's three thirds (MSD_z is cumulative, so its samples are not independent). A third
// with fewer than 3 samples has no slope: the run cannot give D_z an uncertainty, which the
// comparison needs (it is refused, naming what would do). `window`: [t0, t1] is
// --diffusion-window's, not the run's [dem.fit_start, dem.fit_end].
Estimate diffusion_of(const DemRecord& r, double t0, double t1_fit, bool window) {
  const double t1 = std::min(t1_fit, r.t.back());
  auto samples = [&](double a, double b) {
    return std::count_if(r.t.begin(), r.t.end(), [&](double t) { return t >= a && t <= b; });
  };
  auto slope = [&](double a, double b) { return windowed_slope(r.t, r.msd_z, a, b); };
  double parts[3];
  for (int k = 0; k < 3; ++k) {
    const double a = t0 + k * (t1 - t0) / 3, b = t0 + (k + 1) * (t1 - t0) / 3;
    if (!(t1 > t0) || samples(a, b) < 3) {
      throw config::InputError(
          r.source, "--dem",
          fmt::format("D_z has no uncertainty: its fit window [{}, min({}, end of run)] = "
                      "[{:.4g}, {:.4g}] s holds {} samples, and each third needs at least 3 (the "
                      "run's samples are {:.4g} s apart; run it longer or {})",
                      window ? "T0" : "dem.fit_start", window ? "T1" : "dem.fit_end", t0, t1,
                      samples(t0, t1), r.t.size() > 1 ? r.t[1] - r.t[0] : 0.0,
                      window ? "widen --diffusion-window" : "lower dem.fit_start"));
    }
    parts[k] = 0.5 * slope(a, b);
  }
  const double mean = (parts[0] + parts[1] + parts[2]) / 3.0;
  double ss = 0.0;
  for (const double p : parts) ss += (p - mean) * (p - mean);
  return {dem::fit_diffusivity(r.t, r.msd_z, t0, t1_fit), std::sqrt(ss / 2.0 / 3.0)};
}

}  // namespace

Estimate combine(std::span<const Estimate> e) {
  const double n = static_cast<double>(e.size());
  double mean = 0.0, own = 0.0;
  for (const auto& x : e) mean += x.value / n, own += x.error * x.error;
  Estimate out{mean, std::sqrt(own) / n};
  if (e.size() >= 2) {
    double ss = 0.0;
    for (const auto& x : e) ss += (x.value - mean) * (x.value - mean);
    out.error = std::max(out.error, std::sqrt(ss / (n - 1.0) / n));
  }
  return out;
}

namespace {

// yR over the interior slab of `cmp` from the concentration of each of its bins.
double interior_index(const Comparison& cmp, const std::function<double(std::size_t)>& c_of_bin) {
  physics::RisingMoments moments;
  std::size_t bins = 0;
  for (std::size_t b = 0; b < cmp.interior.size(); ++b)
    if (cmp.interior[b]) moments.add(cmp.profile_y[b], c_of_bin(b)), ++bins;
  if (bins < 2) return kNaN;
  return physics::segregation_index(moments, cmp.interior_lo, cmp.interior_hi);
}

// Mean of the continuum cells over [lo, hi] (overlap-weighted), the cells of grid g.
double cell_average(const numerics::Grid1D& g, std::span<const double> c, double lo, double hi) {
  double sum = 0.0, len = 0.0;
  for (std::size_t i = 0; i < g.cells; ++i) {
    const double a = static_cast<double>(i) * g.dy(), b = a + g.dy();
    const double w = std::max(0.0, std::min(b, hi) - std::max(a, lo));
    sum += w * c[i];
    len += w;
  }
  return len > 0.0 ? sum / len : kNaN;
}

}  // namespace

void check_mixture_matches(const config::Case& c, const config::Case& run,
                           const std::string& file) {
  auto mismatch = [&](std::string_view key, double mine, double theirs) {
    check_same(c, file, key, mine, theirs);
  };
  if (c.mixture.kind != run.mixture.kind) {
    throw config::InputError(
        c.source, "mixture.kind",
        fmt::format("= \"{}\" does not match the DEM run {} (\"{}\")",
                    config::to_string(c.mixture.kind), file, config::to_string(run.mixture.kind)));
  }
  if (c.mixture.kind == config::MixtureKind::Size) {
    mismatch("mixture.d_S", c.mixture.d_S, run.mixture.d_S);
    mismatch("mixture.d_L", c.mixture.d_L, run.mixture.d_L);
    mismatch("mixture.rho", c.mixture.rho, run.mixture.rho);
  } else {
    mismatch("mixture.d", c.mixture.d, run.mixture.d);
    mismatch("mixture.rho_L", c.mixture.rho_L, run.mixture.rho_L);
    mismatch("mixture.rho_H", c.mixture.rho_H, run.mixture.rho_H);
  }
  mismatch("initial.c0", c.initial.c0, run.initial.c0);
}

config::Case stored_case(const DemRecord& r) { return run_case(r).c; }

namespace {

// The settled plateau window: while yR(t) over [start, end] drifts (its least-squares slope
// times the window's length L) by more than twice that drift's own standard error, the start
// moves half-way to the end, as long as the window stays at least four relaxation times long,
// 16 samples, and a quarter of the window it started from (two moves at most); a window that
// still drifts then is reported as not settled. The quarter: a drift that outlasts two halvings
// is a wander or a creep slower than the run, and a shorter window sees none of it in its
// error (a bed whose yR(t) rises within one sample has a 4 tau of milliseconds, and the
// window chased the last second's dip of a plateau wandering by +-0.02 over seconds, its
// error a tenth of that wander's, docs/validation.md). A one-stage
// relaxation fit takes the fast first stage of a bed whose yR then creeps on for tens of
// seconds (the density beds at X <= 1, docs/validation.md); its 4 tau start averages over the
// creep.
//
// The drift's error: for n_eff independent samples spread evenly over L, the slope's variance
// is sigma^2 / sum (t - t_mean)^2 = 12 sigma^2 / (n_eff L^2), so the drift's standard error is
// sqrt(12) times the mean's, sigma / sqrt(n_eff), which block averaging gives for the
// correlated series. (Against the mean's error alone, a stationary plateau would "drift" in
// more than half of its windows.)
void settle_window(Comparison& out) {
  constexpr std::size_t kMinSamples = 16;
  const double min_length =
      std::max(4.0 * out.relaxation.tau, 0.25 * (1.0 - 1e-9) * (out.window_end - out.window_start));
  for (;;) {
    std::vector<double> t, y;
    for (std::size_t i = 0; i < out.t.size(); ++i)
      if (out.t[i] >= out.window_start && out.t[i] <= out.window_end)
        t.push_back(out.t[i]), y.push_back(out.yR[i]);
    out.window_settled = false;
    if (t.size() < kMinSamples) return;
    out.window_drift = windowed_slope(t, y, t.front(), t.back()) * (t.back() - t.front());
    out.window_drift_error = std::sqrt(12.0) * block_average(y).error;
    out.window_settled = std::fabs(out.window_drift) <= 2.0 * out.window_drift_error;
    const double moved = 0.5 * (out.window_start + out.window_end);
    if (out.window_settled || out.window_end - moved < min_length ||
        static_cast<double>(t.size()) / 2.0 < kMinSamples)
      return;
    out.window_start = moved;
    ++out.window_moves;
  }
}

// The times of a that b holds too (both rising). A run extended by a restart (the campaign's,
// to a later t_end) holds one extra sample and profile row at the end of each stage, between
// two of the regular output times, which another fill extended at other times does not hold.
std::vector<double> shared_times(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> kept;
  std::size_t j = 0;
  for (double x : a) {
    while (j < b.size() && b[j] < x && !same(b[j], x)) ++j;
    if (j < b.size() && same(b[j], x)) kept.push_back(x);
  }
  return kept;
}

// The indices into `t` of the `shared` times (a subset of t, both rising), and how many of t's
// entries before the last shared time are not shared.
std::vector<std::size_t> shared_indices(const std::vector<double>& t,
                                        const std::vector<double>& shared, std::size_t& off_grid) {
  std::vector<std::size_t> index;
  off_grid = 0;
  std::size_t j = 0;
  for (double x : shared) {
    while (!same(t[j], x)) ++j, ++off_grid;
    index.push_back(j++);
  }
  return index;
}

// Whether profile row k of r averages a whole output window: not the row an extended run
// wrote at a stage's end, a fraction of a millisecond after the row before (its weight among
// the plateau's rows would be a whole window's; the row after it covers the window).
bool whole_window(const DemRecord& r, std::size_t k, double interval) {
  return k == 0 || r.profile_t[k] - r.profile_t[k - 1] >= 0.5 * interval;
}

std::vector<DemRecord> common_part(std::span<const DemRecord> runs, double& pooled_until) {
  // Seeds of one case sample at the same times; the campaign extends each run until its own
  // yR(t) has relaxed, so they may end at different times, and each extension adds a sample at
  // its start. Pooled, each is cut to the samples and profile windows all of them hold. Runs
  // whose regular output times differ (another output interval) share only a fraction of
  // them: refused, as are runs with other profile bins. (An extension's extra sample is one in
  // thousands: at most 1 % of a run's samples may be its own.)
  const DemRecord& first = runs[0];
  // each run against the first, so that a refusal names the run that differs
  for (const auto& r : runs.subspan(1)) {
    const std::vector<double> samples = shared_times(first.t, r.t);
    const std::vector<double> rows = shared_times(first.profile_t, r.profile_t);
    bool same_grid = r.bins() == first.bins() && same(r.bin_width, first.bin_width) &&
                     samples.size() >= 2 && !rows.empty();
    for (const DemRecord* q : {&first, &r}) {
      std::size_t samples_off = 0, rows_off = 0;
      shared_indices(q->t, samples, samples_off);
      shared_indices(q->profile_t, rows, rows_off);
      same_grid = same_grid && 100 * samples_off <= q->t.size() && 100 * rows_off <= q->rows();
    }
    if (!same_grid)
      throw config::InputError(
          r.source, "--dem",
          fmt::format("has {} samples, {} profile rows of {} bins; {} has {}, {} and {}, and the "
                      "two do not sample at the same times: several runs must be seeds of one "
                      "case, with the same output interval",
                      r.t.size(), r.rows(), r.bins(), first.source, first.t.size(), first.rows(),
                      first.bins()));
  }
  std::vector<double> t = first.t, rows = first.profile_t;
  for (const auto& r : runs.subspan(1))
    t = shared_times(t, r.t), rows = shared_times(rows, r.profile_t);
  std::vector<std::vector<std::size_t>> sample_index, row_index;
  for (const auto& r : runs) {
    std::size_t off = 0;
    sample_index.push_back(shared_indices(r.t, t, off));
    row_index.push_back(shared_indices(r.profile_t, rows, off));
  }
  if (t.size() < 2 || rows.empty())
    throw config::InputError(first.source, "--dem",
                             fmt::format("the {} runs share {} sample times and {} profile rows: "
                                         "too few to pool",
                                         runs.size(), t.size(), rows.size()));
  pooled_until = 0.0;
  for (const auto& r : runs)
    if (r.t.back() > t.back() && !same(r.t.back(), t.back())) pooled_until = t.back();
  std::vector<DemRecord> out(runs.begin(), runs.end());
  for (std::size_t k = 0; k < out.size(); ++k) {
    DemRecord& r = out[k];
    for (auto* v : {&r.t, &r.yR, &r.wall_y, &r.msd_z}) {
      if (v->empty()) continue;
      std::vector<double> kept;
      for (std::size_t i : sample_index[k]) kept.push_back((*v)[i]);
      *v = std::move(kept);
    }
    const std::size_t bins = r.bins();
    for (auto* v : {&r.c, &r.ux, &r.phi_y}) {
      if (v->empty()) continue;
      std::vector<double> kept;
      for (std::size_t row : row_index[k])
        kept.insert(kept.end(), v->begin() + static_cast<std::ptrdiff_t>(row * bins),
                    v->begin() + static_cast<std::ptrdiff_t>((row + 1) * bins));
      *v = std::move(kept);
    }
    r.profile_t = rows;
  }
  return out;
}

}  // namespace

Comparison measure_runs(const config::Case& c, std::span<const DemRecord> whole_runs,
                        const CompareOptions& options) {
  if (whole_runs.empty()) throw std::invalid_argument("compare_runs needs at least one DEM run");
  Comparison out;
  const std::vector<DemRecord> common = common_part(whole_runs, out.pooled_until);
  const std::span<const DemRecord> runs(common);
  std::vector<RunCase> cases;
  for (const auto& r : runs) {
    cases.push_back(run_case(r));
    check_matches(c, cases.back().c, r.source);
    out.sources.push_back(r.source);
  }
  const double n_runs = static_cast<double>(runs.size());
  const DemRecord& first = runs[0];

  // ---- the DEM bed and its series (means over the runs) ----
  out.t = first.t;
  out.yR.assign(first.t.size(), 0.0);
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const auto& r = runs[k];
    out.height += r.height / n_runs;
    out.phi += r.phi / n_runs;
    out.rho_B += r.rho_B / n_runs;
    for (std::size_t i = 0; i < r.t.size(); ++i) out.yR[i] += r.yR[i] / n_runs;
  }
  out.overburden = cases[0].c.overburden();
  // ---- relaxation and the plateau window ----
  out.relaxation = fit_relaxation(out.t, out.yR);
  out.relaxation_times_run = out.t.back() / out.relaxation.tau;
  if (options.window) {
    out.window_detected = false;
    std::tie(out.window_start, out.window_end) = *options.window;
  } else {
    out.window_start = 4.0 * out.relaxation.tau;
    out.window_end = out.t.back();
    if (!out.relaxation.converged) {
      throw config::InputError(
          first.source, "--dem",
          fmt::format("the relaxation yR(t) = a + (b - a) exp(-t/tau) does not fit this run (the "
                      "fit did not converge; last tau {:.3g} s), so no plateau is detected; give "
                      "--window T0:T1",
                      out.relaxation.tau));
    }
    if (!(out.window_start < out.window_end)) {
      throw config::InputError(
          first.source, "--dem",
          fmt::format("yR(t) does not reach a plateau: its fitted relaxation time is {:.3g} s, so "
                      "the plateau would start at 4 tau = {:.3g} s, and the run ends at {:.3g} s; "
                      "run it longer or give --window T0:T1",
                      out.relaxation.tau, out.window_start, out.t.back()));
    }
    if (options.settled_window) settle_window(out);
  }
  const double profile_interval =
      first.rows() >= 2 ? first.profile_t[1] - first.profile_t[0] : first.profile_t.front();
  std::vector<std::size_t> rows;  // output windows entirely inside the plateau window
  for (std::size_t k = 0; k < first.rows(); ++k) {
    const double end = first.profile_t[k];
    if (end - profile_interval >= out.window_start - 1e-9 && end <= out.window_end + 1e-9 &&
        whole_window(first, k, profile_interval))
      rows.push_back(k);
  }
  std::size_t samples = 0;
  for (const double t : out.t) samples += (t >= out.window_start && t <= out.window_end);
  if (samples < 2 || rows.empty()) {
    throw config::InputError(
        "--window", fmt::format("{}:{}", out.window_start, out.window_end),
        fmt::format("holds {} samples of yR and {} whole profile windows ({:.3g} s each) of the "
                    "DEM run (sheared time 0 to {:.3g} s): need at least 2 and 1",
                    samples, rows.size(), profile_interval, out.t.back()));
  }

  // ---- diffusion, over each run's fit window, the given one, or the plateau ----
  auto diffusion_window = [&](std::size_t k) {
    if (options.diffusion_on_plateau) return std::pair{out.window_start, out.window_end};
    return options.diffusion_window.value_or(std::pair{cases[k].d.fit_start, cases[k].d.fit_end});
  };
  const bool given = options.diffusion_on_plateau || options.diffusion_window.has_value();
  std::vector<Estimate> diffusion;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const auto [t0, t1] = diffusion_window(k);
    diffusion.push_back(diffusion_of(runs[k], t0, t1, given));
  }
  out.D_z = combine(diffusion);
  std::tie(out.diffusion_start, out.diffusion_end) = diffusion_window(0);
  const double gdot = c.flow.shear_rate, d_bar = c.mixture.d_bar();
  const double per_C_D = gdot * d_bar * d_bar;  // m^2/s of D per unit C_D
  out.C_D = {out.D_z.value / per_C_D, out.D_z.error / per_C_D};
  out.D_z_predicted = physics::diffusion_coefficient(c.model.C_D, gdot, d_bar);
  std::vector<Estimate> gradient;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    if (!runs[k].has_msd_y) break;
    const auto [t0, t1] = diffusion_window(k);
    const dem::GradientDiffusivity g = dem::fit_gradient_diffusivity(runs[k].msd_y, t0, t1);
    if (g.windows < 2) break;  // no error from one window
    gradient.push_back({g.value, g.error});
    out.D_y_windows += g.windows;
  }
  std::vector<std::vector<Estimate>> bands(dem::GradientWindows::kBands);
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const auto [t0, t1] = diffusion_window(k);
    const dem::GradientProfile g = dem::fit_gradient_profile(runs[k].msd_y, t0, t1);
    if (g.bands.front().windows < 2) break;
    if (k == 0) out.D_y_band_y = g.y;
    for (std::size_t b = 0; b < bands.size(); ++b)
      bands[b].push_back({g.bands[b].value, g.bands[b].error});
  }
  if (bands.front().size() == runs.size()) {
    for (const auto& b : bands) out.D_y_band.push_back(combine(b));
  } else {
    out.D_y_band_y.clear();
  }
  out.has_D_y = gradient.size() == runs.size();
  if (out.has_D_y) {
    out.D_y = combine(gradient);
    out.C_D_y = {out.D_y.value / per_C_D, out.D_y.error / per_C_D};
  } else {
    out.D_y_windows = 0;
  }

  // ---- DEM plateau values, per run then combined ----
  std::vector<Estimate> plateau;
  const std::size_t bins = first.bins();
  out.profile_y = first.profile_y;
  out.bin_width = first.bin_width;
  out.inside.assign(bins, 0);
  for (std::size_t b = 0; b < bins; ++b)
    out.inside[b] = first.profile_y[b] + 0.5 * first.bin_width <= out.height + 1e-12;
  // a bin's mean over the plateau's output windows (no error from a single window)
  auto plateau_estimate = [](std::span<const double> values) {
    return values.size() >= 2 ? block_average(values) : Estimate{values[0], kNaN};
  };
  std::vector<std::vector<Estimate>> bin_estimates(bins), ux_estimates(bins);
  const bool ux = std::all_of(whole_runs.begin(), whole_runs.end(),
                              [](const DemRecord& r) { return !r.ux.empty(); });
  // Each run's plateau: from the window's start to its end, or, for a detected window of runs
  // of different lengths, to the run's own end (the plateau goes on where the common part
  // stops; the mean series above only fixed where it starts).
  const bool own_ends = out.pooled_until > 0.0 && out.window_detected;
  std::vector<std::vector<std::size_t>> run_rows;  // per run, its output windows in its plateau
  std::vector<Estimate> heights;
  for (const auto& r : whole_runs) {
    const double end = own_ends ? r.t.back() : out.window_end;
    out.window_ends.push_back(end);
    auto in_plateau = [&](double t) { return t >= out.window_start && t <= end; };
    std::vector<double> h, window;
    for (std::size_t i = 0; i < r.t.size(); ++i)
      if (in_plateau(r.t[i])) h.push_back(r.wall_y[i]), window.push_back(r.yR[i]);
    heights.push_back(block_average(h));
    plateau.push_back(block_average(window));
    run_rows.emplace_back();
    for (std::size_t k = 0; k < r.rows(); ++k)
      if (r.profile_t[k] - profile_interval >= out.window_start - 1e-9 &&
          r.profile_t[k] <= end + 1e-9 && whole_window(r, k, profile_interval))
        run_rows.back().push_back(k);
    for (std::size_t b = 0; b < bins; ++b) {
      std::vector<double> values;
      values.reserve(run_rows.back().size());
      for (const std::size_t k : run_rows.back()) values.push_back(r.c_at(k, b));
      bin_estimates[b].push_back(plateau_estimate(values));
      if (!ux) continue;
      values.clear();
      for (const std::size_t k : run_rows.back()) values.push_back(r.ux[k * bins + b]);
      ux_estimates[b].push_back(plateau_estimate(values));
    }
  }
  out.plateau_height = combine(heights);
  out.yR_f = combine(plateau);
  // The interior: bins at least one largest nominal diameter from either wall.
  const auto& m = c.mixture;
  const double margin = m.kind == config::MixtureKind::Size ? m.d_L : m.d;
  // (the slab the index is normalised over is the one the bins cover, so that a uniform c
  // reads 0)
  out.interior.assign(bins, 0);
  std::size_t interior_bins = 0;
  out.interior_lo = out.height, out.interior_hi = 0.0;
  for (std::size_t b = 0; b < bins; ++b) {
    const double lo = first.profile_y[b] - 0.5 * first.bin_width, hi = lo + first.bin_width;
    out.interior[b] = out.inside[b] && lo >= margin - 1e-12 && hi <= out.height - margin + 1e-12;
    if (!out.interior[b]) continue;
    ++interior_bins;
    out.interior_lo = std::min(out.interior_lo, lo);
    out.interior_hi = std::max(out.interior_hi, hi);
  }
  out.yR_f_interior = {kNaN, kNaN};
  if (interior_bins >= 2) {
    std::vector<Estimate> per_run;
    per_run.reserve(whole_runs.size());
    for (std::size_t q = 0; q < whole_runs.size(); ++q) {
      const DemRecord& r = whole_runs[q];
      std::vector<double> values;
      values.reserve(run_rows[q].size());
      for (const std::size_t k : run_rows[q])
        values.push_back(interior_index(out, [&](std::size_t b) { return r.c_at(k, b); }));
      per_run.push_back(plateau_estimate(values));
    }
    out.yR_f_interior = combine(per_run);
  }
  out.profile_c.resize(bins);
  out.profile_c_error.resize(bins);
  out.initial_c.assign(bins, 0.0);
  for (std::size_t b = 0; b < bins; ++b) {
    const Estimate e = combine(bin_estimates[b]);
    out.profile_c[b] = e.value;
    out.profile_c_error[b] = e.error;
    for (const auto& r : runs) out.initial_c[b] += r.c_at(0, b) / n_runs;
  }
  if (ux) {
    for (std::size_t b = 0; b < bins; ++b) {
      const Estimate e = combine(ux_estimates[b]);
      out.profile_ux.push_back(e.value);
      out.profile_ux_error.push_back(e.error);
    }
  }

  return out;
}

double relaxation_correlation_factor(const Comparison& dem) {
  const auto& t = dem.t;
  const auto& rel = dem.relaxation;
  std::vector<double> res(t.size());
  double ss = 0.0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    res[k] = dem.yR[k] -
             (rel.plateau + (rel.start - rel.plateau) * std::exp(-(t[k] - t.front()) / rel.tau));
    ss += res[k] * res[k];
  }
  const double n = static_cast<double>(t.size());
  const double naive = std::sqrt(ss / (n - 1.0) / n);
  const double blocked = block_average(res).error;
  return naive > 0.0 ? std::max(1.0, blocked / naive) : 1.0;
}

BedSetup continuum_on_bed(const config::Case& c, const Comparison& out) {
  const std::size_t bins = out.profile_y.size();
  config::Case bed = c;
  bed.flow.height = out.height;
  bed.mixture.phi = out.phi;
  bed.flow.overburden = out.overburden;
  bed.flow.overburden_lithostatic.reset();
  bed.run.t_end = out.t.back();
  bed.run.output_interval = out.t.size() >= 2 ? out.t[1] - out.t[0] : out.t.back();
  const numerics::Grid1D grid = numerics::grid_of(bed);
  // Initial cells: linear in y between the centres of the bins inside the bed, constant
  // beyond the outermost ones, then rescaled to the run's mean concentration.
  std::vector<double> yb, cb;
  for (std::size_t b = 0; b < bins; ++b)
    if (out.inside[b] && std::isfinite(out.initial_c[b]))
      yb.push_back(out.profile_y[b]), cb.push_back(out.initial_c[b]);
  if (yb.size() < 2) {
    throw config::InputError(out.sources.front(), "--dem",
                             "fewer than two profile bins lie inside the bed: no initial profile");
  }
  std::vector<double> initial(grid.cells);
  for (std::size_t i = 0; i < grid.cells; ++i)
    initial[i] = piecewise_linear(yb, cb, grid.center(i));
  double mean = 0.0;
  for (const double v : initial) mean += v / static_cast<double>(grid.cells);
  for (double& v : initial) v = std::clamp(v * bed.initial.c0 / mean, 0.0, 1.0);
  return {std::move(bed), std::move(initial)};
}

double continuum_interior_index(const Comparison& dem, const numerics::Grid1D& g,
                                std::span<const double> c) {
  return interior_index(dem, [&](std::size_t b) {
    const double lo = dem.profile_y[b] - 0.5 * dem.bin_width;
    return cell_average(g, c, lo, lo + dem.bin_width);
  });
}

std::vector<double> continuum_yR_at(std::span<const double> times, std::span<const double> yR,
                                    std::span<const double> t) {
  std::vector<double> out(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) out[i] = piecewise_linear(times, yR, t[i]);
  return out;
}

Comparison compare_runs(const config::Case& c, std::span<const DemRecord> runs,
                        const CompareOptions& options) {
  Comparison out = measure_runs(c, runs, options);
  const auto [bed, initial] = continuum_on_bed(c, out);
  const std::size_t bins = out.profile_y.size();
  const double bin_width = runs[0].bin_width;
  const double C_Ds[2] = {c.model.C_D, out.C_D.value};
  for (int k = 0; k < 2; ++k) {
    ContinuumCurve& curve = out.continuum[static_cast<std::size_t>(k)];
    config::Case run = bed;
    run.model.C_D = C_Ds[k];
    curve.C_D = C_Ds[k];
    const auto transient = numerics::run_transient_case(run, initial);
    if (transient.failure) throw std::runtime_error("continuum transient: " + *transient.failure);
    curve.yR = continuum_yR_at(transient.times, transient.yR, out.t);
    const auto steady = numerics::solve_steady_case(run);
    curve.yR_f = steady.yR;
    curve.c_steady.resize(bins);
    double ss = 0.0, worst = 0.0;
    std::size_t compared = 0;
    for (std::size_t b = 0; b < bins; ++b) {
      const double lo = out.profile_y[b] - 0.5 * bin_width, hi = lo + bin_width;
      curve.c_steady[b] = cell_average(steady.grid, steady.c, lo, std::min(hi, out.height));
      if (!out.inside[b]) continue;
      const double diff = curve.c_steady[b] - out.profile_c[b];
      ss += diff * diff;
      worst = std::max(worst, std::fabs(diff));
      ++compared;
    }
    curve.profile_rms = std::sqrt(ss / static_cast<double>(compared));
    curve.profile_max = worst;
    curve.yR_f_relative_error = (curve.yR_f - out.yR_f.value) / out.yR_f.value;
    curve.yR_f_significant = std::fabs(curve.yR_f - out.yR_f.value) > 2.0 * out.yR_f.error;
    curve.yR_f_interior = continuum_interior_index(out, steady.grid, steady.c);
    curve.yR_f_interior_relative_error =
        (curve.yR_f_interior - out.yR_f_interior.value) / out.yR_f_interior.value;
    curve.yR_f_interior_significant =
        std::fabs(curve.yR_f_interior - out.yR_f_interior.value) > 2.0 * out.yR_f_interior.error;
    double st = 0.0;
    for (std::size_t i = 0; i < out.t.size(); ++i) st += std::pow(curve.yR[i] - out.yR[i], 2);
    curve.yR_t_rms = std::sqrt(st / static_cast<double>(out.t.size()));
    curve.relaxation = fit_relaxation(out.t, curve.yR);
    curve.tau_ratio = out.relaxation.tau / curve.relaxation.tau;
  }
  return out;
}

}  // namespace segmix::compare
