// segmix steady: the steady depth profile of the rising species.
//
//   0 = d/dy[ S(y) gdot c (1 - c) - D dc/dy ],   zero flux at y = 0, h,   (1/h) int c dy = c0,
// solved directly by Newton (numerics/steady_newton.hpp). Compared in the summary with the
// manuscript's analytic solution E1 at the mid-height pressure (yR_final_analytic).

#include <fmt/format.h>

#include <cmath>
#include <iostream>

#include "segmix/cli/common.hpp"
#include "segmix/io/atomic_output.hpp"
#include "segmix/io/hdf5_writer.hpp"
#include "segmix/io/interrupt.hpp"
#include "segmix/io/json_summary.hpp"
#include "segmix/io/profile_csv.hpp"
#include "segmix/io/schema.hpp"
#include "segmix/io/transient_file.hpp"
#include "segmix/io/xdmf.hpp"
#include "segmix/numerics/continuum_1d.hpp"
#include "segmix/physics/closures.hpp"

namespace segmix::cli {

namespace {

struct SteadyOptions {
  CommonOptions common;
  std::optional<std::filesystem::path> csv;
};

// The steady file (docs/output.md): the profile as /profiles/c of shape [1, n_y] (one state,
// no time axis entry), the grid, the summary numbers as root attributes, and its XDMF beside it.
void write_steady_h5(const std::filesystem::path& path, const config::Case& c,
                     const numerics::SteadyOutcome& s, double yR_analytic) {
  const auto edges = io::uniform_edges(s.grid.cells, s.grid.height);
  io::AtomicOutput out(path);
  {
    io::H5Writer h5(out.temporary_path());
    io::write_provenance(h5, "steady", c.resolved_toml);
    io::write_field(h5, "/grid/y", s.grid.centers());
    io::write_field(h5, "/grid/y_edges", edges);
    io::write_field(h5, "/profiles/c", s.c, {1, static_cast<hsize_t>(s.c.size())});
    h5.attribute("/", "status", std::string("complete"));
    io::write_scalars(h5, {{"yR_final", s.yR},
                           {"yR_final_analytic", yR_analytic},
                           {"mean_c", c.initial.c0},
                           {"lithostatic", c.lithostatic()},
                           {"overburden", c.overburden()}});
    h5.close();
  }
  out.publish();
  const std::vector<std::string> timed{"/profiles/c"};
  // Drawn as a column a tenth of the depth wide (a 1D profile has no width).
  io::write_xdmf(path, {s.grid.cells, s.grid.height, 1, s.grid.height / 10.0}, {}, timed, {}, 1);
}

void print_summary(const config::Case& c, const numerics::SteadyOutcome& s, double yR_analytic) {
  const double P_bar =
      physics::mid_height_pressure(c.overburden(), c.rho_B(), c.flow.gravity, c.flow.height);
  fmt::print("segmix steady: {}\n", c.source);
  fmt::print("  mixture            {} (d_bar = {:.4g} m, rho_bar = {:.4g} kg/m^3, phi = {})\n",
             config::to_string(c.mixture.kind), c.mixture.d_bar(), c.mixture.rho_bar(),
             c.mixture.phi);
  fmt::print("  overburden P       {:.6g} Pa = {:.4g} rho_B g h  (rho_B g h = {:.6g} Pa)\n",
             c.overburden(), c.overburden() / c.lithostatic(), c.lithostatic());
  fmt::print("  pressure mode      {}{}\n", config::to_string(c.model.pressure),
             c.p_crit() ? fmt::format(", cutoff P_crit = {:.6g} Pa", *c.p_crit()) : "");
  fmt::print("  S(P_bar)           {:.6g} m at P_bar = {:.6g} Pa;  D = {:.6g} m^2/s\n",
             numerics::segregation_field_of(c).S(0.5 * c.flow.height), P_bar, c.diffusivity());
  fmt::print("  cells              {} (Newton iterations {}, residual {:.2g})\n", s.grid.cells,
             s.newton_iterations, s.residual);
  const double S_mid = numerics::segregation_field_of(c).S(0.5 * c.flow.height);
  if (S_mid > 0.0) {
    fmt::print("  lambda             {:.4g}  (C_D d_bar^2 / (S h) at P_bar)\n",
               physics::segregation_lambda(c.model.C_D, c.mixture.d_bar(), S_mid, c.flow.height));
  }
  // E1 is the exact profile of a uniform D; with the walls' damping of D (docs/model.md 7.3)
  // the solution differs from it by design, so the reference says which D it has.
  fmt::print("  yR_f               {:.6f}   (E1 at P_bar{}: {:.6f}; 0 = mixed, 1 = segregated)\n",
             s.yR, c.model.D_wall_ratio != 1.0 ? " with a uniform D" : "", yR_analytic);
  if (const auto calibration = calibration_summary(c); !calibration.empty())
    fmt::print("  calibration        {}\n", calibration);
  fmt::print("  profile            y/h      c\n");
  const std::size_t rows = 11;
  for (std::size_t k = 0; k < rows; ++k) {
    const std::size_t i = std::min(s.grid.cells - 1, k * (s.grid.cells - 1) / (rows - 1));
    fmt::print("                     {:6.3f}   {:.6f}\n", s.grid.center(i) / c.flow.height, s.c[i]);
  }
}

int run_steady(const SteadyOptions& opts) {
  const auto c = load_case(opts.common);
  if (c.numerics.dimension != 1) {
    throw config::InputError(c.source, "numerics.dimension",
                             "segmix steady solves the 1D (depth-wise) problem; set it to 1");
  }
  // Every output checked and locked before the solve (io/output_guard.hpp).
  io::OutputGuard guard;
  declare_inputs(guard, opts.common.case_path, c);
  std::optional<std::filesystem::path> h5_path;
  if (opts.common.h5_output) h5_path = guard.result_output(*opts.common.h5_output, "-o");
  if (opts.csv) guard.output(*opts.csv, "--csv");
  guard.check_and_lock(is_first_rank());
  note_calibration_envelope("steady", c);
  // One computation without a safe point inside: a signal waits for it, the outputs are
  // written, and the exit status says the run was asked to stop (docs/output-safety.md).
  const io::StopSignals stop;
  numerics::SteadyOutcome s;
  try {
    s = numerics::solve_steady_case(c);
  } catch (const config::InputError&) {
    throw;  // inputs whose derived scales are not finite: bad input, not a failure
  } catch (const std::runtime_error& e) {
    throw NumericalFailure(e.what());
  }
  const double yR_analytic = numerics::analytic_mean_pressure_yR(c);
  if (h5_path) write_steady_h5(*h5_path, c, s, yR_analytic);
  if (opts.csv) io::write_profile_csv(*opts.csv, s.grid.centers(), s.c);
  if (opts.common.json) {
    auto j = io::case_summary(c);
    j["yR_final"] = s.yR;
    j["yR_final_analytic"] = yR_analytic;
    j["newton_iterations"] = s.newton_iterations;
    j["residual"] = s.residual;
    j["y"] = io::to_json_array(s.grid.centers());
    j["c"] = io::to_json_array(s.c);
    print_json(j);
  } else {
    print_summary(c, s, yR_analytic);
  }
  const int sig = io::StopSignals::requested();
  return sig ? io::StopSignals::exit_status(sig) : 0;
}

}  // namespace

void register_steady(CLI::App& app, int& exit_status) {
  auto opts = std::make_shared<SteadyOptions>();
  auto* sub = app.add_subcommand("steady",
                                 "Steady depth profile of the rising species (Newton "
                                 "solve of the finite-volume system)");
  add_common_options(*sub, opts->common);
  sub->add_option("--csv", opts->csv, "Also write the profile as CSV (y,c)")->type_name("FILE.csv");
  sub->footer(std::string(kCalibrationEnvelopeHelp) +
              "; --json then has \"calibration\": {\"runs\", \"within\", \"outside\" (the "
              "quantities outside their ranges), \"held_out_yR_f_error\"}.");
  sub->callback([opts, &exit_status] { exit_status = guarded([&] { return run_steady(*opts); }); });
}

}  // namespace segmix::cli
