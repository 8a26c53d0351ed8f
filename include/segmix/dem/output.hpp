#pragma once
// Output of the DEM shear cell, in the layout of io/schema.hpp (docs/output.md):
//   the HDF5 results file (-o FILE.h5) and its XDMF (FILE.xmf) with the depth profiles
//     /grid/{y, y_edges}            bin centres and edges (m)
//     /series/{t, yR, wall_y, wall_pressure, bottom_pressure, phi, kinetic_energy, msd_z}
//     /profiles/{t, c, u_x, pressure, phi}   [n_t, n_y], averaged over each output window
//     /profiles/{u_x_mean, y_particles}      [n_y], over t >= fit_start
//     root attributes: provenance, kind = "dem", case, dem (resolved [dem] section), status and
//     the summary numbers;
//   snapshots: <prefix>_NNNNNN.vtp (one vertex per particle with radius, species, id, velocity)
//   and <prefix>-walls_NNNNNN.vtp (the two walls as quads), binary VTK XML
//   with the sheared time as FieldData "TimeValue", listed in <prefix>.pvd as two parts.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "segmix/dem/shear_cell.hpp"
#include "segmix/io/schema.hpp"

namespace segmix::dem {

struct RunInfo {
  double wall_s = 0.0;                // s, wall-clock of this process
  double shear_wall_s = 0.0;          // s, wall-clock of the sheared phase in this process
  double particle_steps_per_s = 0.0;  // over the sheared phase of this process
  int threads = 1;
  std::string status = "complete";  // "complete", "running", or the failure/interruption
  std::string resolved_case;        // TOML of the shared sections
  std::string resolved_dem;         // TOML of the [dem] section as read
};

/// The summary numbers of the results file and of `segmix dem --json`, by their schema names.
io::Numbers summary_numbers(const Summary& s, const RunInfo& info);

/// Write the results to `path` (directly; the caller wraps it in io::AtomicOutput).
void write_results_h5(const std::filesystem::path& path, const ShearCell& cell, const Summary& s,
                      const RunInfo& info);
/// Write the XDMF beside `h5_target` describing the profiles the results file holds.
void write_results_xdmf(const std::filesystem::path& h5_target, const ShearCell& cell);

/// "<prefix><part>_NNNNNN.vtp": part "" for the particles, "-walls" for the walls.
std::string snapshot_name(const std::string& prefix, std::string_view part, std::int64_t index);

/// Write snapshot `index` of the particles and the walls (<prefix>_NNNNNN.vtp and
/// <prefix>-walls_NNNNNN.vtp), atomically, at the cell's sheared time.
void write_snapshot(const std::string& prefix, std::int64_t index, const ShearCell& cell);

/// Write <prefix>.pvd listing snapshots 0..last at times k * interval (s).
void write_snapshot_collection(const std::string& prefix, std::int64_t last, double interval);

}  // namespace segmix::dem
