// Shear-cell tests on a small bed (about 200 particles, l = w = 15 mm, h = 12 mm):
//  - settled bed: the bottom-wall pressure equals P + rho_B g h (docs/model.md) within a
//    few percent, with rho_B = phi rho_bar measured (total mass over l w h);
//  - the fill is reproducible from the seed and respects the initial arrangement;
//  - a short shear run keeps the top-wall pressure at P on average;
//  - the velocity-profile deviation is taken at the mean height of each bin's particles;
//  - time-step study: the sheared bed's trajectories converge at first order in dt.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "../support/convergence.hpp"
#include "segmix/config/case.hpp"
#include "segmix/dem/measurements.hpp"
#include "segmix/dem/shear_cell.hpp"
#include "small_cell.hpp"

using namespace segmix;

namespace {

using dem::test::kSmallCell;
using dem::test::load;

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

// Time-step study of the sheared bed (dt = t_c / n, n = 20, 40, 80, 160). 24 sheared
// states of the small bed (settled, sheared 5 ms at n = 40, then 16 t_c apart) are each
// advanced T = 16 t_c = 2 ms at every dt from the same positions and velocities (the
// tangential springs start at zero in every copy, so the copies differ only by dt).
// Symplectic Euler is first order: over a fixed horizon the trajectory error is C dt, so the
// RMS distance between the particles' positions at successive levels, ||x(n) - x(2n)||
// (over all particles of the 24 states), halves as dt halves. The order is fitted to the
// three RMS differences (-slope of their log against log(n)) and must lie in [0.8, 1.2]:
// first order, against the half order of an error made of contacts that one level has and
// the next has not (an O(1) difference with a probability O(dt)); both kinds are present.
// The fitted order is a statistic of one realisation of the bed, and the realisation depends
// on the last bits of the build's arithmetic (libm's FMA variants, the sanitizers' code):
// measured with 24 states, 1.023 (Release, either kernel), 0.900 (ASan + UBSan build), 0.854
// (the Release binary under valgrind, whose CPU has no AVX-512); with eight states, as this
// test had before, 0.986 and 0.823, and another pre-shear realisation gave 0.88.
// Why positions, and eight states: the dashpot force jumps at the start of a contact, so
// each contact adds an O(dt) error whose sign depends on where it starts within a step.
// Bed-wide sums (kinetic energy, top-wall height) and the velocities at one instant are
// dominated by a few such events and do not show a clean order (measured: kinetic-energy
// differences 2.5e-11, 7.3e-11, 1.0e-11 J from one state; velocity RMS 1.7e-4, 6.9e-5,
// 5.3e-5 m/s over eight); positions integrate the jumps, and many states average them.
TEST(DemTimeStepStudy, ShearedBedTrajectoriesConvergeAtFirstOrder) {
  auto [c, d] = load(kSmallCell,
                     {"run.t_end=0.005", "run.output_interval=0.005", "dem.settle_tolerance=1e-4"});
  // The states come from the scalar pair kernel, so that they are the same sample on every
  // machine for one build (not across builds: above); the levels run the default kernel (AVX-512
  // where the CPU has it). The sample matters: the observed order is a statistic over a few contact
  // events, and another realisation of the sheared bed (the same pre-shear in the AVX-512 kernel,
  // whose roundings differ) gave 5.07e-8, 2.07e-8, 1.49e-8 m, order 0.88; from the scalar states
  // the two kernels give the same differences to four digits (4.09e-8, 2.02e-8, 1.04e-8 m, order
  // 0.986).
  d.pair_kernel = dem::PairKernel::scalar;
  dem::ShearCell cell(c, d);
  while (!cell.done()) cell.step();
  const std::vector<double> levels{20.0, 40.0, 80.0, 160.0};
  const double tc = d.law.collision_time, horizon = 16.0 * tc;
  std::vector<double> sum_dx2(levels.size() - 1, 0.0);
  constexpr int kStarts = 24;
  dem::Engine sheared = cell.engine();
  const std::size_t count = sheared.particles().size();
  const double l = sheared.params().length, w = sheared.params().width;
  for (int start = 0; start < kStarts; ++start) {
    sheared.run(static_cast<std::int64_t>(std::llround(horizon / sheared.params().dt)));
    // positions at T, indexed by particle id (a rebuild reorders the arrays)
    std::vector<std::vector<std::array<double, 3>>> position(levels.size());
    for (std::size_t lv = 0; lv < levels.size(); ++lv) {
      dem::EngineParams prm = sheared.params();
      prm.dt = tc / levels[lv];
      prm.threads = 1;
      prm.pair_kernel = dem::PairKernel::automatic;
      dem::Engine e(prm, sheared.particles(), sheared.top_wall());
      e.forcing() = sheared.forcing();
      e.run(static_cast<std::int64_t>(std::llround(horizon / prm.dt)));
      const auto& p = e.particles();
      position[lv].resize(count);
      for (std::size_t i = 0; i < count; ++i)
        position[lv][static_cast<std::size_t>(p.id[i])] = {p.x[i], p.y[i], p.z[i]};
    }
    for (std::size_t lv = 0; lv + 1 < levels.size(); ++lv) {
      for (std::size_t i = 0; i < count; ++i) {
        const auto& a = position[lv][i];
        const auto& b = position[lv + 1][i];
        const double dx = a[0] - b[0] - l * std::round((a[0] - b[0]) / l);  // minimum image
        const double dy = a[1] - b[1];
        const double dz = a[2] - b[2] - w * std::round((a[2] - b[2]) / w);
        sum_dx2[lv] += dx * dx + dy * dy + dz * dz;
      }
    }
  }
  std::vector<double> n_coarse, position_rms;
  for (std::size_t lv = 0; lv + 1 < levels.size(); ++lv) {
    n_coarse.push_back(levels[lv]);
    position_rms.push_back(std::sqrt(sum_dx2[lv] / static_cast<double>(count * kStarts)));
  }
  const double order = segmix::test_support::fitted_order(n_coarse, position_rms);
  std::printf("RMS position difference between levels %.3e %.3e %.3e m, observed order %.3f\n",
              position_rms[0], position_rms[1], position_rms[2], order);
  EXPECT_GT(order, 0.8);
  EXPECT_LT(order, 1.2);
}
