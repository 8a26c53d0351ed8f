#pragma once
// A DemRecord from a run seen through io::DemSource: LAMMPS or LIGGGHTS `dump custom` frames
// (docs/scale.md, "Bringing the results back"). The record holds the measurements segmix's
// shear cell takes of its own state (docs/dem.md section 4), taken here of the frames with the
// same kernels (dem/measurements.hpp) on the same schedule and bins (dem/shear_cell.hpp):
//
//   frame k, at sheared time t_k = (step_k - step_0) dt (dt = dem.collision_time /
//   dem.timestep_fraction of the run's case; frame 0 is the start of shear):
//     h_k     the top-wall height: the series' wall_y at step_k (linear between its rows), or,
//             without a series, the top of the highest grain max(y_i + r_i) (the wall rests
//             on it; the two differ by the wall contacts' overlap);
//     yR_k    from the volume-split profile c(y) of the bins below h_k (physics::
//             segregation_index, through dem::segregation_index);
//     MSD_z,k mean of (dz_i - mean dz)^2, dz_i the unwrapped spanwise displacement since
//             frame 0: z + iz w from the image flags, or, without them, a crossing counted
//             whenever z jumps by more than w/2 between two frames;
//     MSD_y    the windows of D_y (dem::GradientWindows), one sample per frame, a lag of
//             n = max(1, round(dem.msd_y_lag_strain / (gdot (t_1 - t_0)))) frame spacings;
//   output window j (dem's schedule: run.output_interval in steps; frame 0 in the first window,
//   frame k in window ceil(s_k / W) - 1 otherwise), from the sums over its n frames:
//     c(y) = sum V_rising / sum V,  u_x(y) = sum m v_x / sum m,  phi(y) = sum V / (n l w dy);
//   scalars: height = mean of h over the series rows from step_0 to the last frame's step (the
//   frames' h_k without a series), phi = mean of V_grains / (l w h) over the same samples,
//   rho_B = M_grains / (l w height), D_z = half the slope of MSD_z(t) fitted over [dem.fit_start,
//   dem.fit_end] (dem::fit_diffusivity), C_D = D_z / (gdot d_bar^2), D_y over the same window.
//   Masses are rho (4/3) pi r^3 with the species' density from the case; y is measured from the
//   bottom wall at y = 0.
//
// Every inconsistency (frames out of time order, a frame with other atoms than the first, an
// output window without a frame, too few frames to fit D_z) is config::InputError naming the
// frame's "FILE:LINE".

#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "segmix/compare/dem_record.hpp"
#include "segmix/io/dem_source.hpp"

namespace segmix::compare {

/// Measure the frames of `source` as a run of the resolved case `case_toml` (named `case_name`
/// in messages); `name` becomes the record's source.
DemRecord record_from_source(io::DemSource& source, const std::string& case_toml,
                             const std::string& case_name, const std::string& name);

/// The runs named by one `--dem` group, each entry a file or a glob pattern: every segmix DEM
/// HDF5 file (by its signature) is a run of its own, all the other files together one run of
/// dump frames, read in natural order of their names (dump.200 before dump.1000). The dump
/// run's case is segmix_case.toml in the first dump's directory when there is one (the
/// export's), else `case_toml`; its top-wall series is series.txt there when present; its
/// type map is the run's case's dem.type_map, else that of `case_toml`.
std::vector<DemRecord> read_dem_runs(std::span<const std::string> group,
                                     const std::string& case_toml, const std::string& case_name);

/// Every file read_dem_runs(group, ...) reads: the files its entries name (a pattern's matches),
/// and beside the first dump segmix_case.toml and series.txt where they exist. An output guard
/// declares them inputs (io/output_guard.hpp). Refused as read_dem_runs refuses a missing file
/// or a pattern that matches nothing.
std::vector<std::filesystem::path> dem_run_inputs(std::span<const std::string> group);

}  // namespace segmix::compare
