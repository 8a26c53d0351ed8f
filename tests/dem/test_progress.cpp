// The progress line of `segmix dem` (include/segmix/dem/run.hpp), a LAMMPS-style thermo line:
//   segmix dem: shearing  step S  t T / T_END s  yR Y  P_top P Pa  phi F  KE/N K J  |  R steps/s
//   M M particle-steps/s  ETA E
// Its physics must be the run's series at the latest sample, printed to six significant
// digits: each number read back from the line equals the series value within 5e-6 relative
// (half a unit in the sixth digit), the step is the engine's, and the rates follow from the
// steps/s given (particle-steps/s = steps/s x N). While settling: step, time and KE/N of the
// current state.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <string>

#include "segmix/config/case.hpp"
#include "segmix/dem/run.hpp"
#include "segmix/dem/shear_cell.hpp"
#include "tiny_cell.hpp"

using namespace segmix;

namespace {

dem::ShearCell make_cell() {
  auto [c, d] = dem::test::load_tiny_cell(1);
  return dem::ShearCell(c, d);
}

void expect_digits(double printed, double value, const char* what) {
  EXPECT_NEAR(printed, value, 5e-6 * std::fabs(value)) << what;
}

}  // namespace

TEST(DemProgress, SettlingLineCarriesStepTimeAndKineticEnergy) {
  dem::ShearCell cell = make_cell();
  for (int k = 0; k < 100; ++k) cell.step();
  const std::string line = dem::progress_line(cell, 0.03, 2000.0);
  const std::regex re(
      R"(segmix dem: settling  step (\d+)  t (\S+) s  KE/N (\S+) J  \|  2000 steps/s  (\S+) M particle-steps/s  ETA -)");
  std::smatch m;
  ASSERT_TRUE(std::regex_match(line, m, re)) << line;
  const auto& e = cell.engine();
  const double n = static_cast<double>(e.particles().size());
  EXPECT_EQ(std::stoll(m[1]), e.steps());
  expect_digits(std::stod(m[2]), e.time(), "t");
  expect_digits(std::stod(m[3]), e.kinetic_energy() / n, "KE/N");
  EXPECT_NEAR(std::stod(m[4]), 2000.0 * n * 1e-6, 1e-3 * 2000.0 * n * 1e-6);
}

TEST(DemProgress, ShearingLineEqualsTheSeriesAtTheLatestSample) {
  dem::ShearCell cell = make_cell();
  while (cell.phase() == dem::Phase::Settling) cell.step();
  // into the shear, past two samples and between them (the line shows the latest sample)
  const auto& ms = cell.measurements();
  while (ms.t.size() < 3) cell.step();
  for (int k = 0; k < 100; ++k) cell.step();
  const std::string line = dem::progress_line(cell, 0.03, 1000.0);
  const std::regex re(
      R"(segmix dem: shearing  step (\d+)  t (\S+) / 0.03 s  yR (\S+)  P_top (\S+) Pa  phi (\S+)  KE/N (\S+) J  \|  1000 steps/s  \S+ M particle-steps/s  ETA (\d+)s)");
  std::smatch m;
  ASSERT_TRUE(std::regex_match(line, m, re)) << line;
  const auto& e = cell.engine();
  const double n = static_cast<double>(e.particles().size());
  EXPECT_EQ(std::stoll(m[1]), e.steps());
  const std::size_t k = ms.t.size() - 1;
  ASSERT_GT(ms.t[k], 0.0);
  expect_digits(std::stod(m[2]), ms.t[k], "t");
  expect_digits(std::stod(m[3]), ms.yR[k], "yR");
  expect_digits(std::stod(m[4]), ms.wall_pressure[k], "P_top");
  expect_digits(std::stod(m[5]), ms.phi[k], "phi");
  expect_digits(std::stod(m[6]), ms.kinetic_energy[k] / n, "KE/N");
  // ETA: the remaining shear steps at 1000 steps/s, rounded to whole seconds
  const double left =
      static_cast<double>(cell.shear_steps_total() - (e.steps() - cell.shear_start_step())) /
      1000.0;
  EXPECT_NEAR(std::stod(m[7]), left, 0.5 + 1e-9);
}
