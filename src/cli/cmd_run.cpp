// segmix run: transient mixing or segregation from an initial condition.
//
//   dc/dt + d/dy[S(y) gdot c (1 - c)] = d/dy(D dc/dy),   zero flux at y = 0, h,
//   c(y, 0) = c0 (mixed) | fully segregated layers (rising_top, rising_bottom) | a CSV profile,
// integrated by CVODE (BDF, Newton, banded analytic Jacobian). Rows are streamed to the HDF5
// file as they are computed; a CVODE failure publishes the rows so far (status attribute says
// where it stopped) and exits with status 3.

#include <fmt/format.h>

#include <iostream>

#include "segmix/cli/common.hpp"
#include "segmix/io/atomic_output.hpp"
#include "segmix/io/hdf5_writer.hpp"
#include "segmix/io/json_summary.hpp"
#include "segmix/numerics/continuum_1d.hpp"
#include "segmix/numerics2d/run_command.hpp"

namespace segmix::cli {

namespace {

// Streams the transient into an HDF5 file under a temporary name.
class TransientH5 {
 public:
  TransientH5(const std::filesystem::path& path, const config::Case& c,
              const numerics::Grid1D& grid)
      : out_(path), h5_(out_.temporary_path()) {
    h5_.write("/grid/y", grid.centers());
    h5_.attribute("/grid/y", "units", std::string("m"));
    h5_.attribute("/", "case", c.resolved_toml);
    h5_.attribute("/", "kind", std::string("run"));
    time_ = h5_.growing("/time", {});
    c_ = h5_.growing("/c", {static_cast<hsize_t>(grid.cells)});
    yR_ = h5_.growing("/yR", {});
  }
  void append(double t, std::span<const double> c, double yR) {
    time_.append(std::span(&t, 1));
    c_.append(c);
    yR_.append(std::span(&yR, 1));
    h5_.flush();  // a crash later still leaves every row so far readable
  }
  void finish(const numerics::TransientOutcome& r) {
    h5_.attribute("/", "status", r.failure ? "failed: " + *r.failure : std::string("complete"));
    h5_.attribute("/", "mass_drift", r.mass_drift);
    if (r.t_steady) h5_.attribute("/", "t_steady", *r.t_steady);
    h5_.attribute("/", "cvode_steps", static_cast<double>(r.stats.steps));
    h5_.close();
    out_.publish();
  }

 private:
  io::AtomicOutput out_;
  io::H5Writer h5_;
  io::H5GrowingDataset time_, c_, yR_;
};

int run_transient(const CommonOptions& opts, const std::vector<std::string>& extras) {
  const auto c = load_case(opts);
  if (c.numerics.dimension == 2) {  // numerics2d/run_command.hpp; extras go to PETSc
    const auto failure = numerics2d::run_2d_command(c, {opts.json, opts.h5_output, extras});
    if (failure) throw NumericalFailure(*failure + "; the output rows so far are kept");
    return 0;
  }
  if (!extras.empty()) {
    throw config::InputError("command line", "",
                             fmt::format("unexpected argument '{}' (PETSc options are only "
                                         "accepted with numerics.dimension = 2)",
                                         extras.front()));
  }
  const auto grid = numerics::grid_of(c);
  std::optional<TransientH5> h5;
  if (opts.h5_output) h5.emplace(*opts.h5_output, c, grid);
  std::size_t rows = 0;
  numerics::TransientOutcome r =
      numerics::run_transient_case(c, [&](double t, std::span<const double> profile) {
        if (h5) h5->append(t, profile, numerics::segregation_index(grid, profile));
        ++rows;
      });
  if (h5) h5->finish(r);

  if (opts.json) {
    auto j = io::case_summary(c);
    j["t"] = r.times;
    j["yR"] = r.yR;
    j["yR_final"] = r.yR.back();
    j["mass_drift"] = r.mass_drift;
    j["t_steady"] = r.t_steady ? nlohmann::json(*r.t_steady) : nlohmann::json(nullptr);
    j["initial"] = std::string(config::to_string(c.initial.kind));
    j["status"] = r.failure ? "failed" : "complete";
    j["cvode"] = {{"steps", r.stats.steps},
                  {"rhs_evals", r.stats.rhs_evals},
                  {"jac_evals", r.stats.jac_evals},
                  {"lin_setups", r.stats.lin_setups},
                  {"nonlin_iters", r.stats.nonlin_iters},
                  {"nonlin_conv_fails", r.stats.nonlin_conv_fails},
                  {"err_test_fails", r.stats.err_test_fails}};
    std::cout << j.dump() << '\n';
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
  }
  if (r.failure) {
    throw NumericalFailure(fmt::format("{}; {} output rows up to t = {:.6g} s are kept{}",
                                       *r.failure, rows, r.times.back(),
                                       opts.h5_output ? " in " + opts.h5_output->string() : ""));
  }
  return 0;
}

}  // namespace

void register_run(CLI::App& app, int& exit_status) {
  auto opts = std::make_shared<CommonOptions>();
  auto* sub = app.add_subcommand(
      "run",
      "Transient from [initial] (mixed, rising_top, rising_bottom or a profile) to run.t_end");
  add_common_options(*sub, *opts);
  // Arguments CLI11 does not know (PETSc's -ksp_type gmres, -log_view, ...) are kept for
  // PETSc: give them after CASE.
  sub->allow_extras();
  sub->callback([opts, sub, &exit_status] {
    exit_status = guarded([&] { return run_transient(*opts, sub->remaining()); });
  });
}

}  // namespace segmix::cli
