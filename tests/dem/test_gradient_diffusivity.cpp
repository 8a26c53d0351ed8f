// The gradient-direction diffusivity D_y from MSD_y windows (dem/measurements.hpp), on
// synthetic particles whose y is a known random walk, sampled every dt_s:
//
//   y_i(t) = Y_i(t) + eta_i(t) + v_s t,   Y_i a Wiener walk of diffusivity D (dY ~ N(0, 2 D dt_s)),
//   eta_i ~ N(0, sigma^2) drawn afresh at every sample (a motion that does not accumulate, as
//   the ballistic part of a grain's MSD does not), v_s a drift of the species s.
//
// Then MSD_y(t - t_0) = 2 D (t - t_0) + 2 sigma^2 about each species' mean, and a window's
//   D_window = (MSD_y(2 tau) - MSD_y(tau)) / (2 tau) = D
// whatever sigma and v_s; MSD_y(tau) / (2 tau) alone would read D + sigma^2 / tau. The band
// (origins in [h/4, 3h/4]) keeps the grains of the outer quarters out: here the grains that
// start there never move (as if held by a wall), which would halve D_y if they counted. Asserted:
// D_y within 4 of its standard errors of D, that error below 2 % of D, and the windows' bookkeeping
// (contiguous, n samples per lag).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "segmix/dem/measurements.hpp"

using namespace segmix;

namespace {

struct Walk {
  double D = 4e-6;             // m^2/s, inside the band
  double D_outside = 4e-5;     // m^2/s, outer quarters
  double sigma = 4.5e-4;       // m, non-accumulating jitter: sigma^2 ~ D tau at tau = 0.05 s
  double drift_rising = 2e-3;  // m/s, species 1 (species 0 at rest)
  double h = 0.04;             // m, bed height
  double dt_s = 0.01;          // s, sample spacing
};

// Samples `count` samples of `n` particles into `w` and returns them.
dem::GradientWindows run_walk(const Walk& c, std::int64_t lag_samples, int count, int n) {
  std::mt19937_64 rng(20261217);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  dem::Particles p;
  std::vector<double> walk(static_cast<std::size_t>(n)), D(walk.size());
  for (int i = 0; i < n; ++i) {
    const double y = c.h * uniform(rng);
    p.add(0.0, y, 0.0, 1e-3, 2500.0, i % 2, i);
    walk[static_cast<std::size_t>(i)] = y;
    D[static_cast<std::size_t>(i)] = y < 0.25 * c.h || y > 0.75 * c.h ? 0.0 : c.D;
  }
  dem::GradientWindows w;
  w.lag_samples = lag_samples;
  for (int k = 0; k < count; ++k) {
    const double t = k * c.dt_s;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (k > 0) walk[i] += std::sqrt(2.0 * D[i] * c.dt_s) * normal(rng);
      if (D[i] == 0.0) continue;  // held: no jitter, no drift either
      p.y[i] = walk[i] + c.sigma * normal(rng) + (p.species[i] == 1 ? c.drift_rising * t : 0.0);
    }
    w.sample(p, t, c.h);
  }
  return w;
}

}  // namespace

TEST(DemGradientDiffusivity, WindowsRecoverTheWalksDiffusivityDespiteJitterDriftAndBand) {
  const Walk c;
  const std::int64_t n = 5;  // tau = 0.05 s
  const dem::GradientWindows w = run_walk(c, n, 401, 20000);
  // 401 samples: 40 windows of 2 n = 10 samples each, the last closed at sample 400
  ASSERT_EQ(w.t_origin.size(), 40u);
  for (std::size_t k = 0; k < w.t_origin.size(); ++k) {
    EXPECT_NEAR(w.t_lag[k] - w.t_origin[k], n * c.dt_s, 1e-12);
    EXPECT_NEAR(w.t_end[k] - w.t_lag[k], n * c.dt_s, 1e-12);
    if (k > 0) {
      EXPECT_EQ(w.t_origin[k], w.t_end[k - 1]);
    }
  }
  const dem::GradientDiffusivity d = dem::fit_gradient_diffusivity(w, 0.0, 10.0);
  EXPECT_EQ(d.windows, 40u);
  EXPECT_LT(std::abs(d.value - c.D), 4.0 * d.error) << d.value << " +- " << d.error;
  EXPECT_LT(d.error, 0.02 * c.D);
  // the single-lag reading would be biased by sigma^2 / tau ~ D here: the jitter is real
  double single = 0.0;
  for (std::size_t k = 0; k < w.t_origin.size(); ++k)
    single += w.msd_lag[k] / (2.0 * (w.t_lag[k] - w.t_origin[k])) / 40.0;
  EXPECT_GT(single, 1.8 * c.D);
  // the fit window keeps the windows inside it only: [0.1, 1.0] s holds windows 1 .. 9
  EXPECT_EQ(dem::fit_gradient_diffusivity(w, 0.1, 1.0).windows, 9u);
  const dem::GradientDiffusivity none = dem::fit_gradient_diffusivity(w, 5.0, 6.0);
  EXPECT_EQ(none.windows, 0u);
  EXPECT_TRUE(std::isnan(none.value));
}

TEST(DemGradientDiffusivity, BandsResolveADiffusivityThatGrowsWithHeight) {
  const double D = 4e-6, h = 0.08, dt_s = 0.01;
  std::mt19937_64 rng(17);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  dem::Particles p;
  std::vector<double> Di;
  for (int i = 0; i < 40000; ++i) {
    const double y = h * uniform(rng);
    p.add(0.0, y, 0.0, 1e-3, 2500.0, i % 2, i);
    Di.push_back(D * (1.0 + y / h));
  }
  dem::GradientWindows w;
  w.lag_samples = 5;
  for (int k = 0; k < 201; ++k) {
    for (std::size_t i = 0; k > 0 && i < p.size(); ++i)
      p.y[i] += std::sqrt(2.0 * Di[i] * dt_s) * normal(rng);
    w.sample(p, k * dt_s, h);
  }
  ASSERT_EQ(w.band_t_origin.size(), 20u);
  EXPECT_EQ(w.band_lag.size(), 20u * dem::GradientWindows::kBands);
  const dem::GradientProfile prof = dem::fit_gradient_profile(w, 0.0, 10.0);
  ASSERT_EQ(prof.bands.size(), 8u);
  for (int b = 1; b < 7; ++b) {
    const auto& e = prof.bands[static_cast<std::size_t>(b)];
    const double expected = D * (1.0 + (b + 0.5) / 8.0);
    EXPECT_EQ(e.windows, 20u);
    EXPECT_LT(std::abs(e.value - expected), 4.0 * e.error)
        << b << ": " << e.value << " +- " << e.error;
    EXPECT_LT(e.error, 0.03 * expected) << b;
    EXPECT_NEAR(prof.y[static_cast<std::size_t>(b)], (b + 0.5) / 8.0 * h, 1e-12);
  }
}

TEST(DemGradientDiffusivity, SamplesPerLagRoundTheStrainToWholeSamplesAndAtLeastOne) {
  // 2 strain units at gdot 25 1/s are 0.08 s: 8 samples of 0.01 s, 1 frame of 0.25 s
  EXPECT_EQ(dem::GradientWindows::samples_per_lag(2.0, 25.0, 0.01), 8);
  EXPECT_EQ(dem::GradientWindows::samples_per_lag(2.0, 25.0, 0.25), 1);
  EXPECT_EQ(dem::GradientWindows::samples_per_lag(2.0, 5.0, 0.01), 40);
}

TEST(DemGradientDiffusivity, MsdYRemovesEachSpeciesMeanAndCountsTheBandOnly) {
  dem::Particles p;
  // band [1, 3]: particles 0-3 inside, 4 outside
  const double y0[] = {1.0, 2.0, 1.5, 2.5, 0.5};
  for (int i = 0; i < 5; ++i) p.add(0.0, y0[i], 0.0, 0.1, 1.0, i < 2 ? 0 : 1, i);
  p.y = {1.0 + 0.1, 2.0 - 0.1, 1.5 + 1.0 + 0.2, 2.5 + 1.0 - 0.2, 0.5 + 7.0};
  // species 0: dy = +-0.1 about mean 0; species 1: dy = 1 +- 0.2 about mean 1
  EXPECT_NEAR(dem::msd_y(p, 1.0, 3.0), (0.01 + 0.01 + 0.04 + 0.04) / 4.0, 1e-15);
  EXPECT_EQ(dem::msd_y(p, 10.0, 11.0), 0.0);
}
