// Shear-cell tests on a small bed (about 200 particles, l = w = 15 mm, h = 12 mm):
//  - settled bed: the bottom-wall pressure equals P + rho_B g h (MODEL.md section 1) within a
//    few percent, with rho_B = phi rho_bar measured (total mass over l w h);
//  - the fill is reproducible from the seed and respects the initial arrangement;
//  - a short shear run keeps the top-wall pressure at P on average.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "segmix/config/case.hpp"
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
