// segmix run: transient mixing or segregation from an initial condition.
//
//   dc/dt + d/dy[S(y) gdot c (1 - c)] = d/dy(D dc/dy),   zero flux at y = 0, h,
//   c(y, 0) = c0 (mixed) | fully segregated layers (rising_top, rising_bottom) | a CSV profile,
// integrated by CVODE (BDF, Newton, banded analytic Jacobian). Rows are published to the HDF5
// file (io/transient_file.hpp, layout in docs/output.md) as they are computed; a CVODE failure
// publishes the rows so far (status attribute says where it stopped) and exits with status 3.
// Outputs are checked and locked before any work (io/output_guard.hpp); SIGINT/SIGTERM stop the
// run at the next output time, publish the rows so far and exit with 128 + the signal; a disk
// that fills up midway keeps the rows published before it and exits with status 3
// (docs/output-safety.md).

#include <fmt/format.h>

#include <cstdio>
#include <iostream>

#include "segmix/cli/common.hpp"
#include "segmix/config/resources.hpp"
#include "segmix/io/interrupt.hpp"
#include "segmix/io/json_summary.hpp"
#include "segmix/io/transient_file.hpp"
#include "segmix/numerics/continuum_1d.hpp"
#include "segmix/numerics2d/run_command.hpp"

namespace segmix::cli {

namespace {

// What a run stopped by a signal says on stderr (1D and 2D).
void report_stop(int sig, double t, std::size_t rows,
                 const std::optional<std::filesystem::path>& h5_path) {
  if (!is_first_rank()) return;
  std::fprintf(stderr, "segmix run: signal %d: stopped at t = %.6g s; %zu output rows kept%s\n",
               sig, t, rows, h5_path ? (" in " + h5_path->string()).c_str() : "");
}

int run_transient(const CommonOptions& opts, const std::vector<std::string>& petsc_options) {
  auto loaded = load_continuum_case(opts.case_path, opts.overrides);
  io::OutputGuard guard;
  std::visit([&](const auto& c) { declare_inputs(guard, opts.case_path, c); }, loaded);
  std::optional<std::filesystem::path> h5_path;
  if (opts.h5_output) h5_path = guard.result_output(*opts.h5_output, "-o");
  // Only the first rank of an MPI run writes (and so locks) the files.
  guard.check_and_lock(is_first_rank());
  std::visit([](const config::Case& c) { note_calibration_envelope("run", c); }, loaded);
  const io::StopSignals stop;
  if (const auto* c2 = std::get_if<numerics2d::Case2D>(&loaded)) {
    // The solver's switches were -segmix_* PETSc options; PETSc would ignore them silently.
    for (const auto& p : petsc_options) {
      if (p.starts_with("-segmix_")) {
        throw config::InputError("command line", config::echo(p),
                                 "is not an option: the 2D solver's settings are case keys "
                                 "(segmix keys 2d, e.g. --set solver.max_order=2)");
      }
    }
    // numerics2d/run_command.hpp; the PETSc options go to PETSc.
    const auto r = numerics2d::run_2d_command(*c2, {opts.json, h5_path, petsc_options});
    if (r.failure) throw NumericalFailure(*r.failure + "; the output rows so far are kept");
    if (!r.signal) return 0;
    report_stop(r.signal, r.t_last, r.rows, h5_path);
    return io::StopSignals::exit_status(r.signal);
  }
  const auto& c = std::get<config::Case>(loaded);
  if (!petsc_options.empty()) {
    throw config::InputError("command line", "",
                             fmt::format("unexpected argument '{}' (PETSc options are only "
                                         "accepted with numerics.dimension = 2)",
                                         petsc_options.front()));
  }
  const auto grid = numerics::grid_of(c);
  // Sizes known before the first step (config/resources.hpp): the file's rows (t, yR, the
  // profile's time and cells) and, with --json, the t and yR arrays of the summary.
  const double n_times = static_cast<double>(config::output_times(c));
  if (h5_path) {
    config::require_disk(
        c.source, "run.t_end, run.output_interval", *h5_path,
        n_times * 8.0 * (static_cast<double>(grid.cells) + 3.0),
        fmt::format("{} output times of {} cells", config::format_value(n_times), grid.cells));
  }
  if (opts.json) {
    config::require_memory(c.source, "run.t_end, run.output_interval", n_times * 32.0,
                           fmt::format("the --json arrays t and yR of {} output times",
                                       config::format_value(n_times)));
  }
  std::optional<io::TransientFile> h5;
  std::size_t rows = 0;
  numerics::TransientOutcome r;
  try {
    if (h5_path)
      h5.emplace(*h5_path, "run", c.resolved_toml,
                 io::TransientGrid{io::uniform_edges(grid.cells, grid.height), {}});
    r = numerics::run_transient_case(
        c,
        [&](double t, std::span<const double> profile) {
          if (h5) h5->append(t, profile, numerics::segregation_index(grid, profile));
          ++rows;
        },
        [] { return io::StopSignals::requested() != 0; });
    if (h5) {
      io::Numbers numbers{{"mass_drift", r.mass_drift},
                          {"cvode_steps", static_cast<double>(r.stats.steps)}};
      if (!r.yR.empty()) numbers.emplace_back("yR_final", r.yR.back());
      if (r.t_steady) numbers.emplace_back("t_steady", *r.t_steady);
      h5->finish(r.failure   ? "failed: " + *r.failure
                 : r.stopped ? io::StopSignals::status()
                             : std::string("complete"),
                 numbers);
    }
  } catch (const io::WriteError& e) {
    // The published copy of the file is the one a reader has; the temporary goes with h5.
    const std::size_t kept = h5 ? h5->published_rows() : 0;
    if (kept == 0) throw;
    throw io::partial_output(e, *h5_path, kept, "output time");
  }

  if (opts.json) {
    auto j = io::case_summary(c);
    j["t"] = r.times;
    j["yR"] = r.yR;
    j["yR_final"] = r.yR.back();
    j["mass_drift"] = r.mass_drift;
    j["t_steady"] = r.t_steady ? nlohmann::json(*r.t_steady) : nlohmann::json(nullptr);
    j["initial"] = std::string(config::to_string(c.initial.kind));
    j["status"] = r.failure ? "failed" : r.stopped ? "interrupted" : "complete";
    j["cvode"] = {{"steps", r.stats.steps},
                  {"rhs_evals", r.stats.rhs_evals},
                  {"jac_evals", r.stats.jac_evals},
                  {"lin_setups", r.stats.lin_setups},
                  {"nonlin_iters", r.stats.nonlin_iters},
                  {"nonlin_conv_fails", r.stats.nonlin_conv_fails},
                  {"err_test_fails", r.stats.err_test_fails}};
    print_json(j);
  } else {
    fmt::print("segmix run: {} ({} start, {} cells)\n", c.source, config::to_string(c.initial.kind),
               grid.cells);
    fmt::print("  {:>10}  {:>10}\n", "t [s]", "yR");
    const std::size_t stride = std::max<std::size_t>(1, r.times.size() / 10);
    for (std::size_t k = 0; k < r.times.size(); k += stride) {
      fmt::print("  {:10.4g}  {:10.6f}\n", r.times[k], r.yR[k]);
    }
    fmt::print("  yR(t_end) = {:.6f}, t_steady = {}, mass drift = {:.2e}\n", r.yR.back(),
               r.t_steady ? fmt::format("{:.4g} s", *r.t_steady) : "n/a", r.mass_drift);
    fmt::print("  CVODE: {} steps, {} RHS evaluations, {} Jacobian evaluations\n", r.stats.steps,
               r.stats.rhs_evals, r.stats.jac_evals);
    if (const auto calibration = calibration_summary(c); !calibration.empty())
      fmt::print("  calibration: {}\n", calibration);
  }
  if (r.failure) {
    throw NumericalFailure(fmt::format("{}; {} output rows up to t = {:.6g} s are kept{}",
                                       *r.failure, rows, r.times.back(),
                                       h5_path ? " in " + h5_path->string() : ""));
  }
  if (r.stopped) {
    report_stop(io::StopSignals::requested(), r.times.back(), rows, h5_path);
    return io::StopSignals::exit_status(io::StopSignals::requested());
  }
  return 0;
}

}  // namespace

void register_run(CLI::App& app, int& exit_status, const std::vector<std::string>& petsc_options) {
  auto opts = std::make_shared<CommonOptions>();
  auto* sub = app.add_subcommand(
      "run",
      "Transient from [initial] (mixed, rising_top, rising_bottom or a profile) to run.t_end");
  add_common_options(*sub, *opts);
  sub->footer(
      "PETSc options (2D cases only): after CASE, e.g. -ksp_type gmres -pc_type jacobi "
      "-log_view -options_left -options_file FILE -help; PETSc prints to stderr. The 2D "
      "solver's own settings are case keys ([solver], `segmix keys 2d`).\n" +
      std::string(kCalibrationEnvelopeHelp) +
      "; --json then has \"calibration\" as segmix steady's, and the outputs store the "
      "section with the resolved case.");
  sub->callback([opts, &petsc_options, &exit_status] {
    exit_status = guarded([&] { return run_transient(*opts, petsc_options); });
  });
}

}  // namespace segmix::cli
