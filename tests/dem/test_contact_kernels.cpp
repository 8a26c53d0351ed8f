// Unit tests of the pointwise DEM kernels (contact_kernels.hpp) alone: coefficients from
// (t_c, e), exact antisymmetry of the pair kernel, spring rotation and Coulomb truncation.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "segmix/dem/contact_kernels.hpp"

using namespace segmix::dem;

TEST(DemKernels, CoefficientsFollowTheAppendix) {
  const ContactLaw law;  // t_c = 1.25e-4 s, e = 0.8, mu = 0.4
  const ContactCoefficients c = make_coefficients(law);
  const double gamma_n = -std::log(0.8) / 1.25e-4;
  EXPECT_DOUBLE_EQ(c.two_gamma_n, 2.0 * gamma_n);
  EXPECT_DOUBLE_EQ(c.kn_per_mass, std::pow(std::numbers::pi / 1.25e-4, 2) + gamma_n * gamma_n);
  EXPECT_DOUBLE_EQ(c.kt_per_mass, 2.0 / 7.0 * c.kn_per_mass);
  EXPECT_DOUBLE_EQ(c.two_gamma_t, 2.0 * 2.0 / 7.0 * gamma_n);
  EXPECT_DOUBLE_EQ(c.mu, 0.4);
}

TEST(DemKernels, PairKernelIsExactlyAntisymmetric) {
  const ContactCoefficients c = make_coefficients(ContactLaw{});
  const Vec3 n = [] {
    const Vec3 d{0.3, -0.7, 0.2};
    return (1.0 / norm(d)) * d;
  }();
  const Vec3 vi{0.11, -0.02, 0.05}, vj{-0.03, 0.07, 0.01};
  const Vec3 wi{3.0, -1.0, 2.0}, wj{-5.0, 4.0, 0.5};
  const double ri = 1.1e-3, rj = 2.05e-3;
  Vec3 si{1e-6, 2e-6, -3e-6};
  Vec3 sj = -si;
  const double meff = effective_mass(1e-5, 7e-5);
  EXPECT_EQ(meff, effective_mass(7e-5, 1e-5));
  for (int step = 0; step < 5; ++step) {
    const Vec3 vij = contact_velocity(vi, wi, ri, vj, wj, rj, n);
    const Vec3 vji = contact_velocity(vj, wj, rj, vi, wi, ri, -n);
    const ContactForce fi = contact_force(c, 2e-5, n, vij, meff, 3e-6, si);
    const ContactForce fj = contact_force(c, 2e-5, -n, vji, meff, 3e-6, sj);
    EXPECT_EQ(fi.force.x, -fj.force.x);
    EXPECT_EQ(fi.force.y, -fj.force.y);
    EXPECT_EQ(fi.force.z, -fj.force.z);
    EXPECT_EQ(si.x, -sj.x);
    EXPECT_EQ(si.y, -sj.y);
    EXPECT_EQ(si.z, -sj.z);
  }
}

TEST(DemKernels, SpringIsRotatedIntoTheTangentPlaneKeepingItsLength) {
  ContactCoefficients c = make_coefficients(ContactLaw{});
  c.mu = 1e9;  // never slide: isolate the rotation
  const Vec3 n{0.0, 1.0, 0.0};
  Vec3 s{3e-6, 4e-6, 0.0};  // has a normal part: rotated, |s| = 5e-6 kept
  contact_force(c, 1e-5, n, Vec3{}, 1e-5, 1e-6, s);
  EXPECT_NEAR(s.y, 0.0, 1e-20);
  EXPECT_NEAR(norm(s), 5e-6, 1e-18);
}

TEST(DemKernels, SlidingCapsTheForceAndTruncatesTheSpring) {
  const ContactCoefficients c = make_coefficients(ContactLaw{});
  const Vec3 n{0.0, 1.0, 0.0};
  const double meff = 1e-5, delta = 1e-5;
  Vec3 s{1e-3, 0.0, 0.0};  // far beyond the Coulomb limit
  const ContactForce f = contact_force(c, delta, n, Vec3{}, meff, 1e-6, s);
  const double fn = c.kn_per_mass * meff * delta;
  EXPECT_NEAR(norm(f.tangential), 0.4 * fn, 1e-12 * fn);
  EXPECT_LT(f.tangential.x, 0.0);  // opposes the spring
  EXPECT_NEAR(c.kt_per_mass * meff * norm(s), 0.4 * fn, 1e-12 * fn);
  EXPECT_DOUBLE_EQ(f.normal, fn);
}

TEST(DemKernels, StabilisingForceFollowsTheConvention) {
  // A = k_A P d^2 / (gdot d_bar); F = A (gdot y - u)
  const double A = stabilising_coefficient(0.5, 1000.0, 2e-3, 5.0, 3e-3);
  EXPECT_DOUBLE_EQ(A, 0.5 * 1000.0 * 4e-6 / (5.0 * 3e-3));
  EXPECT_DOUBLE_EQ(stabilising_force(A, 5.0, 0.01, 0.02), A * (0.05 - 0.02));
}
