#pragma once
// Output of the DEM shear cell: the HDF5 results file (-o FILE.h5) and ParaView snapshots
// (VTK XML PolyData, .vtp, one vertex per particle with radius, species, id and velocity).
//
// HDF5 layout (all SI):
//   /series/{t, yR, wall_y, wall_pressure, bottom_pressure, phi, kinetic_energy, msd_z}
//       one value per sample (t = sheared time, s)
//   /profiles/{y, t}             bin centres (m), window end times (s)
//   /profiles/{c, u_x, pressure, phi}   [n_windows, n_bins], averaged over each output window
//   /profiles/u_x_mean           time-averaged u_x(y) over t >= fit_start (m/s)
//   root attributes: the summary numbers, "status", "case" (resolved TOML), "dem" (resolved
//   [dem] section), "software"
#include <filesystem>
#include <string>

#include "segmix/dem/shear_cell.hpp"

namespace segmix::dem {

struct RunInfo {
  double wall_s = 0.0;                // s, wall-clock of this process
  double shear_wall_s = 0.0;          // s, wall-clock of the sheared phase in this process
  double particle_steps_per_s = 0.0;  // over the sheared phase of this process
  int threads = 1;
  std::string status = "complete";  // "complete" or the failure message
  std::string resolved_case;        // TOML of the shared sections
  std::string resolved_dem;         // TOML of the [dem] section as read
};

/// Write the results to `path` (directly; the caller wraps it in io::AtomicOutput).
void write_results_h5(const std::filesystem::path& path, const ShearCell& cell, const Summary& s,
                      const RunInfo& info);

/// Write one snapshot of the particles to `path` (ASCII VTK XML PolyData), atomically.
void write_snapshot_vtp(const std::filesystem::path& path, const Particles& p, double time);

}  // namespace segmix::dem
