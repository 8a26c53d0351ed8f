#pragma once
// Measurement kernels of the shear cell (docs/dem.md section 4), free functions on the particle
// state:
//   - volume-based profiles: each sphere's volume is split exactly between horizontal bins
//     (sphere-slab intersection), giving c(y) = V_rising / V_total and phi(y) = V / (l w dy);
//   - mass-weighted streamwise velocity u_x(y) (by particle centre);
//   - vertical normal stress sigma_yy(y) by the plane-crossing (Irving-Kirkwood) rule: the sum
//     of the y-forces of all contacts whose branch vector crosses the plane y, over l w
//     (the kinetic part, of order rho u'^2, is three orders smaller here and left out), with
//     the contact forces the step applied (as the wall pressures are);
//   - yR (docs/model.md) from a c(y) profile, through physics::segregation_index;
//   - MSD_z from unwrapped z, and D_z = slope / 2 of a straight-line fit of MSD_z(t);
//   - MSD_y in windows, and the gradient-direction diffusivity D_y (the one the continuum
//     model's diffusion term stands for; the manuscript measures D_z): a window opens at a
//     sample with the origin y0_i = y_i and the band of the bed's central half,
//     h/4 <= y0_i <= 3 h/4 (so that few of its grains meet a wall within the window); at its
//     n-th and 2n-th samples (times t_1, t_2)
//       MSD_y = mean over the band's grains of (dy_i - <dy>_s)^2,  dy_i = y_i - y0_i,
//     <dy>_s the mean of the grain's species (the segregation drift is not diffusion), and
//       D_y,window = (MSD_y(t_2) - MSD_y(t_1)) / (2 (t_2 - t_1)),
//     which cancels the offset of the short-time (ballistic) part of MSD_y as long as
//     t_1 - t_0 exceeds the velocity correlation time (~ 1/gdot). The next window opens at t_2.
//     D_y is the mean over the windows inside the fit window, its error their standard error
//     (the windows do not overlap, and the increments of two of them are uncorrelated).

#include <cstdint>
#include <span>
#include <vector>

#include "segmix/dem/engine.hpp"

namespace segmix::dem {

/// Volume (m^3) of the part of a sphere (centre height yc, radius r) between y = a and y = b.
double sphere_slab_volume(double r, double yc, double a, double b);

/// Uniform bins of width `width` from y = 0.
struct Bins {
  double width = 0.0;  // m
  int count = 0;       // -
  double centre(int b) const { return (b + 0.5) * width; }
};

/// Value of c and u_x in a profile bin without particles (above the bed): none of them is
/// defined there, and a NaN never leaves segmix. The profiles of phi (c) and of the centred
/// mass (u_x) are 0 exactly there (docs/output.md).
inline constexpr double kEmptyBin = 0.0;

/// The profile values of one bin over an output window, from the window's sums over its
/// `samples` samples: c = V_rising / V and u_x = p_x / m (kEmptyBin where no particle visited),
/// phi = V / (samples l w dy), `area` = l w (m^2).
struct WindowBin {
  double c = 0.0;    // -, volume fraction of the rising species
  double ux = 0.0;   // m/s, mass-weighted streamwise velocity
  double phi = 0.0;  // -, solid fraction
};
WindowBin window_bin(double vol_rising, double vol_total, double mass, double momentum_x,
                     double samples, double area, double bin_width);

/// Add each particle's volume, split between bins, to vol_total and (rising species) to
/// vol_rising. Spans have bins.count entries. Over `rows` (the free particles: not the wall
/// grains, particles.hpp), as every per-particle measurement below.
void accumulate_volumes(const Particles& p, const Bins& bins, std::span<double> vol_rising,
                        std::span<double> vol_total, Rows rows = {});

/// Add mass, streamwise momentum and mass x height by particle centre.
void accumulate_velocity(const Particles& p, const Bins& bins, std::span<double> mass,
                         std::span<double> momentum_x, std::span<double> mass_y, Rows rows = {});

/// Add the plane-crossing contact force (N) through each bin centre plane to `force_y`
/// (divide by l w for the pressure): the pair forces the last step applied (stored in the
/// list's entries by pass A, so nothing is evaluated again), across the planes between the
/// pair's current centres. Every pair, a wall grain's too: its force crosses the planes.
void accumulate_plane_forces(const Particles& p, const NeighbourList& nl, const Bins& bins,
                             std::span<double> force_y);

/// yR = (yR_bar - h/2)/(h/4), yR_bar = sum y c / sum c over bins with centre < h whose total
/// volume is positive (c = vol_rising / vol_total).
double segregation_index(const Bins& bins, std::span<const double> vol_rising,
                         std::span<const double> vol_total, double h);

/// Deviation of a time-averaged velocity profile from u_x = gdot y over the bins whose centre
/// is at least `margin` from either wall (0 and h). Bin b holds mass[b], x-momentum mom[b] and
/// mass x height mass_y[b] of the particles centred in it; it is compared at their mean
/// height y_p = mass_y / mass, where its mean velocity u = mom / mass belongs (near a flat
/// wall the grains stack in layers, and y_p then differs from the bin centre). NaN when no
/// bin qualifies.
struct ProfileDeviation {
  double of_top_speed = 0.0;  // max |u - gdot y_p| / (gdot h)
  double local = 0.0;         // max |u - gdot y_p| / (gdot y_p)
};
ProfileDeviation velocity_profile_deviation(const Bins& bins, std::span<const double> mass,
                                            std::span<const double> mom,
                                            std::span<const double> mass_y, double gdot, double h,
                                            double margin);

/// Mean squared z displacement (m^2) since z_origin, from unwrapped z, after removing the
/// mean displacement (a rigid drift of the bed is not diffusion).
double msd_z(const Particles& p, double width, Rows rows = {});

/// MSD_y (m^2) about each species' mean displacement since y_origin, over the particles whose
/// y_origin lies in [band_low, band_high]; 0 when none does.
double msd_y(const Particles& p, double band_low, double band_high, Rows rows = {});

/// The MSD_y windows of a run (see the top of this file), fed one sample at a time: by the
/// shear cell at its samples, by the readers of other engines at their frames.
struct GradientWindows {
  /// The bed's height at a window's origin in kBands equal bands: each window also takes MSD_y
  /// of the grains whose origin lies in each band, for D_y through the bed (the walls' bands
  /// included: a grain there meets a wall, and the bands show how much that lowers D_y).
  static constexpr int kBands = 8;

  std::int64_t lag_samples = 1;  // n, samples from a window's origin to its first lag
  // the closed windows: origin, first and second lag times (s), MSD_y at the two lags (m^2)
  std::vector<double> t_origin, t_lag, t_end, msd_lag, msd_end;
  // the closed windows with band data (all of them but those of a run restarted from a
  // checkpoint before the bands): origin time (s), bed height at the origin (m), MSD_y of each
  // band at the two lags [windows x kBands] (m^2)
  std::vector<double> band_t_origin, band_height, band_lag, band_end;
  // the open window: samples since its origin (0: none open), band (m), origin and lag
  std::int64_t position = 0;
  double band_low = 0.0, band_high = 0.0;                            // m
  double open_t_origin = 0.0, open_t_lag = 0.0, open_msd_lag = 0.0;  // s, s, m^2
  double open_height = 0.0;                                          // m, bed height at its origin
  bool open_has_bands = true;         // false: opened before a restart from an older checkpoint
  std::vector<double> open_band_lag;  // m^2, [kBands] at its first lag

  /// The samples per lag for a lag of `lag_strain` strain units (gdot t) at shear rate gdot
  /// with samples `spacing` s apart: max(1, round(lag_strain / (gdot spacing))).
  static std::int64_t samples_per_lag(double lag_strain, double gdot, double spacing);

  /// One sample at sheared time t (s) with the bed's height h (m): closes the open window at
  /// its 2n-th sample, opens a window (setting p.y_origin) when none is open, takes MSD_y at
  /// the n-th.
  void sample(Particles& p, double t, double h, Rows rows = {});
};

/// D_y (m^2/s) over the windows with t_0 >= t0 and t_2 <= t1, and its standard error; the
/// number of windows (error 0 with one window, value and error NaN with none).
struct GradientDiffusivity {
  double value = 0.0, error = 0.0;  // m^2/s
  std::size_t windows = 0;
};
GradientDiffusivity fit_gradient_diffusivity(const GradientWindows& w, double t0, double t1);
/// D_y of each band (kBands, bottom first) over the band windows inside [t0, t1], and the
/// bands' mean centre heights (m, (b + 1/2) / kBands of the windows' heights).
struct GradientProfile {
  std::vector<GradientDiffusivity> bands;
  std::vector<double> y;  // m
};
GradientProfile fit_gradient_profile(const GradientWindows& w, double t0, double t1);

/// Least-squares slope of y(t) over t0 <= t <= t1, halved: D = MSD slope / 2 (m^2/s).
/// NaN when fewer than 3 samples lie in the window.
double fit_diffusivity(std::span<const double> t, std::span<const double> msd, double t0,
                       double t1);

}  // namespace segmix::dem
