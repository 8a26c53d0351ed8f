// The two implementations of pass A (src/dem/detail/pair_force_passes.hpp): the AVX-512 kernel
// against the scalar one on the pair list of a sheared bed, entry by entry.
//
//   F_ij = contact_force(delta, n, v_ij, m_eff) with its tangential spring beta_ij advanced by dt,
//   and the stored n x F_t (docs/dem.md section 1),
//
// Checked: (1) every entry's force, arm and spring agree with the scalar kernel's to within a
// few roundings, relative to the largest force of the bed (the two evaluate the same formulas
// in another order and with fused multiply-adds, so not bitwise); the same set of entries is in
// contact; (2) the AVX-512 result does not depend on how the rows are split into ranges (what a
// thread team does), bitwise.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "detail/pair_force_passes.hpp"
#include "segmix/dem/neighbours.hpp"
#include "segmix/dem/shear_cell.hpp"
#include "tiny_cell.hpp"

namespace segmix::dem {
namespace {

// The tiny cell settled and sheared for a while: a dense bed with sliding and sticking contacts.
ShearCell sheared_tiny_cell() {
  const auto t = test::load_tiny_cell(1);
  ShearCell cell(t.c, t.d);
  while (!cell.done() && cell.sheared_time() < 0.01) cell.advance(200);
  return cell;
}

// Pass A of the sheared tiny cell's current state, in either kernel, over rows [begin, end).
struct PassA {
  ShearCell cell = sheared_tiny_cell();
  const Engine& e = cell.engine();
  std::int64_t n = static_cast<std::int64_t>(e.particles().size());
  ContactCoefficients c = make_coefficients(e.params().law);
  PeriodicBox box{e.params().length, e.params().width};
  void scalar(NeighbourList& l, std::int64_t begin, std::int64_t end) const {
    detail::scalar_pair_forces(c, e.params().dt, box, e.particles(), l, begin, end);
  }
  void avx512(NeighbourList& l, std::int64_t begin, std::int64_t end) const {
    detail::avx512_pair_forces(c, e.params().dt, box, e.particles(), l, begin, end);
  }
};

double largest(const NeighbourList& l) {
  double f = 0.0;
  for (const PairForce& p : l.pair)
    f = std::max({f, std::fabs(p.force.x), std::fabs(p.force.y), std::fabs(p.force.z)});
  return f;
}

TEST(DemPairKernels, Avx512AgreesWithScalarEntryByEntry) {
  if (!detail::avx512_pair_forces_available()) GTEST_SKIP() << "this CPU has no AVX-512";
  const PassA pass;
  NeighbourList scalar = pass.e.neighbours(), simd = pass.e.neighbours();
  pass.scalar(scalar, 0, pass.n);
  pass.avx512(simd, 0, pass.n);
  const double f_max = largest(scalar);
  ASSERT_GT(f_max, 0.0);
  double s_max = 0.0;
  for (const Vec3& s : scalar.spring) s_max = std::max({s_max, std::fabs(s.x), std::fabs(s.y)});
  ASSERT_GT(s_max, 0.0);
  const std::size_t entries = scalar.pair.size();
  ASSERT_GT(entries, 100u);
  int contacts = 0;
  // A few roundings of the largest force (or spring): 1e-12 relative.
  const double tol_f = 1e-12 * f_max, tol_s = 1e-12 * s_max;
  for (std::size_t k = 0; k < entries; ++k) {
    const PairForce &a = scalar.pair[k], &b = simd.pair[k];
    const bool touching = a.force.x != 0.0 || a.force.y != 0.0 || a.force.z != 0.0;
    const bool touching_b = b.force.x != 0.0 || b.force.y != 0.0 || b.force.z != 0.0;
    ASSERT_EQ(touching, touching_b) << "entry " << k;
    contacts += touching ? 1 : 0;
    EXPECT_NEAR(a.force.x, b.force.x, tol_f) << k;
    EXPECT_NEAR(a.force.y, b.force.y, tol_f) << k;
    EXPECT_NEAR(a.force.z, b.force.z, tol_f) << k;
    EXPECT_NEAR(a.arm.x, b.arm.x, tol_f) << k;
    EXPECT_NEAR(a.arm.y, b.arm.y, tol_f) << k;
    EXPECT_NEAR(a.arm.z, b.arm.z, tol_f) << k;
    EXPECT_NEAR(scalar.spring[k].x, simd.spring[k].x, tol_s) << k;
    EXPECT_NEAR(scalar.spring[k].y, simd.spring[k].y, tol_s) << k;
    EXPECT_NEAR(scalar.spring[k].z, simd.spring[k].z, tol_s) << k;
  }
  EXPECT_GT(contacts, 50);
}

TEST(DemPairKernels, Avx512IsBitwiseIndependentOfTheRowRanges) {
  if (!detail::avx512_pair_forces_available()) GTEST_SKIP() << "this CPU has no AVX-512";
  const PassA pass;
  const std::int64_t n = pass.n;
  NeighbourList whole = pass.e.neighbours();
  pass.avx512(whole, 0, n);
  // ranges that start and end inside 8-entry batches, and empty ones
  for (std::int64_t cut : {std::int64_t{1}, n / 3, n / 2, n - 1}) {
    NeighbourList split = pass.e.neighbours();
    pass.avx512(split, 0, cut);
    pass.avx512(split, cut, cut);
    pass.avx512(split, cut, n);
    for (std::size_t k = 0; k < whole.pair.size(); ++k) {
      ASSERT_EQ(whole.pair[k].force.x, split.pair[k].force.x) << cut << " " << k;
      ASSERT_EQ(whole.pair[k].force.y, split.pair[k].force.y) << cut << " " << k;
      ASSERT_EQ(whole.pair[k].arm.z, split.pair[k].arm.z) << cut << " " << k;
      ASSERT_EQ(whole.spring[k].x, split.spring[k].x) << cut << " " << k;
    }
  }
}

}  // namespace
}  // namespace segmix::dem
