// segmix compare: the continuum model held against DEM runs of the same case
// (compare/comparison.hpp has the equations and the statistics).
//
//   segmix compare CASE.toml --dem RUN.h5 [RUN2.h5 ...] [--window T0:T1|settled]
//                  [--diffusion-window T0:T1|plateau] [--json] [-o OUT.h5]
//                  [--plot FILE.png]
//   segmix compare CASE.toml --dem DUMP... [--dem DUMP...] ...
//   segmix compare CASE.toml --dem RUN.h5 --versus DUMP... ...   (DEM against DEM,
//                  compare/dem_versus.hpp: each figure of the --versus runs beside the --dem
//                  runs', over the --dem runs' plateau and diffusion windows)
//
// Several runs are seeds of one case: their scatter is the DEM's uncertainty; runs of different
// lengths are pooled: the mean series over the time all of them hold, each run's plateau to
// its own end. Each --dem
// names segmix DEM HDF5 files (each a run) or the dump files of one LAMMPS/LIGGGHTS run (files
// or quoted glob patterns, frames measured by compare/source_record.hpp); the reader is chosen
// by the file's content.

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>

#include "segmix/cli/common.hpp"
#include "segmix/compare/comparison.hpp"
#include "segmix/compare/dem_versus.hpp"
#include "segmix/compare/source_record.hpp"
#include "segmix/dem/measurements.hpp"
#include "segmix/io/atomic_output.hpp"
#include "segmix/io/hdf5_writer.hpp"
#include "segmix/io/interrupt.hpp"
#include "segmix/io/json_summary.hpp"
#include "segmix/io/schema.hpp"

namespace segmix::cli {

namespace {

struct CompareCliOptions {
  CommonOptions common;
  std::vector<std::vector<std::string>> dem;     // one group per --dem
  std::vector<std::vector<std::string>> versus;  // one group per --versus
  std::optional<std::string> window, diffusion_window;
  std::optional<std::filesystem::path> plot;
};

// The two continuum curves: the case's C_D, then the DEM's measured C_D.
const char* kCurveNames[2] = {"case_C_D", "measured_C_D"};

// A profile over the DEM's bins (rows of n_y values) as written: the bins outside the bed,
// where the DEM's c is not defined (no particle volume), hold dem::kEmptyBin, as in a DEM
// run's own /profiles (docs/output.md); a value that is not finite inside the bed is a failure.
std::vector<double> bed_profile(std::vector<double> v, const std::vector<std::uint8_t>& inside,
                                const char* name) {
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (std::isfinite(v[k])) continue;
    if (inside[k % inside.size()] != 0)
      throw std::runtime_error(
          fmt::format("{} is not finite inside the bed (bin {})", name, k % inside.size()));
    v[k] = dem::kEmptyBin;
  }
  return v;
}

void write_h5(const std::filesystem::path& path, const config::Case& c,
              const compare::Comparison& r) {
  io::AtomicOutput out(path);
  {
    io::H5Writer h5(out.temporary_path());
    io::write_field(h5, "/grid/y", r.profile_y);
    io::write_field(h5, "/series/t", r.t);
    io::write_field(h5, "/series/yR", r.yR);
    const std::vector<double> inside(r.inside.begin(), r.inside.end());
    io::write_field(h5, "/compare/inside_bed", inside);
    const char* profiles[4] = {"/compare/dem_c", "/compare/dem_c_error", "/compare/dem_c_initial",
                               "/compare/continuum_c_steady"};
    io::write_field(h5, profiles[0], bed_profile(r.profile_c, r.inside, profiles[0]));
    io::write_field(h5, profiles[1], bed_profile(r.profile_c_error, r.inside, profiles[1]));
    io::write_field(h5, profiles[2], bed_profile(r.initial_c, r.inside, profiles[2]));
    std::vector<double> yR, c_steady;
    std::array<std::vector<double>, 8> per_curve;
    for (const auto& curve : r.continuum) {
      yR.insert(yR.end(), curve.yR.begin(), curve.yR.end());
      c_steady.insert(c_steady.end(), curve.c_steady.begin(), curve.c_steady.end());
      const double values[8] = {
          curve.C_D,         curve.yR_f,        curve.relaxation.tau, curve.yR_f_relative_error,
          curve.profile_rms, curve.profile_max, curve.yR_t_rms,       curve.yR_f_interior};
      for (std::size_t k = 0; k < 8; ++k) per_curve[k].push_back(values[k]);
    }
    const hsize_t curves = r.continuum.size();
    io::write_field(h5, "/compare/continuum_yR", yR, {curves, r.t.size()});
    io::write_field(h5, profiles[3], bed_profile(std::move(c_steady), r.inside, profiles[3]),
                    {curves, r.profile_y.size()});
    for (const char* name : profiles) {
      h5.attribute(name, "fill_value", dem::kEmptyBin);
      h5.attribute(name, "fill_where", "no grain in the bin (only where /compare/inside_bed == 0)");
    }
    const char* names[8] = {"/compare/continuum_C_D", "/compare/continuum_yR_final",
                            "/compare/continuum_tau", "/compare/yR_final_relative_error",
                            "/compare/profile_rms",   "/compare/profile_max",
                            "/compare/yR_t_rms",      "/compare/continuum_yR_final_interior"};
    // (the interior index is NaN with fewer than two interior bins: written only when known)
    for (std::size_t k = 0; k < 8; ++k)
      if (k < 7 || std::isfinite(r.yR_f_interior.value))
        io::write_field(h5, names[k], per_curve[k]);
    io::write_provenance(h5, "compare", c.resolved_toml);
    std::string sources;
    for (const auto& s : r.sources) sources += (sources.empty() ? "" : "\n") + s;
    h5.attribute("/", "dem_runs", sources);
    io::Numbers numbers{{"yR_final", r.yR_f.value},   {"yR_final_error", r.yR_f.error},
                        {"tau", r.relaxation.tau},    {"window_start", r.window_start},
                        {"window_end", r.window_end}, {"C_D", r.C_D.value},
                        {"C_D_error", r.C_D.error},   {"D_z", r.D_z.value},
                        {"D_z_error", r.D_z.error},   {"D_z_predicted", r.D_z_predicted},
                        {"height", r.height},         {"phi", r.phi},
                        {"rho_B", r.rho_B},           {"overburden", r.overburden}};
    if (std::isfinite(r.yR_f_interior.value))
      numbers.insert(numbers.end(), {{"yR_final_interior", r.yR_f_interior.value},
                                     {"yR_final_interior_error", r.yR_f_interior.error},
                                     {"interior_low", r.interior_lo},
                                     {"interior_high", r.interior_hi}});
    if (r.has_D_y)
      numbers.insert(numbers.end(), {{"D_y", r.D_y.value},
                                     {"D_y_error", r.D_y.error},
                                     {"C_D_y", r.C_D_y.value},
                                     {"C_D_y_error", r.C_D_y.error}});
    io::write_scalars(h5, numbers);
    h5.close();
  }
  out.publish();
}

nlohmann::json to_json(const compare::DemVersus& v, const compare::Comparison& b) {
  nlohmann::json j;
  j["runs"] = b.sources;
  for (const auto& f : v.figures)
    j["figures"][f.name] = {{"dem", f.a.value},       {"dem_error", f.a.error},
                            {"versus", f.b.value},    {"versus_error", f.b.error},
                            {"relative", f.relative}, {"z", f.z},
                            {"agree", f.agree},       {"unit", f.unit}};
  j["u_x"] = {{"y", v.y},
              {"dem", v.ux_a},
              {"dem_error", v.ux_a_error},
              {"versus", v.ux_b},
              {"versus_error", v.ux_b_error},
              {"max_z", v.ux_max_z},
              {"chi2_per_bin", v.ux_chi2_per_bin},
              {"agree", v.ux_agree}};
  return j;
}

void print_versus(const compare::DemVersus& v, const compare::Comparison& b) {
  fmt::print("segmix compare --versus: {} against the --dem runs, over their windows\n",
             b.sources.size() == 1 ? b.sources.front() : fmt::format("{} runs", b.sources.size()));
  fmt::print("  {:<6} {:>24} {:>24} {:>9} {:>7}  {}\n", "figure", "--dem", "--versus", "relative",
             "z", "agree (z <= 2)");
  for (const auto& f : v.figures)
    fmt::print("  {:<6} {:>24} {:>24} {:>+8.2f}% {:>7.2f}  {}\n", f.name,
               fmt::format("{:.5g} +- {:.2g}", f.a.value, f.a.error),
               fmt::format("{:.5g} +- {:.2g}", f.b.value, f.b.error), 100.0 * f.relative, f.z,
               f.agree ? "yes" : "NO");
  if (v.y.empty())
    fmt::print("  u_x(y) not compared (a side holds no u_x profiles)\n");
  else
    fmt::print("  u_x(y) over {} bins inside both beds: max z {:.2f}, chi^2/n {:.2f}: {}\n",
               v.y.size(), v.ux_max_z, v.ux_chi2_per_bin,
               v.ux_agree ? "agree (chi^2/n <= 2)" : "DIFFER (chi^2/n > 2)");
}

nlohmann::json to_json(const config::Case& c, const compare::Comparison& r) {
  nlohmann::json j;
  j["command"] = "compare";
  j["case"] = c.source;
  j["dem_runs"] = r.sources;
  if (r.pooled_until > 0.0) {
    j["pooled_until"] = r.pooled_until;
    j["window_ends"] = r.window_ends;
  }
  j["dem"] = {{"height", r.height},
              {"phi", r.phi},
              {"rho_B", r.rho_B},
              {"overburden", r.overburden},
              {"D_z", r.D_z.value},
              {"D_z_error", r.D_z.error},
              {"C_D", r.C_D.value},
              {"C_D_error", r.C_D.error},
              {"yR_final", r.yR_f.value},
              {"yR_final_error", r.yR_f.error},
              {"tau", r.relaxation.tau},
              {"relaxation_times_run", r.relaxation_times_run},
              {"window", {r.window_start, r.window_end}},
              {"window_detected", r.window_detected},
              {"window_moves", r.window_moves},
              {"window_settled", r.window_settled},
              {"window_drift", r.window_drift},
              {"window_drift_error", r.window_drift_error},
              {"diffusion_window", {r.diffusion_start, r.diffusion_end}}};
  // (a rise within one sample leaves the fit no handle on tau: its error is then undefined)
  if (std::isfinite(r.relaxation.tau_error)) j["dem"]["tau_error"] = r.relaxation.tau_error;
  if (std::isfinite(r.yR_f_interior.value)) {
    j["dem"]["yR_final_interior"] = r.yR_f_interior.value;
    j["dem"]["yR_final_interior_error"] = r.yR_f_interior.error;
    j["dem"]["interior"] = {r.interior_lo, r.interior_hi};
  }
  if (r.has_D_y) {
    j["dem"]["D_y"] = r.D_y.value;
    j["dem"]["D_y_error"] = r.D_y.error;
    j["dem"]["C_D_y"] = r.C_D_y.value;
    j["dem"]["C_D_y_error"] = r.C_D_y.error;
    j["dem"]["D_y_windows"] = r.D_y_windows;
    j["D_y_relative_error"] = (r.D_z_predicted - r.D_y.value) / r.D_y.value;
  }
  if (!r.D_y_band.empty()) {
    std::vector<double> value, error;
    for (const auto& e : r.D_y_band) value.push_back(e.value), error.push_back(e.error);
    j["dem"]["D_y_profile"] = {{"y", r.D_y_band_y}, {"D_y", value}, {"D_y_error", error}};
  }
  j["D_z_predicted"] = r.D_z_predicted;
  j["D_z_relative_error"] = (r.D_z_predicted - r.D_z.value) / r.D_z.value;
  for (int k = 0; k < 2; ++k) {
    const auto& curve = r.continuum[static_cast<std::size_t>(k)];
    j[std::string("continuum_") + kCurveNames[k]] = {
        {"C_D", curve.C_D},
        {"yR_final", curve.yR_f},
        {"yR_final_relative_error", curve.yR_f_relative_error},
        {"yR_final_significant", curve.yR_f_significant},
        {"profile_rms", curve.profile_rms},
        {"profile_max", curve.profile_max},
        {"yR_t_rms", curve.yR_t_rms},
        {"tau", curve.relaxation.tau},
        // false: the exponential did not fit the continuum's yR(t) (a bed that barely moves
        // over the run), and tau and its ratio are the fit's last iterate, not a relaxation time
        {"tau_converged", curve.relaxation.converged},
        {"tau_ratio_dem_over_continuum", curve.tau_ratio}};
    if (std::isfinite(r.yR_f_interior.value)) {
      auto& jc = j[std::string("continuum_") + kCurveNames[k]];
      jc["yR_final_interior"] = curve.yR_f_interior;
      jc["yR_final_interior_relative_error"] = curve.yR_f_interior_relative_error;
      jc["yR_final_interior_significant"] = curve.yR_f_interior_significant;
    }
  }
  return j;
}

void print_summary(const config::Case& c, const compare::Comparison& r) {
  fmt::print("segmix compare: {} against {} DEM run{}\n", c.source, r.sources.size(),
             r.sources.size() > 1 ? "s" : "");
  if (r.pooled_until > 0.0) {
    const auto [lo, hi] = std::minmax_element(r.window_ends.begin(), r.window_ends.end());
    // The plateaus' ends as a range, or one time when they all end together (a given window).
    const std::string ends =
        *lo == *hi ? fmt::format("{:.4g} s", *lo) : fmt::format("{:.4g} to {:.4g} s", *lo, *hi);
    fmt::print(
        "  runs of different lengths: yR(t), the relaxation and D_z over 0 to {:.4g} s, "
        "the time every run holds; each run's plateau to {} ({})\n",
        r.pooled_until, r.window_detected ? "its own end" : "the window's end", ends);
  }
  fmt::print(
      "  DEM bed            h = {:.5g} m, phi = {:.4f}, rho_B = {:.5g} kg/m^3, P = {:.5g} Pa\n",
      r.height, r.phi, r.rho_B, r.overburden);
  fmt::print(
      "  D_z                {:.4g} +- {:.2g} m^2/s (C_D = {:.4f} +- {:.4f}); case predicts "
      "{:.4g} ({:+.1f} %)\n",
      r.D_z.value, r.D_z.error, r.C_D.value, r.C_D.error, r.D_z_predicted,
      100.0 * (r.D_z_predicted - r.D_z.value) / r.D_z.value);
  if (r.has_D_y)
    fmt::print(
        "  D_y                {:.4g} +- {:.2g} m^2/s (C_D_y = {:.4f} +- {:.4f}, {} windows); case "
        "predicts {:.4g} ({:+.1f} %)\n",
        r.D_y.value, r.D_y.error, r.C_D_y.value, r.C_D_y.error, r.D_y_windows, r.D_z_predicted,
        100.0 * (r.D_z_predicted - r.D_y.value) / r.D_y.value);
  else
    fmt::print(
        "  D_y                not measured (runs without MSD_y windows in the fit window)\n");
  if (!r.D_y_band.empty()) {
    fmt::print(
        "  D_y through the bed (eighths by origin, bottom first; C_D_y = D_y/(gdot d_bar^2)):\n");
    const double scale = c.flow.shear_rate * c.mixture.d_bar() * c.mixture.d_bar();
    for (std::size_t b = 0; b < r.D_y_band.size(); ++b)
      fmt::print("    y = {:6.2f} mm   D_y {:.4g} +- {:.2g} m^2/s   C_D_y {:.4f}\n",
                 1e3 * r.D_y_band_y[b], r.D_y_band[b].value, r.D_y_band[b].error,
                 r.D_y_band[b].value / scale);
  }
  if (std::isfinite(r.relaxation.tau_error))
    fmt::print("  relaxation         tau = {:.4g} +- {:.2g} s; the run covers {:.1f} tau\n",
               r.relaxation.tau, r.relaxation.tau_error, r.relaxation_times_run);
  else
    fmt::print(
        "  relaxation         tau = {:.4g} s (its error undefined: the fit does not "
        "constrain it); the run covers {:.1f} tau\n",
        r.relaxation.tau, r.relaxation_times_run);
  // A rise within one sample leaves "4 tau" no meaning as the plateau's start, and the
  // settled window then follows the level's wander (docs/validation.md section 1).
  if (r.window_detected && r.t.size() >= 2 && r.relaxation.tau < r.t[1] - r.t[0])
    fmt::print(
        "  (yR rises within one sample: tau is shorter than the series' {:.3g} s spacing, so 4 "
        "tau does not mark where the plateau starts; give --window T0:T1, e.g. the run's "
        "second half)\n",
        r.t[1] - r.t[0]);
  std::string how = !r.window_detected ? "given" : "from 4 tau";
  if (r.window_moves > 0)
    how = fmt::format("settled: from 4 tau, moved on {} time{} while yR drifted", r.window_moves,
                      r.window_moves > 1 ? "s" : "");
  if (!r.window_settled)
    how += fmt::format(
        "; NOT settled: yR drifts by {:+.4f} +- {:.4f} over it, more than twice its error, "
        "and a later start would leave less than 4 tau or a quarter of the window it "
        "started from",
        r.window_drift, r.window_drift_error);
  if (r.pooled_until > 0.0 && r.window_detected)
    fmt::print("  plateau window     {:.4g} s to each run's end ({})\n", r.window_start, how);
  else
    fmt::print("  plateau window     {:.4g} to {:.4g} s ({})\n", r.window_start, r.window_end, how);
  fmt::print("  yR_f DEM           {:.4f} +- {:.4f}\n", r.yR_f.value, r.yR_f.error);
  if (std::isfinite(r.yR_f_interior.value))
    fmt::print(
        "  yR_f interior DEM  {:.4f} +- {:.4f} (bins in {:.4g} to {:.4g} mm: a largest "
        "diameter from the walls)\n",
        r.yR_f_interior.value, r.yR_f_interior.error, 1e3 * r.interior_lo, 1e3 * r.interior_hi);
  else
    fmt::print(
        "  yR_f interior      not measured (fewer than two bins a largest diameter from "
        "both walls)\n");
  for (int k = 0; k < 2; ++k) {
    const auto& curve = r.continuum[static_cast<std::size_t>(k)];
    fmt::print("  continuum, C_D = {:.4f} ({})\n", curve.C_D, k == 0 ? "case" : "measured");
    fmt::print("    yR_f             {:.4f} ({:+.1f} % of the DEM's; {})\n", curve.yR_f,
               100.0 * curve.yR_f_relative_error,
               curve.yR_f_significant ? "larger than 2 sigma of the DEM" : "within 2 sigma");
    if (std::isfinite(r.yR_f_interior.value))
      fmt::print(
          "    yR_f interior    {:.4f} ({:+.1f} % of the DEM's; {})\n", curve.yR_f_interior,
          100.0 * curve.yR_f_interior_relative_error,
          curve.yR_f_interior_significant ? "larger than 2 sigma of the DEM" : "within 2 sigma");
    fmt::print("    profile          RMS {:.4f}, max {:.4f} (c, over the bins inside the bed)\n",
               curve.profile_rms, curve.profile_max);
    if (curve.relaxation.converged)
      fmt::print(
          "    yR(t)            RMS difference {:.4f}; tau = {:.4g} s, tau_DEM/tau = {:.3f}\n",
          curve.yR_t_rms, curve.relaxation.tau, curve.tau_ratio);
    else
      fmt::print(
          "    yR(t)            RMS difference {:.4f}; no relaxation time: the exponential "
          "does not fit the continuum's yR(t)\n",
          curve.yR_t_rms);
  }
}

// The plot is drawn by a Python script (matplotlib, h5py) from the comparison's HDF5 file.
std::filesystem::path plot_script() {
  for (const std::filesystem::path dir : {SEGMIX_SCRIPT_DIR, SEGMIX_INSTALLED_SCRIPT_DIR}) {
    auto p = dir / "plot_compare.py";
    if (std::filesystem::is_regular_file(p)) return p;
  }
  throw std::runtime_error("plot_compare.py not found (looked in " SEGMIX_SCRIPT_DIR
                           " and " SEGMIX_INSTALLED_SCRIPT_DIR ")");
}

int run_compare(const CompareCliOptions& o) {
  const config::Case c = load_case(o.common);
  // Every output checked and locked before the DEM files are read (io/output_guard.hpp).
  io::OutputGuard guard;
  declare_inputs(guard, o.common.case_path, c);
  for (const auto& group : o.dem)
    for (const auto& p : compare::dem_run_inputs(group)) guard.input(p, "a --dem run");
  for (const auto& group : o.versus)
    for (const auto& p : compare::dem_run_inputs(group)) guard.input(p, "a --versus run");
  if (o.common.h5_output) guard.data_output(*o.common.h5_output, "-o");
  const auto plot_h5 =
      o.plot ? std::optional(std::filesystem::path(o.plot->string() + ".tmp.h5")) : std::nullopt;
  if (o.plot) {
    guard.output(*o.plot, "--plot");
    if (!o.common.h5_output)
      guard.output(*plot_h5, "--plot", "the temporary HDF5 file of --plot", false);
  }
  guard.check_and_lock(is_first_rank());
  // One computation without a safe point inside: a signal waits for it, the outputs are
  // written, and the exit status says the run was asked to stop (docs/output-safety.md).
  const io::StopSignals stop;
  compare::CompareOptions options;
  if (o.window && *o.window == "detected")
    options.settled_window = false;
  else if (o.window && *o.window != "settled")
    options.window = parse_window(*o.window, "--window");
  if (o.diffusion_window) set_diffusion_window(options, *o.diffusion_window);
  std::vector<compare::DemRecord> runs;
  for (const auto& group : o.dem)
    for (auto& r : compare::read_dem_runs(group, c.resolved_toml, c.source))
      runs.push_back(std::move(r));
  compare::Comparison r;
  try {
    r = compare::compare_runs(c, runs, options);
  } catch (const config::InputError&) {
    throw;
  } catch (const std::runtime_error& e) {
    throw NumericalFailure(e.what());
  }
  // A plateau of one profile window has no error for its bins or its interior index (they
  // would be NaN): refused, as a D_z window too short for its error is.
  for (std::size_t b = 0; b < r.profile_c_error.size(); ++b)
    if (r.inside[b] != 0 && !std::isfinite(r.profile_c_error[b]))
      throw config::InputError(
          "--window", fmt::format("{:g}:{:g}", r.window_start, r.window_end),
          "holds one whole profile window of the DEM run, and the plateau profile's error needs "
          "two: widen the window or run longer");
  // the --versus side over the --dem side's plateau and diffusion windows
  std::optional<compare::Comparison> other;
  std::optional<compare::DemVersus> versus;
  if (!o.versus.empty()) {
    std::vector<compare::DemRecord> b;
    for (const auto& group : o.versus)
      for (auto& run : compare::read_dem_runs(group, c.resolved_toml, c.source))
        b.push_back(std::move(run));
    compare::CompareOptions same;
    same.window = std::pair{r.window_start, r.window_end};
    same.diffusion_window = std::pair{r.diffusion_start, r.diffusion_end};
    other = compare::measure_runs(c, b, same);
    versus = compare::compare_dem_sides(r, *other);
  }
  if (o.common.h5_output) write_h5(*o.common.h5_output, c, r);
  if (o.plot) {
    // Draw from the -o file, or from a temporary one beside the plot.
    const auto h5 = o.common.h5_output ? *o.common.h5_output : *plot_h5;
    if (!o.common.h5_output) write_h5(h5, c, r);
    const std::string cmd = fmt::format("/usr/bin/python3 '{}' '{}' '{}'", plot_script().string(),
                                        h5.string(), o.plot->string());
    const int status = std::system(cmd.c_str());
    if (!o.common.h5_output) std::filesystem::remove(h5);
    if (status != 0) throw std::runtime_error(fmt::format("the plot script failed: {}", cmd));
  }
  if (o.common.json) {
    auto j = to_json(c, r);
    if (versus) j["versus"] = to_json(*versus, *other);
    print_json(j);
  } else {
    print_summary(c, r);
    if (versus) print_versus(*versus, *other);
  }
  const int sig = io::StopSignals::requested();
  return sig ? io::StopSignals::exit_status(sig) : 0;
}

}  // namespace

void register_compare(CLI::App& app, int& exit_status) {
  auto opts = std::make_shared<CompareCliOptions>();
  auto* sub = app.add_subcommand(
      "compare",
      "Continuum model against DEM runs of the same case: yR_f, profiles, yR(t), D_z, each "
      "DEM figure with its uncertainty");
  add_common_options(*sub, opts->common);
  sub->add_option(
         "--dem", opts->dem,
         "DEM run(s) of the case, told apart by content: segmix dem -o files (each a "
         "run), or the dump files of one LAMMPS/LIGGGHTS run (files or quoted glob "
         "patterns; repeat --dem for another run; type map from dem.type_map; "
         "docs/scale.md). Several runs = seeds, their scatter is the uncertainty (pooled over "
         "the sheared time all of them hold)")
      ->required()
      ->type_name("RUN.h5|DUMP");
  sub->add_option("--versus", opts->versus,
                  "Another DEM run of the case, held against the --dem runs figure by figure "
                  "with both uncertainties over their windows (LAMMPS or LIGGGHTS dumps of the "
                  "exported deck, or other seeds; read as --dem reads; repeat for another run)")
      ->type_name("RUN.h5|DUMP");
  sub->add_option("--window", opts->window,
                  "Plateau window in sheared time; \"settled\" (the default): from 4 "
                  "relaxation times to the end, its start moved on half-way to the end (at most "
                  "twice) while yR drifts over it by more than twice the drift's error; "
                  "\"detected\": from 4 "
                  "relaxation times to the end, never moved")
      ->type_name("T0:T1|settled|detected");
  sub->add_option("--diffusion-window", opts->diffusion_window,
                  "Sheared time over which D_z and D_y are fitted (default: each run's "
                  "[dem.fit_start, dem.fit_end]), or \"plateau\": the plateau window, where "
                  "no segregation drift is left to bias D_y")
      ->type_name("T0:T1|plateau");
  sub->add_option("--plot", opts->plot, "Draw profiles and yR(t), DEM against continuum (PNG)")
      ->type_name("FILE.png");
  sub->callback(
      [opts, &exit_status] { exit_status = guarded([&] { return run_compare(*opts); }); });
}

}  // namespace segmix::cli
