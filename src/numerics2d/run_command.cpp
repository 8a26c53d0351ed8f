#include "segmix/numerics2d/run_command.hpp"

#include <fmt/format.h>

#include <csignal>
#include <exception>
#include <iostream>

#include "segmix/config/resources.hpp"
#include "segmix/io/atomic_output.hpp"
#include "segmix/io/interrupt.hpp"
#include "segmix/io/json_summary.hpp"
#include "segmix/io/xdmf.hpp"
#include "segmix/numerics2d/continuum_2d.hpp"
#include "segmix/numerics2d/output_2d.hpp"
#include "segmix/numerics2d/petsc_runtime.hpp"

namespace segmix::numerics2d {

namespace {

// The HDF5 file grows by a row per output time: t, yR, mass, the profile's time and its cells.
// Rank 0 writes it, so rank 0 checks its file system; every rank learns the verdict (a refusal
// on one rank alone would leave the others waiting in the first collective call).
void check_output_size(const Case2D& c, const Run2DCommand& cmd, MPI_Comm comm) {
  if (!cmd.h5_output) return;
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  std::string refusal;
  if (rank == 0) {
    const double rows = static_cast<double>(config::output_times(c));
    const double cells =
        static_cast<double>(c.numerics_2d.cells_x) * static_cast<double>(c.numerics.cells);
    try {
      config::require_disk(c.source, "run.t_end, run.output_interval", *cmd.h5_output,
                           rows * 8.0 * (cells + 4.0),
                           fmt::format("{} output times of {} cells", config::format_value(rows),
                                       config::format_value(cells)));
    } catch (const config::InputError& e) {
      refusal = e.reason();
    }
  }
  int length = static_cast<int>(refusal.size());
  MPI_Bcast(&length, 1, MPI_INT, 0, comm);
  refusal.resize(static_cast<std::size_t>(length));
  MPI_Bcast(refusal.data(), length, MPI_CHAR, 0, comm);
  if (length > 0) throw config::InputError(c.source, "run.t_end, run.output_interval", refusal);
}

}  // namespace

Run2DResult run_2d_command(const Case2D& c, const Run2DCommand& cmd) {
  ensure_petsc(cmd.petsc_options);
  // After PETSc's initialisation, whose own handlers would abort the run on SIGTERM.
  const io::StopSignals signals;
  MPI_Comm comm = PETSC_COMM_WORLD;
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  int ranks = 1;
  MPI_Comm_size(comm, &ranks);
  check_run_size_2d(c, ranks);  // before any file is created
  check_output_size(c, cmd, comm);
  const Grid2D grid = grid_of(c);
  // A write failure on rank 0 is kept until every rank has stopped with it at an output time:
  // leaving alone would leave the others waiting in the next collective call.
  std::exception_ptr write_failure;
  auto guarded_write = [&](const auto& write) {
    if (write_failure) return;
    try {
      write();
    } catch (const io::WriteError&) {
      write_failure = std::current_exception();
    }
  };
  std::optional<Transient2DFiles> files;
  if (cmd.h5_output && rank == 0) guarded_write([&] { files.emplace(*cmd.h5_output, c, grid); });
  FieldObserver2D observer;
  if (cmd.h5_output) {
    observer = [&](double t, std::span<const double> field, double yR, double mass) {
      guarded_write([&] { files->append(t, field, yR, mass); });
    };
  }
  const auto r = run_transient_2d(c, comm, observer, [&] {
    return write_failure != nullptr || io::StopSignals::requested() != 0;
  });
  if (files && !write_failure) guarded_write([&] { files->finish(r); });
  if (write_failure) {
    const std::size_t kept = files ? files->published_rows() : 0;
    try {
      std::rethrow_exception(write_failure);
    } catch (const io::WriteError& e) {
      if (kept == 0) throw;
      throw io::partial_output(e, *cmd.h5_output, kept, "output time");
    }
  }
  // A rank other than the first may be the one that received the signal: SIGTERM then.
  const int sig =
      r.stopped ? (io::StopSignals::requested() ? io::StopSignals::requested() : SIGTERM) : 0;
  Run2DResult result{r.failure, sig, r.times.back(), r.times.size()};
  if (rank != 0) return result;

  const auto& s = r.stats;
  const auto opts = cvode_options_of(c);
  if (cmd.json) {
    auto j = io::case_summary(c);
    j["dimension"] = 2;
    j["cells_x"] = grid.nx;
    j["x_boundary"] = std::string(to_string(grid.x_boundary));
    j["velocity"] = std::string(to_string(c.velocity.kind));
    j["limiter"] = std::string(to_string(c.numerics_2d.limiter));
    j["initial"] = std::string(config::to_string(c.initial.kind));
    j["t"] = r.times;
    j["yR"] = r.yR;
    j["yR_final"] = r.yR.back();
    j["mass_drift"] = r.mass_drift;
    j["c_min"] = r.c_min;
    j["c_max"] = r.c_max;
    const auto fin = summarize_field(grid, r.c_final);
    j["c_min_final"] = fin.c_min;
    j["c_max_final"] = fin.c_max;
    j["x_contrast_final"] = fin.x_contrast;
    j["status"] = r.failure ? "failed" : r.stopped ? "interrupted" : "complete";
    j["ranks"] = r.ranks;
    j["wall_time"] = r.wall_time;
    j["max_rss_mb"] = r.max_rss_mb;
    j["sum_rss_mb"] = r.sum_rss_mb;
    j["preconditioned"] = opts.solver.precondition;
    j["cvode"] = {{"steps", s.steps},
                  {"rhs_evals", s.rhs_evals},
                  {"lin_rhs_evals", s.lin_rhs_evals},
                  {"nonlin_iters", s.nonlin_iters},
                  {"nonlin_conv_fails", s.nonlin_conv_fails},
                  {"err_test_fails", s.err_test_fails},
                  {"lin_iters", s.lin_iters},
                  {"lin_conv_fails", s.lin_conv_fails},
                  {"prec_evals", s.prec_evals},
                  {"prec_solves", s.prec_solves},
                  {"last_order", s.last_order}};
    std::cout << j.dump() << std::endl;
  } else {
    fmt::print("segmix run (2D): {} ({} start, {} x {} cells, x {}, velocity {}, {} rank{})\n",
               c.source, config::to_string(c.initial.kind), grid.nx, grid.ny,
               to_string(grid.x_boundary), to_string(c.velocity.kind), r.ranks,
               r.ranks == 1 ? "" : "s");
    fmt::print("  {:>10}  {:>10}\n", "t [s]", "yR");
    const std::size_t stride = std::max<std::size_t>(1, r.times.size() / 10);
    for (std::size_t k = 0; k < r.times.size(); k += stride) {
      fmt::print("  {:10.4g}  {:10.6f}\n", r.times[k], r.yR[k]);
    }
    fmt::print("  yR(t_end) = {:.6f}, mass drift = {:.2e}, c in [{:.6g}, {:.6g}]\n", r.yR.back(),
               r.mass_drift, r.c_min, r.c_max);
    fmt::print(
        "  CVODE: {} steps, {} RHS evaluations, {} Newton and {} Krylov iterations, {} "
        "preconditioner setups, {} solves{}\n",
        s.steps, s.rhs_evals, s.nonlin_iters, s.lin_iters, s.prec_evals, s.prec_solves,
        opts.solver.precondition ? "" : " (unpreconditioned)");
    fmt::print("  wall time {:.3f} s, peak memory {:.1f} MB per rank (max), {:.1f} MB in all\n",
               r.wall_time, r.max_rss_mb, r.sum_rss_mb);
    if (cmd.h5_output) {
      fmt::print("  wrote {} and {}\n", cmd.h5_output->string(),
                 io::xdmf_path(*cmd.h5_output).string());
    }
  }
  return result;
}

}  // namespace segmix::numerics2d
