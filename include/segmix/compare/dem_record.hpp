#pragma once
// DemRecord: what a DEM run measured, as the comparison needs it: the run's own case, the bed
// it actually had (height, phi, rho_B), its diffusion measurement, and the series and
// profiles. Read from segmix's own DEM HDF5 output (docs/dem.md "Measurements and output");
// readers of other engines' output (LAMMPS, LIGGGHTS dumps) fill the same record.

#include <filesystem>
#include <string>
#include <vector>

#include "segmix/config/case.hpp"
#include "segmix/dem/measurements.hpp"
#include "segmix/dem/params.hpp"

namespace segmix::compare {

struct DemRecord {
  std::string source;     // file the record came from (for messages)
  std::string case_toml;  // the run's resolved case (continuum sections + [dem])
  // measured while shearing
  double height = 0.0;         // m, mean top-wall height
  double phi = 0.0;            // -, mean solid fraction
  double rho_B = 0.0;          // kg/m^3, phi rho_bar
  double D_z = 0.0;            // m^2/s, MSD_z / (2 t) fitted over the fit window
  double C_D = 0.0;            // -, D_z / (gdot d_bar^2)
  double wall_pressure = 0.0;  // Pa, mean top-wall pressure
  double bin_width = 0.0;      // m, profile bin width
  // series, one entry per sample (t = sheared time)
  std::vector<double> t, yR, wall_y, msd_z;  // s, -, m, m^2
  // the closed MSD_y windows of D_y (dem/measurements.hpp); none in the output of segmix
  // before the DEM measured D_y
  dem::GradientWindows msd_y;
  bool has_msd_y = false;
  // profiles: one row per output window ending at profile_t, bins centred at profile_y
  std::vector<double> profile_t, profile_y;  // s, m
  std::vector<double> c;                     // -, rising species' volume fraction [rows x bins]
  std::vector<double> ux, phi_y;  // m/s, -: u_x(y) and phi(y) [rows x bins] (empty if not held)
  std::size_t bins() const { return profile_y.size(); }
  std::size_t rows() const { return profile_t.size(); }
  double c_at(std::size_t row, std::size_t bin) const { return c[row * bins() + bin]; }
};

/// A run's case as the comparison needs it: the shared sections and [dem].
struct RunCase {
  config::Case c;
  dem::DemParams d;
};
/// Parse a run's resolved case (`source` names it in messages). Throws config::InputError.
RunCase parse_run_case(const std::string& toml, const std::string& source);

/// Read segmix's DEM HDF5 output. A file that is not one (not HDF5, or without the DEM
/// datasets) is bad input: config::InputError naming the file and what is missing.
DemRecord read_dem_record(const std::filesystem::path& path);

}  // namespace segmix::compare
