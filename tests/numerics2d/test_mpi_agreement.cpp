// 1 and 2 MPI ranks give the same fields to solver tolerance (run under mpirun -n 2).
//
//   dc/dt + div(u c) + d/dy[S(y) gdot c (1 - c)] = div(D grad c), zero flux at y = 0, h,
//   (a) a patch, c = 1 in a mixed bed, under simple shear, x periodic, local pressure;
//   (b) a lateral half fill in a walled box stirred by a cellular flow.
// Every rank solves on PETSC_COMM_WORLD (the DMDA splits the grid between the ranks), then
// rank 0 solves the same case alone on PETSC_COMM_SELF; the gathered fields must agree to
// 1e-6 (rtol = 1e-8: the two runs differ only by their preconditioners, ILU(0) on one rank,
// block Jacobi/ILU(0) on two, which change the Krylov iterates within the solver tolerance).

#include <gtest/gtest.h>

#include "segmix/numerics2d/continuum_2d.hpp"
#include "support_2d.hpp"

using namespace segmix;

namespace {

void expect_agreement(const std::vector<std::string>& overrides) {
  int size = 0, rank = 0;
  MPI_Comm_size(PETSC_COMM_WORLD, &size);
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  ASSERT_EQ(size, 2) << "run this test with mpirun -n 2";
  auto o = overrides;
  o.insert(o.end(), {"numerics.rtol=1e-8", "numerics.atol=1e-10"});
  const auto c = test2d::make_case_2d(o);
  const auto parallel = numerics2d::run_transient_2d(c, PETSC_COMM_WORLD);
  EXPECT_EQ(parallel.ranks, 2);
  if (rank != 0) return;
  const auto serial = numerics2d::run_transient_2d(c, PETSC_COMM_SELF);
  ASSERT_FALSE(parallel.failure || serial.failure);
  ASSERT_EQ(serial.c_final.size(), parallel.c_final.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < serial.c_final.size(); ++k) {
    worst = std::max(worst, std::fabs(serial.c_final[k] - parallel.c_final[k]));
  }
  ::testing::Test::RecordProperty("max_abs_difference", std::to_string(worst));
  EXPECT_LT(worst, 1e-6);
  for (std::size_t k = 0; k < serial.yR.size(); ++k)
    EXPECT_NEAR(serial.yR[k], parallel.yR[k], 1e-7);
  EXPECT_LT(parallel.mass_drift, 1e-12);
}

}  // namespace

TEST(MpiAgreement, ShearedPatchPeriodic) {
  expect_agreement({"initial.kind=patch", "initial.patch_width=0.02", "initial.patch_height=0.008",
                    "model.pressure=local", "flow.shear_rate=25", "numerics.cells=24",
                    "numerics.cells_x=48", "run.t_end=1", "run.output_interval=0.25"});
}

TEST(MpiAgreement, LateralHalfWalledCellular) {
  expect_agreement({"initial.kind=lateral_half", "numerics.x_boundary=walled",
                    "velocity.kind=cellular", "velocity.speed=0.05", "numerics.cells=20",
                    "numerics.cells_x=40", "run.t_end=1", "run.output_interval=0.25"});
}
