// Statistics of the comparison (compare/statistics.hpp, compare/least_squares.hpp), against
// answers known in closed form:
//  - least squares recovers the parameters of noise-free data to round-off, and on noisy data
//    its covariance matches the scatter of the estimates over 200 noise realisations;
//  - block averaging of an AR(1) series x_k = rho x_{k-1} + e_k (rho = 0.9) gives the standard
//    error sigma_x sqrt((1 + rho) / ((1 - rho) N)), 4.4 times the naive one, within 15 %;
//  - a residual undefined on one side of the point gets a one-sided derivative; undefined on
//    both, the fit stops and reports that it did not converge;
//  - the relaxation fit recovers a, b, tau of yR = a + (b - a) exp(-t/tau) exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "segmix/compare/least_squares.hpp"
#include "segmix/compare/statistics.hpp"

using namespace segmix::compare;

TEST(CompareLeastSquares, RecoversNoiseFreeParametersAndNoisyCovariance) {
  // y = p0 exp(-p1 x) + p2 on 50 points.
  std::vector<double> x(50);
  for (std::size_t k = 0; k < x.size(); ++k) x[k] = 0.1 * static_cast<double>(k);
  const double truth[3] = {2.0, 0.7, 0.3};
  auto model = [&](const Eigen::VectorXd& p, double xi) {
    return p[0] * std::exp(-p[1] * xi) + p[2];
  };
  std::vector<double> y(x.size());
  auto residuals = [&](const Eigen::VectorXd& p) {
    Eigen::VectorXd r(static_cast<Eigen::Index>(x.size()));
    for (std::size_t k = 0; k < x.size(); ++k)
      r[static_cast<Eigen::Index>(k)] = model(p, x[k]) - y[k];
    return r;
  };
  Eigen::VectorXd p_true(3), p0(3);
  p_true << truth[0], truth[1], truth[2];
  p0 << 1.0, 0.3, 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) y[k] = model(p_true, x[k]);
  const auto exact = levenberg_marquardt(residuals, p0);
  ASSERT_TRUE(exact.converged);
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(exact.p[j], truth[j], 1e-8);

  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.02);
  std::vector<double> p1;
  double reported = 0.0;
  const int realisations = 200;
  for (int r = 0; r < realisations; ++r) {
    for (std::size_t k = 0; k < x.size(); ++k) y[k] = model(p_true, x[k]) + noise(rng);
    const auto fit = levenberg_marquardt(residuals, p0);
    ASSERT_TRUE(fit.converged);
    p1.push_back(fit.p[1]);
    reported += fit.error(1) / realisations;
  }
  double mean = 0.0, ss = 0.0;
  for (const double v : p1) mean += v / realisations;
  for (const double v : p1) ss += (v - mean) * (v - mean);
  const double scatter = std::sqrt(ss / (realisations - 1));
  // The scatter of a standard deviation from 200 samples is 1/sqrt(400) = 5 %: allow 20 %.
  EXPECT_NEAR(reported / scatter, 1.0, 0.2) << "reported " << reported << " scatter " << scatter;
  EXPECT_NEAR(mean, truth[1], 3.0 * scatter / std::sqrt(realisations));
}

// A residual defined on one side of the point only: its derivative is the one-sided difference,
// and the fit stops at the domain's edge. Defined on neither side: no direction to step in, so
// the fit stops there and says it did not converge (it used to reject every step of NaN and
// report convergence).
TEST(CompareLeastSquares, ResidualsUndefinedBesideThePointStopTheFitHonestly) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Eigen::VectorXd p0(1);
  p0 << 1.0;
  auto one_sided = [&](const Eigen::VectorXd& p) {
    Eigen::VectorXd r(2);
    r << p[0] - 3.0, p[0] <= 1.0 ? 0.5 * (p[0] - 1.0) : nan;
    return r;
  };
  const auto edge = levenberg_marquardt(one_sided, p0);
  EXPECT_TRUE(edge.converged);
  EXPECT_EQ(edge.p[0], 1.0);
  ASSERT_EQ(edge.jacobian.rows(), 2);
  EXPECT_NEAR(edge.jacobian(0, 0), 1.0, 1e-8);
  EXPECT_NEAR(edge.jacobian(1, 0), 0.5, 1e-8);
  auto isolated = [&](const Eigen::VectorXd& p) {
    Eigen::VectorXd r(2);
    r << p[0] - 3.0, p[0] == 1.0 ? 0.0 : nan;
    return r;
  };
  const auto stuck = levenberg_marquardt(isolated, p0);
  EXPECT_FALSE(stuck.converged);
  EXPECT_EQ(stuck.p[0], 1.0);
  EXPECT_EQ(stuck.covariance.size(), 0);
}

TEST(CompareBlockAverage, Ar1SeriesGivesTheCorrelatedStandardError) {
  const double rho = 0.9, sigma_e = 1.0;
  const std::size_t n = 1 << 16;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> e(0.0, sigma_e);
  std::vector<double> x(n);
  double prev = 0.0;
  for (auto& v : x) prev = v = rho * prev + e(rng);
  const double sigma_x = sigma_e / std::sqrt(1.0 - rho * rho);
  const double expected = sigma_x * std::sqrt((1.0 + rho) / ((1.0 - rho) * static_cast<double>(n)));
  const Estimate est = block_average(x);
  EXPECT_NEAR(est.error / expected, 1.0, 0.15) << est.error << " vs " << expected;
  EXPECT_NEAR(est.value, 0.0, 4.0 * expected);
  // Independent samples: the blocked error equals the naive one (within its own scatter).
  std::vector<double> iid(4096);
  for (auto& v : iid) v = e(rng);
  EXPECT_NEAR(block_average(iid).error / (sigma_e / std::sqrt(4096.0)), 1.0, 0.25);
}

TEST(CompareRelaxation, FitRecoversPlateauStartAndTime) {
  std::vector<double> t, y;
  for (int k = 0; k <= 600; ++k) {
    t.push_back(0.05 * k);
    y.push_back(0.84 + (0.08 - 0.84) * std::exp(-t.back() / 3.7));
  }
  const Relaxation r = fit_relaxation(t, y);
  ASSERT_TRUE(r.converged);
  EXPECT_NEAR(r.plateau, 0.84, 1e-8);
  EXPECT_NEAR(r.start, 0.08, 1e-8);
  EXPECT_NEAR(r.tau, 3.7, 1e-7);
  // A mixing bed (yR decreasing from a segregated start) is the same fit.
  for (std::size_t k = 0; k < t.size(); ++k) y[k] = 0.02 + (0.95 - 0.02) * std::exp(-t[k] / 1.3);
  const Relaxation m = fit_relaxation(t, y);
  EXPECT_NEAR(m.tau, 1.3, 1e-7);
  EXPECT_NEAR(m.plateau, 0.02, 1e-8);
}
