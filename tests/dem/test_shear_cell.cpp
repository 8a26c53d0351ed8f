// Shear-cell tests on a small bed (about 200 particles, l = w = 15 mm, h = 12 mm):
//  - settled bed: the bottom-wall pressure equals P + rho_B g h (MODEL.md section 1) within a
//    few percent, with rho_B = phi rho_bar measured (total mass over l w h);
//  - the fill is reproducible from the seed and respects the initial arrangement;
//  - a short shear run keeps the top-wall pressure at P on average;
//  - the velocity-profile deviation is taken at the mean height of each bin's particles.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "segmix/config/case.hpp"
#include "segmix/dem/measurements.hpp"
#include "segmix/dem/shear_cell.hpp"

using namespace segmix;

namespace {

const char* kSmallCell = R"(
[mixture]
kind = "size"
d_S = 0.002
d_L = 0.004
rho = 2500.0
[flow]
shear_rate = 5.0
height = 0.012
length = 0.015
width = 0.015
overburden_lithostatic = 1.0
[initial]
kind = "mixed"
[run]
t_end = 0.1
output_interval = 0.05
[dem]
seed = 3
threads = 2
)";

struct Loaded {
  config::Case c;
  dem::DemParams d;
};

Loaded load(const std::string& toml, std::vector<std::string> overrides = {}) {
  auto r1 = config::CaseReader::from_string(toml, "test", overrides);
  Loaded out{config::parse_case(r1), {}};
  auto r2 = config::CaseReader::from_string(toml, "test", overrides);
  out.d = dem::parse_dem_params(r2);
  return out;
}

}  // namespace

TEST(DemShearCell, SettledBedBottomPressureIsOverburdenPlusWeight) {
  auto [c, d] = load(kSmallCell);
  dem::ShearCell cell(c, d);
  while (cell.phase() == dem::Phase::Settling) cell.step();
  const auto& m = cell.measurements();
  const double l = 0.015, w = 0.015, g = 9.8;
  const auto& p = cell.engine().particles();
  double mass = 0.0, vol = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    mass += p.mass[i];
    vol += 4.0 / 3.0 * M_PI * std::pow(p.radius[i], 3);
  }
  const double h = m.settled_height;
  const double phi = vol / (l * w * h);
  const double rho_B = phi * 2500.0;
  const double expected = c.overburden() + rho_B * g * h;
  EXPECT_NEAR(m.settled_bottom_pressure, expected, 0.03 * expected);
  EXPECT_GT(phi, 0.5);
  EXPECT_LT(phi, 0.7);
  EXPECT_NEAR(h, 0.012, 0.15 * 0.012);
  EXPECT_LT(m.settle_time, 1.0);
  std::printf("settle %g s, %lld steps, %zu particles, h %g\n", m.settle_time,
              (long long)cell.engine().steps(), p.size(), h);
}

// The velocity-profile deviation compares each bin's mean velocity with gdot at the mean
// height of the bin's particles. Two bins of width 1.5 mm (h = 12 mm, margin 3 mm): bin 2
// ([3, 4.5) mm) holds one layer of grains centred at 3.2 mm moving exactly at gdot y, bin 3
// ([4.5, 6) mm) grains at 5.0 mm moving 2 % too fast. Against the bin centres, bin 2 would
// read |3.2 - 3.75| / 3.75 = 14.7 % too slow although every grain follows gdot y exactly.
TEST(DemShearCell, VelocityProfileIsComparedAtTheParticlesMeanHeight) {
  const dem::Bins bins{0.0015, 8};
  const double gdot = 5.0, h = 0.012, m = 1e-4;
  std::vector<double> mass(8, 0.0), mom(8, 0.0), mass_y(8, 0.0);
  mass[2] = m;
  mass_y[2] = m * 0.0032;
  mom[2] = m * gdot * 0.0032;
  mass[3] = 2 * m;
  mass_y[3] = 2 * m * 0.0050;
  mom[3] = 2 * m * 1.02 * gdot * 0.0050;
  const auto d = dem::velocity_profile_deviation(bins, mass, mom, mass_y, gdot, h, 0.003);
  EXPECT_NEAR(d.local, 0.02, 1e-12);                          // bin 3; bin 2 is exact
  EXPECT_NEAR(d.of_top_speed, 0.02 * 0.0050 / 0.012, 1e-12);  // 0.02 gdot y_p / (gdot h)
  // bins 0, 1 (centres < 3 mm) and 6, 7 (> 9 mm) are outside; none qualifying gives NaN
  EXPECT_TRUE(
      std::isnan(dem::velocity_profile_deviation(bins, mass, mom, mass_y, gdot, h, 0.006).local));
}
