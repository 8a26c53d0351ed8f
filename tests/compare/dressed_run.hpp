#pragma once
// A "DEM run" that IS the continuum model: a file in segmix's DEM layout (the one
// compare::read_dem_record reads) whose yR(t) and profiles come from the 1D transient of a case,
// so that compare and calibrate can be checked against a known truth.
//
//   yR(t)     the transient's, plus seeded Gaussian noise of sd `yR_noise`, plus (when
//             slow_amplitude > 0) a slow second stage A (1 - exp(-t / T))
//   profiles  1.5 mm bins, windows of 0.1 s (two output intervals), the first ending at 0.1 s;
//             plus seeded Gaussian noise of sd `profile_noise` on each bin's c when it is not 0
//   MSD_z     2 D t, plus seeded Gaussian noise of sd `msd_noise` (m^2) when it is not 0; the
//             stored D_z is then the least-squares slope / 2 over the case's dem.fit window
//             (default 0.1-3 s), as the DEM fits it
//   MSD_y     when D_y_factor > 0: windows of two lags of one sample (origins every 0.1 s),
//             MSD_y = 2 D_y (t - t_0) + b with D_y = D_y_factor D, an offset b = 2 D_y 0.02 s (a
//             ballistic part the two-lag difference cancels), and seeded Gaussian noise of
//             relative sd D_y_noise on each lag's value
//   u_x(y)    when ux_noise > 0: gdot y at the bin centres plus seeded Gaussian noise of sd
//             ux_noise (m/s), in every profile window
//   stages    when stage_ends is not empty: a run stopped and extended at those times (the
//             campaign's restarts), which holds one extra sample and profile row at each, between
//             two regular ones: the sample the mean of its neighbours, the row a copy of the one
//             before; no noise is drawn for them, so every other sample is the unextended run's
//   stored    the resolved case (with its [dem] section), the bed as the case has it

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "segmix/config/case.hpp"
#include "segmix/io/hdf5_writer.hpp"
#include "segmix/numerics/continuum_1d.hpp"

namespace segmix::test_support {

struct DressedRun {
  std::string case_toml;    // continuum sections (the truth's [model] included)
  double yR_noise = 0.003;  // -, sd
  double msd_noise = 0.0;   // m^2, sd; 0: MSD_z = 2 D t exactly
  unsigned long seed = 3;   // of the noise
  double D_y_factor = 0.0;  // -, D_y / D; 0: no MSD_y windows (a run of a segmix before them)
  double D_y_noise = 0.05;  // -, relative sd of each MSD_y value
  double ux_noise = 0.0;    // m/s, sd; 0: no u_x profiles (a file of the first DEM output)
  // a slow second stage added to yR(t): slow_amplitude (1 - exp(-t / slow_time)); 0: none
  double slow_amplitude = 0.0, slow_time = 1.0;  // -, s
  // -, sd of seeded Gaussian noise on c in each profile bin and window; 0: the transient's c
  // exactly (a noise-free plateau profile has an interior index without uncertainty)
  double profile_noise = 0.0;
  std::vector<double> stage_ends{};  // s, off the output times; empty: one uninterrupted run
};

/// The extra sample (the mean of its neighbours) and profile row (a copy of the one before) an
/// extended run holds at each of `stage_ends` (DressedRun).
inline void insert_stage_ends(const std::vector<double>& stage_ends, std::vector<double>& t,
                              std::vector<std::vector<double>*> series, std::vector<double>& pt,
                              std::size_t bins, std::vector<std::vector<double>*> profiles) {
  for (const double end : stage_ends) {
    const auto k = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), end) - t.begin());
    ASSERT_TRUE(k > 0 && k < t.size()) << end;
    for (auto* v : series) v->insert(v->begin() + k, 0.5 * ((*v)[k - 1] + (*v)[k]));
    t.insert(t.begin() + k, end);
    const auto r =
        static_cast<std::size_t>(std::upper_bound(pt.begin(), pt.end(), end) - pt.begin());
    ASSERT_TRUE(r > 0) << end;
    for (auto* v : profiles) {
      if (v->empty()) continue;
      const std::vector<double> before(v->begin() + (r - 1) * bins, v->begin() + r * bins);
      v->insert(v->begin() + r * bins, before.begin(), before.end());
    }
    pt.insert(pt.begin() + r, end);
  }
}

inline void write_continuum_as_dem(const std::filesystem::path& path, const DressedRun& run) {
  auto reader = config::CaseReader::from_string(run.case_toml + "\n[dem]\nseed = 1\n", "synthetic");
  reader.ignore_section("dem");
  const config::Case c = config::parse_case(reader);
  const auto transient = numerics::run_transient_case(c);
  ASSERT_FALSE(transient.failure);
  std::mt19937_64 rng(run.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> yR = transient.yR, msd;
  for (double& v : yR) v += run.yR_noise * noise(rng);
  for (std::size_t k = 0; k < yR.size(); ++k)
    yR[k] += run.slow_amplitude * (1.0 - std::exp(-transient.times[k] / run.slow_time));
  const double D = c.diffusivity();
  for (const double t : transient.times) msd.push_back(2.0 * D * t + run.msd_noise * noise(rng));
  double D_z = D;
  if (run.msd_noise > 0.0) {
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t k = 0; k < transient.times.size(); ++k) {
      const double t = transient.times[k];
      if (t < 0.1 || t > 3.0) continue;  // dem.fit_start, dem.fit_end defaults
      n += 1, sx += t, sy += msd[k], sxx += t * t, sxy += t * msd[k];
    }
    D_z = 0.5 * (n * sxy - sx * sy) / (n * sxx - sx * sx);
  }
  const double bw = 0.0015;
  std::vector<double> y, pt, prof;
  // One bin past the top of the bed, as a DEM's bins reach above its nominal height.
  const int bins = static_cast<int>(std::ceil(c.flow.height / bw)) + 1;
  for (int b = 0; b < bins; ++b) y.push_back((b + 0.5) * bw);
  for (std::size_t k = 2; k < transient.times.size(); k += 2) {  // windows of 0.1 s
    pt.push_back(transient.times[k]);
    for (const double yc : y) {
      double sum = 0.0, len = 0.0;
      for (std::size_t i = 0; i < transient.grid.cells; ++i) {
        const double a = static_cast<double>(i) * transient.grid.dy(), b = a + transient.grid.dy();
        const double w = std::max(0.0, std::min(b, yc + bw / 2) - std::max(a, yc - bw / 2));
        sum += w * transient.c[k][i];
        len += w;
      }
      const double c_bin = len > 0.0 ? sum / len : std::nan("");
      prof.push_back(run.profile_noise > 0.0 ? c_bin + run.profile_noise * noise(rng) : c_bin);
    }
  }
  // (the noise drawn in the order yR, MSD_z, profiles, MSD_y, u_x: one seed, one realisation)
  std::vector<double> t0, t1, t2, m1, m2;
  if (run.D_y_factor > 0.0) {
    const double D_y = run.D_y_factor * D;
    for (std::size_t k = 0; k + 2 < transient.times.size(); k += 2) {
      t0.push_back(transient.times[k]);
      t1.push_back(transient.times[k + 1]);
      t2.push_back(transient.times[k + 2]);
      for (auto [t, m] : {std::pair{t1.back(), &m1}, std::pair{t2.back(), &m2}}) {
        const double exact = 2.0 * D_y * (t - t0.back() + 0.02);
        m->push_back(exact * (1.0 + run.D_y_noise * noise(rng)));
      }
    }
  }
  std::vector<double> ux;
  if (run.ux_noise > 0.0)
    for (std::size_t k = 0; k < pt.size(); ++k)
      for (const double yc : y) ux.push_back(c.flow.shear_rate * yc + run.ux_noise * noise(rng));
  std::vector<double> t = transient.times;
  std::vector<double> wall_y(t.size(), c.flow.height);
  insert_stage_ends(run.stage_ends, t, {&yR, &msd, &wall_y}, pt, y.size(), {&prof, &ux});
  io::H5Writer h5(path);
  h5.write("/series/t", t);
  h5.write("/series/yR", yR);
  h5.write("/series/wall_y", wall_y);
  h5.write("/series/msd_z", msd);
  if (run.D_y_factor > 0.0) {
    h5.write("/msd_y/t_origin", t0);
    h5.write("/msd_y/t_lag", t1);
    h5.write("/msd_y/t_end", t2);
    h5.write("/msd_y/lag", m1);
    h5.write("/msd_y/end", m2);
  }
  h5.write("/profiles/t", pt);
  h5.write("/profiles/y", y);
  h5.write("/profiles/c", prof, {pt.size(), y.size()});
  if (run.ux_noise > 0.0) h5.write("/profiles/u_x", ux, {pt.size(), y.size()});
  h5.attribute("/", "case", c.resolved_toml);  // holds the [dem] section read above
  h5.attribute("/", "height", c.flow.height);
  h5.attribute("/", "phi", c.mixture.phi);
  h5.attribute("/", "rho_B", c.rho_B());
  h5.attribute("/", "D_z", D_z);
  h5.attribute("/", "C_D", D_z / (c.flow.shear_rate * c.mixture.d_bar() * c.mixture.d_bar()));
  h5.attribute("/", "top_wall_pressure_mean", c.overburden());
  h5.attribute("/", "bin_width", bw);
}

}  // namespace segmix::test_support
