// The two implementations of pass A (src/dem/detail/pair_force_passes.hpp): the AVX-512 kernel
// against the scalar one on the pair list of a sheared bed, entry by entry.
//
//   F_ij = contact_force(delta, n, v_ij, m_eff) with its tangential spring beta_ij advanced by dt,
//   and the stored n x F_t (docs/dem.md section 1),
//
// and each contact's force and arm added to the two particles' fixed-point sums
// (q = round(2^40 x); i: +F, +arm; j: -F, +arm; j's to its cross sums from `cross_from` on).
//
// Checked: (1) every entry's force, arm and spring agree with the scalar kernel's to within a
// few roundings, relative to the largest force of the bed (the two evaluate the same formulas
// in another order and with fused multiply-adds, so not bitwise); the same set of entries is in
// contact; (2) the AVX-512 result does not depend on how the rows are split into ranges (what a
// thread team does), bitwise; (3) in both kernels, each particle's sums (own plus cross) are
// exactly the sums of its entries' stored forces in force units, wherever the cross rows begin;
// (4) the cross sums' storage (LazyZeroArray) reads zero until written, and its copies and
// moves keep exactly what was written.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>
#include <vector>

#include "detail/pair_force_passes.hpp"
#include "segmix/dem/lazy_zero_array.hpp"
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
  void scalar(NeighbourList& l, std::int64_t begin, std::int64_t end,
              std::int64_t cross_from = -1) const {
    detail::scalar_pair_forces(c, e.params().dt, box, e.particles(), l, begin, end,
                               {cross_from < 0 ? n : cross_from, true});
  }
  void avx512(NeighbourList& l, std::int64_t begin, std::int64_t end,
              std::int64_t cross_from = -1) const {
    detail::avx512_pair_forces(c, e.params().dt, box, e.particles(), l, begin, end,
                               {cross_from < 0 ? n : cross_from, true});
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

// Each particle's fixed-point sums, own and cross together, against the sums of the stored
// pair forces of the entries that name it (its own: +F, +arm; those naming it: -F, +arm),
// each in force units: equal, exactly. Returns the number of particles with cross sums.
int expect_sums_are_the_stored_forces(const NeighbourList& l, std::int64_t n) {
  std::vector<std::int64_t> want(6 * static_cast<std::size_t>(n), 0);
  for (std::int64_t i = 0; i < n; ++i)
    for (std::int64_t k = l.offset[i]; k < l.offset[i + 1]; ++k) {
      const PairForce& f = l.pair[static_cast<std::size_t>(k)];
      const double v[6] = {f.force.x, f.force.y, f.force.z, f.arm.x, f.arm.y, f.arm.z};
      const auto j = static_cast<std::size_t>(l.neighbour[static_cast<std::size_t>(k)]);
      for (int c = 0; c < 6; ++c) {
        const std::int64_t q = to_force_units(v[c]);
        want[6 * static_cast<std::size_t>(i) + c] += q;
        want[6 * j + c] += c < 3 ? -q : q;
      }
    }
  int crossed = 0;
  for (std::size_t r = 0; r < static_cast<std::size_t>(n); ++r) {
    crossed += l.crossed[r];
    for (std::size_t c = 0; c < 6; ++c)
      EXPECT_EQ(l.sums[6 * r + c] + l.cross[6 * r + c], want[6 * r + c]) << r << " " << c;
  }
  return crossed;
}

TEST(DemPairKernels, SumsAreTheStoredForcesWhereverTheCrossRowsBegin) {
  const PassA pass;
  const std::int64_t n = pass.n;
  for (std::int64_t cut : {n, n / 2, std::int64_t{0}}) {
    NeighbourList l = pass.e.neighbours();
    pass.scalar(l, 0, n, cut);
    const int crossed = expect_sums_are_the_stored_forces(l, n);
    if (cut == n) {
      EXPECT_EQ(crossed, 0);
    } else {
      EXPECT_GT(crossed, 0) << cut;
    }
    if (detail::avx512_pair_forces_available()) {
      NeighbourList v = pass.e.neighbours();
      pass.avx512(v, 0, n, cut);
      EXPECT_EQ(expect_sums_are_the_stored_forces(v, n), crossed) << cut;
    }
  }
}

TEST(DemLazyZeroArray, ReadsZeroUntilWrittenAndCopiesKeepTheWrites) {
  constexpr std::size_t n = 6 * 100000;  // the cross sums of a 100k cell
  LazyZeroArray a;
  a.assign_zeros(n);
  ASSERT_EQ(a.size(), n);
  EXPECT_EQ(std::accumulate(a.data(), a.data() + n, std::int64_t{0}), 0);
  // writes in three pages, one of them the last element
  const std::size_t at[3] = {7, n / 2, n - 1};
  const std::int64_t value[3] = {-(std::int64_t{1} << 62), 12345, 1};
  for (int k = 0; k < 3; ++k) a.data()[at[k]] = value[k];
  const LazyZeroArray copy = a;
  ASSERT_EQ(copy.size(), n);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(copy[at[k]], value[k]);
  std::int64_t written = 0;
  for (const std::int64_t v : value) written += v;
  EXPECT_EQ(std::accumulate(copy.data(), copy.data() + n, std::int64_t{0}), written);
  LazyZeroArray moved = std::move(a);
  EXPECT_EQ(a.size(), 0u);  // NOLINT(bugprone-use-after-move): the moved-from state is defined
  EXPECT_EQ(moved[n / 2], 12345);
  moved.assign_zeros(n);
  EXPECT_EQ(std::accumulate(moved.data(), moved.data() + n, std::int64_t{0}), 0);
  EXPECT_EQ(copy[n - 1], 1);  // the copy owns its own pages
}

}  // namespace
}  // namespace segmix::dem
