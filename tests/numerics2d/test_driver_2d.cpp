// The case driver (run_transient_2d) on one rank.
//
// * x-uniform start under simple shear, u = (gdot y, 0), which cannot change an x-uniform field:
//     dc/dt + d/dy[S gdot c (1 - c)] = d/dy(D dc/dy), zero flux at y = 0, h,
//   so every column must reproduce the 1D solver's solution (numerics/continuum_1d.hpp, same
//   cells in y) to solver tolerance, for mean and local pressure, with and without P_crit.
// * mass: the integral of c is conserved to 1e-12 relative for a sheared patch (periodic) and for
//   a lateral half fill in a walled box stirred by a cellular flow.
// * bounds: a sharp patch (c = 1 in a mixed bed) sheared and segregating stays in [0, 1] (to the
//   integrator's tolerance), and so does the lateral fill.

#include <gtest/gtest.h>

#include "segmix/numerics/continuum_1d.hpp"
#include "segmix/numerics2d/continuum_2d.hpp"
#include "support_2d.hpp"

using namespace segmix;

TEST(Driver2D, XUniformStartReproducesThe1DSolution) {
  for (std::vector<std::string> extra :
       {std::vector<std::string>{"model.pressure=mean"},
        {"model.pressure=local"},
        {"model.pressure=local", "model.p_crit_lithostatic=1.5"}}) {
    std::vector<std::string> common{
        "numerics.cells=40",     "initial.kind=rising_top", "flow.shear_rate=25", "run.t_end=4",
        "run.output_interval=1", "numerics.rtol=1e-10",     "numerics.atol=1e-12"};
    common.insert(common.end(), extra.begin(), extra.end());
    const auto one = numerics::run_transient_case(test2d::make_case_1d(common));
    auto two_o = common;
    two_o.push_back("numerics.cells_x=6");
    const auto two = numerics2d::run_transient_2d(test2d::make_case_2d(two_o), PETSC_COMM_WORLD);
    ASSERT_FALSE(two.failure) << *two.failure;
    ASSERT_EQ(one.times.size(), two.times.size());
    for (std::size_t k = 0; k < one.times.size(); ++k) {
      EXPECT_NEAR(one.yR[k], two.yR[k], 2e-8) << "t = " << one.times[k] << " " << extra.back();
    }
    const auto& c1 = one.c.back();
    double worst = 0.0, spread = 0.0;
    for (long j = 0; j < two.grid.ny; ++j) {
      for (long i = 0; i < two.grid.nx; ++i) {
        const double v = two.c_final[static_cast<std::size_t>(j * two.grid.nx + i)];
        worst = std::max(worst, std::fabs(v - c1[static_cast<std::size_t>(j)]));
        spread =
            std::max(spread, std::fabs(v - two.c_final[static_cast<std::size_t>(j * two.grid.nx)]));
      }
    }
    EXPECT_LT(worst, 1e-7) << extra.back();
    // Shear moves x-uniform data exactly; only the ILU preconditioner (not x-invariant in
    // PETSc's natural ordering) puts differences into the Newton corrections, within tolerance.
    EXPECT_LT(spread, 1e-9) << "shear changed an x-uniform field, " << extra.back();
  }
}

TEST(Driver2D, ConservesMassAndStaysBounded) {
  const std::vector<std::vector<std::string>> runs{
      {"initial.kind=patch", "initial.patch_width=0.02", "initial.patch_height=0.008",
       "numerics.cells=24", "numerics.cells_x=48", "run.t_end=2", "run.output_interval=0.5",
       "flow.shear_rate=25"},
      {"initial.kind=lateral_half", "numerics.x_boundary=walled", "velocity.kind=cellular",
       "velocity.speed=0.05", "numerics.cells=20", "numerics.cells_x=40", "run.t_end=2",
       "run.output_interval=0.5"}};
  for (const auto& o : runs) {
    const auto r = numerics2d::run_transient_2d(test2d::make_case_2d(o), PETSC_COMM_WORLD);
    ASSERT_FALSE(r.failure) << *r.failure;
    EXPECT_LT(r.mass_drift, 1e-12) << o.front();
    EXPECT_GT(r.c_min, -1e-6) << o.front();
    EXPECT_LT(r.c_max, 1.0 + 1e-6) << o.front();
    EXPECT_GT(r.yR.back(), r.yR.front() + 1e-3) << o.front() << ": the rising species rises";
  }
}
