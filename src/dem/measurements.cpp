#include "segmix/dem/measurements.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "segmix/physics/segregation_index.hpp"

namespace segmix::dem {

double sphere_slab_volume(double r, double yc, double a, double b) {
  // V = pi * integral_{s0}^{s1} (r^2 - s^2) ds, s measured from the centre, clipped to [-r, r].
  const double s0 = std::max(a - yc, -r);
  const double s1 = std::min(b - yc, r);
  if (s1 <= s0) return 0.0;
  auto F = [r](double s) { return r * r * s - s * s * s / 3.0; };
  return std::numbers::pi * (F(s1) - F(s0));
}

WindowBin window_bin(double vol_rising, double vol_total, double mass, double momentum_x,
                     double samples, double area, double bin_width) {
  return {vol_total > 0.0 ? vol_rising / vol_total : kEmptyBin,
          mass > 0.0 ? momentum_x / mass : kEmptyBin, vol_total / samples / (area * bin_width)};
}

void accumulate_volumes(const Particles& p, const Bins& bins, std::span<double> vol_rising,
                        std::span<double> vol_total, Rows rows) {
  const double w = bins.width;
  rows = rows.clip(p.size());
  for (std::size_t i = rows.begin; i < rows.end; ++i) {
    const double r = p.radius[i], yc = p.y[i];
    const int b0 = std::max(0, static_cast<int>(std::floor((yc - r) / w)));
    const int b1 = std::min(bins.count - 1, static_cast<int>(std::floor((yc + r) / w)));
    for (int b = b0; b <= b1; ++b) {
      const double v = sphere_slab_volume(r, yc, b * w, (b + 1) * w);
      vol_total[b] += v;
      if (p.species[i] == 1) vol_rising[b] += v;
    }
  }
}

void accumulate_velocity(const Particles& p, const Bins& bins, std::span<double> mass,
                         std::span<double> momentum_x, std::span<double> mass_y, Rows rows) {
  rows = rows.clip(p.size());
  for (std::size_t i = rows.begin; i < rows.end; ++i) {
    const int b = static_cast<int>(std::floor(p.y[i] / bins.width));
    if (b < 0 || b >= bins.count) continue;
    mass[b] += p.mass[i];
    momentum_x[b] += p.mass[i] * p.vx[i];
    mass_y[b] += p.mass[i] * p.y[i];
  }
}

void accumulate_plane_forces(const Particles& p, const NeighbourList& nl, const Bins& bins,
                             std::span<double> force_y) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::int64_t k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      // the force the last step applied (zero for a pair not in contact)
      const Vec3 f = nl.pair[static_cast<std::size_t>(k)].force;
      if (f.x == 0.0 && f.y == 0.0 && f.z == 0.0) continue;
      const std::size_t j = static_cast<std::size_t>(nl.neighbour[k]);
      // planes between the two centres carry the y-force on the upper particle from the lower
      const bool i_upper = p.y[i] > p.y[j];
      const double y_lo = i_upper ? p.y[j] : p.y[i], y_hi = i_upper ? p.y[i] : p.y[j];
      const double fy = i_upper ? f.y : -f.y;
      const int b0 = std::max(0, static_cast<int>(std::ceil(y_lo / bins.width - 0.5)));
      const int b1 =
          std::min(bins.count - 1, static_cast<int>(std::floor(y_hi / bins.width - 0.5)));
      for (int b = b0; b <= b1; ++b) force_y[b] += fy;
    }
  }
}

ProfileDeviation velocity_profile_deviation(const Bins& bins, std::span<const double> mass,
                                            std::span<const double> mom,
                                            std::span<const double> mass_y, double gdot, double h,
                                            double margin) {
  ProfileDeviation d;
  bool any = false;
  for (int b = 0; b < bins.count; ++b) {
    const double y = bins.centre(b);
    if (y < margin || y > h - margin || !(mass[b] > 0.0)) continue;
    const double y_p = mass_y[b] / mass[b];
    const double err = std::fabs(mom[b] / mass[b] - gdot * y_p);
    d.of_top_speed = std::max(d.of_top_speed, err / (gdot * h));
    d.local = std::max(d.local, err / (gdot * y_p));
    any = true;
  }
  if (!any) d.of_top_speed = d.local = std::numeric_limits<double>::quiet_NaN();
  return d;
}

double segregation_index(const Bins& bins, std::span<const double> vol_rising,
                         std::span<const double> vol_total, double h) {
  physics::RisingMoments m;
  for (int b = 0; b < bins.count; ++b)
    if (bins.centre(b) < h && vol_total[b] > 0.0)
      m.add(bins.centre(b), vol_rising[b] / vol_total[b]);
  return physics::segregation_index(m, h);
}

double msd_z(const Particles& p, double width, Rows rows) {
  rows = rows.clip(p.size());
  const std::size_t n = rows.end - rows.begin;
  if (rows.end <= rows.begin) return 0.0;
  double mean = 0.0;
  for (std::size_t i = rows.begin; i < rows.end; ++i)
    mean += p.z[i] + p.image_z[i] * width - p.z_origin[i];
  mean /= static_cast<double>(n);
  double s = 0.0;
  for (std::size_t i = rows.begin; i < rows.end; ++i) {
    const double d = p.z[i] + p.image_z[i] * width - p.z_origin[i] - mean;
    s += d * d;
  }
  return s / static_cast<double>(n);
}

double msd_y(const Particles& p, double band_low, double band_high, Rows rows) {
  rows = rows.clip(p.size());
  auto in_band = [&](std::size_t i) {
    return p.y_origin[i] >= band_low && p.y_origin[i] <= band_high;
  };
  double sum[2] = {0.0, 0.0}, count[2] = {0.0, 0.0};
  for (std::size_t i = rows.begin; i < rows.end; ++i) {
    if (!in_band(i)) continue;
    const auto s = static_cast<std::size_t>(p.species[i]);
    sum[s] += p.y[i] - p.y_origin[i];
    count[s] += 1.0;
  }
  if (count[0] + count[1] == 0.0) return 0.0;
  const double mean[2] = {count[0] > 0.0 ? sum[0] / count[0] : 0.0,
                          count[1] > 0.0 ? sum[1] / count[1] : 0.0};
  double ss = 0.0;
  for (std::size_t i = rows.begin; i < rows.end; ++i) {
    if (!in_band(i)) continue;
    const double d = p.y[i] - p.y_origin[i] - mean[static_cast<std::size_t>(p.species[i])];
    ss += d * d;
  }
  return ss / (count[0] + count[1]);
}

std::int64_t GradientWindows::samples_per_lag(double lag_strain, double gdot, double spacing) {
  return std::max<std::int64_t>(1, std::llround(lag_strain / (gdot * spacing)));
}

void GradientWindows::sample(Particles& p, double t, double h, Rows rows) {
  auto bands = [&](std::vector<double>& out) {
    const double hb = open_height / kBands;
    for (int b = 0; b < kBands; ++b) out.push_back(msd_y(p, b * hb, (b + 1) * hb, rows));
  };
  if (position == 2 * lag_samples) {
    t_origin.push_back(open_t_origin);
    t_lag.push_back(open_t_lag);
    t_end.push_back(t);
    msd_lag.push_back(open_msd_lag);
    msd_end.push_back(msd_y(p, band_low, band_high, rows));
    if (open_has_bands) {
      band_t_origin.push_back(open_t_origin);
      band_height.push_back(open_height);
      band_lag.insert(band_lag.end(), open_band_lag.begin(), open_band_lag.end());
      bands(band_end);
    }
    position = 0;
  }
  if (position == 0) {
    p.y_origin = p.y;
    band_low = 0.25 * h;
    band_high = 0.75 * h;
    open_t_origin = t;
    open_height = h;
    open_has_bands = true;
  } else if (position == lag_samples) {
    open_t_lag = t;
    open_msd_lag = msd_y(p, band_low, band_high, rows);
    open_band_lag.clear();
    bands(open_band_lag);
  }
  ++position;
}

namespace {
// Mean of the windows' D and its standard error (0 with one window, NaN with none).
GradientDiffusivity mean_of_windows(const std::vector<double>& d) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (d.empty()) return {nan, nan, 0};
  const double n = static_cast<double>(d.size());
  double mean = 0.0;
  for (const double x : d) mean += x / n;
  double ss = 0.0;
  for (const double x : d) ss += (x - mean) * (x - mean);
  return {mean, d.size() > 1 ? std::sqrt(ss / (n - 1.0) / n) : 0.0, d.size()};
}
}  // namespace

GradientDiffusivity fit_gradient_diffusivity(const GradientWindows& w, double t0, double t1) {
  std::vector<double> d;
  for (std::size_t k = 0; k < w.t_origin.size(); ++k)
    if (w.t_origin[k] >= t0 - 1e-12 && w.t_end[k] <= t1 + 1e-12)
      d.push_back((w.msd_end[k] - w.msd_lag[k]) / (2.0 * (w.t_end[k] - w.t_lag[k])));
  return mean_of_windows(d);
}

GradientProfile fit_gradient_profile(const GradientWindows& w, double t0, double t1) {
  constexpr int nb = GradientWindows::kBands;
  std::vector<std::vector<double>> d(nb);
  double height = 0.0;
  std::size_t windows = 0;
  for (std::size_t k = 0; k < w.band_t_origin.size(); ++k) {
    // the window's lag times: those of the closed window of the same origin
    const auto it = std::lower_bound(w.t_origin.begin(), w.t_origin.end(), w.band_t_origin[k]);
    const auto i = static_cast<std::size_t>(it - w.t_origin.begin());
    if (i >= w.t_origin.size() || w.t_origin[i] < t0 - 1e-12 || w.t_end[i] > t1 + 1e-12) continue;
    const double span = 2.0 * (w.t_end[i] - w.t_lag[i]);
    for (int b = 0; b < nb; ++b) {
      const std::size_t at = k * nb + static_cast<std::size_t>(b);
      d[static_cast<std::size_t>(b)].push_back((w.band_end[at] - w.band_lag[at]) / span);
    }
    height += w.band_height[k];
    ++windows;
  }
  GradientProfile out;
  for (int b = 0; b < nb; ++b) {
    out.bands.push_back(mean_of_windows(d[static_cast<std::size_t>(b)]));
    out.y.push_back(windows ? (b + 0.5) / nb * height / static_cast<double>(windows)
                            : std::numeric_limits<double>::quiet_NaN());
  }
  return out;
}

double fit_diffusivity(std::span<const double> t, std::span<const double> msd, double t0,
                       double t1) {
  double st = 0, sm = 0, stt = 0, stm = 0;
  int n = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k] < t0 - 1e-12 || t[k] > t1 + 1e-12) continue;
    st += t[k];
    sm += msd[k];
    stt += t[k] * t[k];
    stm += t[k] * msd[k];
    ++n;
  }
  if (n < 3) return std::numeric_limits<double>::quiet_NaN();
  const double slope = (n * stm - st * sm) / (n * stt - st * st);
  return 0.5 * slope;
}

}  // namespace segmix::dem
