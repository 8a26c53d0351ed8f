#pragma once
// The DEM run driver behind `segmix dem`: settle, shear, sample, with periodic atomic
// checkpoints, optional VTP snapshots, a progress line on stderr, clean handling of
// SIGINT/SIGTERM (checkpoint, then stop), and the results file published atomically at the end
// (or, after an instability, with what was measured so far and status = the failure).

#include <filesystem>
#include <optional>
#include <string>

#include "segmix/dem/checkpoint.hpp"
#include "segmix/dem/output.hpp"
#include "segmix/dem/params.hpp"
#include "segmix/dem/shear_cell.hpp"

namespace segmix::dem {

struct RunOptions {
  std::optional<std::filesystem::path> output;      // -o FILE.h5
  std::optional<std::filesystem::path> checkpoint;  // periodic checkpoint file (none if empty)
  std::optional<std::filesystem::path> restart;     // continue from this checkpoint
  std::string snapshot_prefix;                      // VTP path prefix ("" = no snapshots)
  bool progress = true;                             // progress lines on stderr
  std::string resolved_case;                        // stored in the results file
  std::string resolved_dem;
};

struct RunOutcome {
  Summary summary;
  RunInfo info;
  int signal = 0;  // SIGINT/SIGTERM number when the run was interrupted, else 0
};

/// The progress line of a run, like a LAMMPS thermo line. While shearing: the engine's step,
/// then the physics of the latest sample (sheared time t with the end time, yR, top-wall
/// pressure P_top, phi, kinetic energy per particle KE/N: the run's series at t, six
/// significant digits), then the speed (steps/s, particle-steps/s) and the time left:
///   segmix dem: shearing  step 41234  t 0.02 / 0.03 s  yR 0.123456  P_top 367.512 Pa
///   phi 0.564123  KE/N 1.23456e-09 J  |  1234 steps/s  0.123 M particle-steps/s  ETA 8s
/// (one line). While settling: step, simulated time and KE/N of the current state.
std::string progress_line(const ShearCell& cell, double t_end, double steps_per_s);

/// Run the shear cell of (c, d) from scratch or from opts.restart. Throws InstabilityError
/// (after publishing the partial results and keeping the last checkpoint) when the run blows up.
RunOutcome run_shear_cell(const config::Case& c, const DemParams& d, const CaseOrigin& origin,
                          const RunOptions& opts);

}  // namespace segmix::dem
