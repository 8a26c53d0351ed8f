#pragma once
// The small size-mixture shear cell of the DEM tests (about 200 particles, l = w = 15 mm,
// h = 12 mm, P = rho_B g h, gdot = 5 1/s, 0.1 s of shear) and its loader.
#include <string>
#include <vector>

#include "segmix/config/case.hpp"
#include "segmix/dem/params.hpp"

namespace segmix::dem::test {

inline const char* const kSmallCell = R"(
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
  DemParams d;
};

/// A case's TOML with --set overrides, read as the DEM reads it.
inline Loaded load(const std::string& toml, std::vector<std::string> overrides = {}) {
  auto r1 = config::CaseReader::from_string(toml, "test", overrides);
  Loaded out{config::parse_case(r1), {}};
  auto r2 = config::CaseReader::from_string(toml, "test", overrides);
  out.d = parse_dem_params(r2);
  return out;
}

}  // namespace segmix::dem::test
