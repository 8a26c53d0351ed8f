#include "segmix/dem/run.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

#include "segmix/config/input_error.hpp"
#include "segmix/io/atomic_output.hpp"
#include "segmix/io/interrupt.hpp"

namespace segmix::dem {

namespace {

using Clock = std::chrono::steady_clock;
// Steps per block of the run loop: the clock, the signal flag and the progress line are looked
// at once per block (about 30 ms on the standard cell with 2 threads).
constexpr std::int64_t kBlockSteps = 256;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string hms(double s) {
  if (!(s >= 0.0) || s > 1e7) return "?";
  const long t = std::lround(s);
  if (t >= 3600) return fmt::format("{}h{:02d}m", t / 3600, static_cast<int>(t % 3600 / 60));
  if (t >= 60) return fmt::format("{}m{:02d}s", t / 60, static_cast<int>(t % 60));
  return fmt::format("{}s", t);
}

void publish_results(const std::filesystem::path& path, const ShearCell& cell,
                     const RunInfo& info) {
  io::AtomicOutput out(path);
  write_results_h5(out.temporary_path(), cell, cell.summary(), info);
  out.publish();
  write_results_xdmf(path, cell);
}

}  // namespace

std::string progress_line(const ShearCell& cell, double t_end, double steps_per_s) {
  const Engine& e = cell.engine();
  const double n = static_cast<double>(e.free_rows().end - e.free_rows().begin);
  const std::string speed =
      fmt::format("{:.0f} steps/s  {:.3g} M particle-steps/s", steps_per_s, steps_per_s * n * 1e-6);
  if (cell.phase() == Phase::Settling)
    return fmt::format("segmix dem: settling  step {}  t {:.6g} s  KE/N {:.6g} J  |  {}  ETA -",
                       e.steps(), e.time(), e.kinetic_energy() / n, speed);
  // The physics of the latest sample, exactly the numbers of the run's series at that time.
  const Measurements& m = cell.measurements();
  const std::size_t k = m.t.size() - 1;
  const double remaining =
      static_cast<double>(cell.shear_steps_total() - (e.steps() - cell.shear_start_step())) /
      steps_per_s;
  return fmt::format(
      "segmix dem: shearing  step {}  t {:.6g} / {:.6g} s  yR {:.6g}  P_top {:.6g} Pa  phi {:.6g}  "
      "KE/N {:.6g} J  |  {}  ETA {}",
      e.steps(), m.t[k], t_end, m.yR[k], m.wall_pressure[k], m.phi[k], m.kinetic_energy[k] / n,
      speed, hms(remaining));
}

RunOutcome run_shear_cell(const config::Case& c, const DemParams& d, const CaseOrigin& origin,
                          const RunOptions& opts) {
  const auto t_start = Clock::now();
  // A restart builds the cell from the checkpoint directly (no throw-away random fill).
  ShearCell cell = opts.restart ? restore_shear_cell(*opts.restart, c, d) : ShearCell(c, d);
  if (opts.restart) {
    // A shorter run.t_end would publish a run longer than its case says (restart.hpp).
    if (cell.shear_start_step() >= 0 &&
        cell.engine().steps() - cell.shear_start_step() > cell.shear_steps_total())
      throw config::InputError(
          "--restart", "run.t_end",
          fmt::format("= {} s is shorter than the {:.6g} s the checkpoint has already sheared; "
                      "give at least that",
                      c.run.t_end, cell.sheared_time()));
    if (opts.progress)
      std::fprintf(stderr, "segmix dem: restarted from %s at step %lld (sheared t = %.4g s)\n",
                   opts.restart->c_str(), static_cast<long long>(cell.engine().steps()),
                   cell.sheared_time());
  }
  Engine& e = cell.engine();
  const double dt = e.params().dt;
  const std::int64_t ckpt_every =
      std::max<std::int64_t>(1, std::llround(d.checkpoint_interval / dt));
  const std::int64_t snap_every =
      d.snapshot_interval > 0.0 ? std::max<std::int64_t>(1, std::llround(d.snapshot_interval / dt))
                                : 0;
  const std::size_t n = e.free_rows().end - e.free_rows().begin;  // the free particles
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  const double progress_every = tty ? 0.5 : 30.0;

  RunOutcome outcome;
  outcome.info.threads = e.params().threads;
  outcome.info.resolved_case = opts.resolved_case;
  outcome.info.resolved_dem = opts.resolved_dem;

  // The last checkpoint this run can be continued from (the restart file until a new one is
  // written), for the message of a failure.
  std::optional<std::filesystem::path> last_checkpoint = opts.restart;
  std::int64_t last_checkpoint_step = e.steps();
  auto checkpoint = [&] {
    write_checkpoint(*opts.checkpoint, cell, origin);
    last_checkpoint = opts.checkpoint;
    last_checkpoint_step = e.steps();
  };

  // A write that fails (a full disk) after the results file was published keeps that file: the
  // run stops with a PartialOutputError (exit status 3) saying how many windows it holds.
  std::size_t windows_on_disk = 0;
  try {
    io::StopSignals stop;
    double shear_wall = 0.0;
    std::int64_t shear_steps_here = 0;
    auto last_progress = Clock::now();
    std::int64_t steps_at_progress = e.steps();
    auto snapshot = [&] {
      write_snapshot(opts.snapshot_prefix, (e.steps() - cell.shear_start_step()) / snap_every,
                     cell);
    };
    // ParaView collection <prefix>.pvd of the snapshots so far (their times follow from the
    // fixed schedule, so a restarted run lists the earlier ones too).
    auto write_collection = [&] {
      if (!snap_every || opts.snapshot_prefix.empty() || cell.shear_start_step() < 0) return;
      write_snapshot_collection(opts.snapshot_prefix,
                                (e.steps() - cell.shear_start_step()) / snap_every,
                                static_cast<double>(snap_every) * dt);
    };
    // Live publication: the results file is re-published at the end of every output window, so
    // a long run can be read while it goes and a killed run leaves every completed window.
    std::size_t published_windows = cell.measurements().profile_t.size();
    auto publish_window = [&] {
      if (!opts.output || cell.measurements().profile_t.size() == published_windows) return;
      published_windows = cell.measurements().profile_t.size();
      RunInfo running = outcome.info;
      running.status = "running";
      running.wall_s = seconds_since(t_start);
      publish_results(*opts.output, cell, running);
      windows_on_disk = published_windows;
    };
    try {
      bool was_settling = cell.phase() == Phase::Settling;
      while (!cell.done()) {
        // Blocks of steps between the rare events keep the clock reads out of the hot path, and
        // each block goes to the engine whole (up to the next checkpoint or snapshot), so its
        // threads run it without a barrier per step.
        const auto t0 = Clock::now();
        const bool shearing = cell.phase() == Phase::Shearing;
        std::int64_t k = 0;
        while (k < kBlockSteps && !cell.done()) {
          std::int64_t m = kBlockSteps - k;
          if (opts.checkpoint) m = std::min(m, ckpt_every - e.steps() % ckpt_every);
          const bool snapshots =
              snap_every && cell.phase() != Phase::Settling && !opts.snapshot_prefix.empty();
          if (snapshots)
            m = std::min(m, snap_every - (e.steps() - cell.shear_start_step()) % snap_every);
          k += cell.advance(m);
          publish_window();
          if (e.steps() % ckpt_every == 0 && opts.checkpoint) checkpoint();
          if (snapshots && (e.steps() - cell.shear_start_step()) % snap_every == 0) snapshot();
          if (io::StopSignals::requested()) break;
          if (was_settling && cell.phase() != Phase::Settling) {
            was_settling = false;
            if (opts.progress)
              std::fprintf(stderr, "%ssegmix dem: settled after %.3g s (%lld steps); shearing\n",
                           tty ? "\r\033[K" : "", cell.measurements().settle_time,
                           static_cast<long long>(e.steps()));
            if (snap_every && !opts.snapshot_prefix.empty()) snapshot();
            break;
          }
        }
        if (shearing) {
          shear_wall += seconds_since(t0);
          shear_steps_here += k;
        }
        if (io::StopSignals::requested()) break;
        if (opts.progress && seconds_since(last_progress) >= progress_every) {
          const double el = seconds_since(last_progress);
          const double rate = static_cast<double>(e.steps() - steps_at_progress) / el;
          last_progress = Clock::now();
          steps_at_progress = e.steps();
          const std::string line = progress_line(cell, c.run.t_end, rate);
          if (tty)
            std::fprintf(stderr, "\r\033[K%s", line.c_str());
          else
            std::fprintf(stderr, "%s\n", line.c_str());
        }
      }
    } catch (const InstabilityError& err) {
      if (opts.progress && tty) std::fprintf(stderr, "\n");
      outcome.info.status = std::string("failed: ") + err.what();
      outcome.info.wall_s = seconds_since(t_start);
      if (opts.output) publish_results(*opts.output, cell, outcome.info);
      // Name a checkpoint only if one exists: a run that fails before its first checkpoint has
      // none to continue from.
      throw InstabilityError(
          last_checkpoint
              ? fmt::format("{} (last valid checkpoint: {}, step {})", err.what(),
                            last_checkpoint->string(), last_checkpoint_step)
              : fmt::format("{} ({})", err.what(),
                            opts.checkpoint ? "before the first checkpoint: none was written"
                                            : "no checkpoint file configured"));
    }
    if (opts.progress && tty) std::fprintf(stderr, "\r\033[K");
    outcome.info.wall_s = seconds_since(t_start);
    outcome.info.shear_wall_s = shear_wall;
    outcome.info.particle_steps_per_s = shear_wall > 0.0 ? static_cast<double>(shear_steps_here) *
                                                               static_cast<double>(n) / shear_wall
                                                         : 0.0;
    if (io::StopSignals::requested()) {
      outcome.signal = io::StopSignals::requested();
      if (opts.checkpoint) {
        checkpoint();
        std::fprintf(stderr,
                     "segmix dem: signal %d: checkpoint written to %s at step %lld; "
                     "continue with --restart\n",
                     outcome.signal, opts.checkpoint->c_str(), static_cast<long long>(e.steps()));
      } else {
        std::fprintf(stderr,
                     "segmix dem: signal %d: stopped at step %lld (no checkpoint file "
                     "configured)\n",
                     outcome.signal, static_cast<long long>(e.steps()));
      }
      write_collection();
      outcome.info.status = fmt::format("interrupted by signal {}", outcome.signal);
      outcome.summary = cell.summary();
      if (opts.output && published_windows > 0) publish_results(*opts.output, cell, outcome.info);
      return outcome;
    }
    if (opts.checkpoint) checkpoint();
    write_collection();
    outcome.summary = cell.summary();
    if (opts.output) publish_results(*opts.output, cell, outcome.info);
    return outcome;
  } catch (const io::WriteError& err) {
    if (opts.progress && tty) std::fprintf(stderr, "\n");
    if (windows_on_disk == 0 || dynamic_cast<const io::PartialOutputError*>(&err)) throw;
    throw io::partial_output(err, *opts.output, windows_on_disk, "output window");
  }
}

}  // namespace segmix::dem
