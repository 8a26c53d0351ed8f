#pragma once
// A tiny density-mixture shear cell shared by the DEM tests (about 70 particles, l = w = 13 mm,
// h = 10 mm, P = 2 rho_B g h): it settles within a few thousand steps (settle_tolerance 1e3),
// then shears for 0.03 s with samples every 0.005 s, and MSD_y windows of two lags of 2 samples
// (dem.msd_y_lag_strain = 0.05), so that a checkpoint falls inside an open window.
#include <string>
#include <vector>

#include "segmix/config/case.hpp"
#include "segmix/dem/params.hpp"

namespace segmix::dem::test {

inline const char* kTinyCell = R"(
[mixture]
kind = "density"
d = 0.003
rho_L = 1000.0
rho_H = 4000.0
[flow]
shear_rate = 5.0
height = 0.010
length = 0.013
width = 0.013
overburden_lithostatic = 2.0
[initial]
kind = "rising_bottom"
[run]
t_end = 0.03
output_interval = 0.01
[dem]
seed = 5
threads = 1
settle_tolerance = 1e3
sample_interval = 0.005
fit_start = 0.0
fit_end = 0.03
msd_y_lag_strain = 0.05
)";

struct LoadedCell {
  config::Case c;
  DemParams d;
};

/// The tiny cell with `dem.threads = threads`.
inline LoadedCell load_tiny_cell(int threads) {
  std::vector<std::string> ov{"dem.threads=" + std::to_string(threads)};
  auto r1 = config::CaseReader::from_string(kTinyCell, "test", ov);
  LoadedCell out{config::parse_case(r1), {}};
  auto r2 = config::CaseReader::from_string(kTinyCell, "test", ov);
  out.d = parse_dem_params(r2);
  return out;
}

}  // namespace segmix::dem::test
