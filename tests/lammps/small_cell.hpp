#pragma once
// The shear cell of the LAMMPS tests: 219 particles (as the DEM tests' small cell), a 2:1 size
// mixture, 0.2 s of shear; the collision time is 4x the manuscript's so that a LAMMPS run
// (settling + 0.2 s of shear) takes few steps.

namespace segmix::test_support {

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
t_end = 0.2
output_interval = 0.05
[dem]
seed = 3
threads = 1
collision_time = 5.0e-4
)";

}  // namespace segmix::test_support
