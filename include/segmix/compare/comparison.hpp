#pragma once
// The continuum model held against DEM runs of the same case.
//
// From the DEM runs (one or several seeds of one case): the bed they had (mean top-wall
// height h, solid fraction phi, rho_B = phi rho_bar), D_z and C_D = D_z/(gdot d_bar^2), the
// concentration profile of the first output window (the start of shear), yR(t), and its
// relaxation yR(t) = a + (b - a) exp(-t/tau) (compare/statistics.hpp). The plateau window is
// [4 tau, t_end] unless given; over it the DEM's yR_f (block-averaged) and its profile c(y)
// (the mean of the output windows inside it) are formed, each with a standard error: from the
// blocks of one run, or, with several runs, from their scatter (the larger of the two).
//
// The continuum side (numerics/continuum_1d.hpp) is run on the DEM's bed: h and phi as
// measured, the overburden P the DEM imposed (Pa), the case's closures, from the DEM's initial
// profile (interpolated onto the cells, rescaled to the run's mean concentration), to the
// DEM's last sample time; and its steady profile. Twice: with the case's C_D, and with the
// DEM's measured C_D. Each curve is compared with the DEM:
//   profile:  RMS and max over the bins inside the bed of |c_cont - c_DEM| (continuum cell
//             values averaged over each bin)
//   yR_f:     (yR_f,cont - yR_f,DEM) / yR_f,DEM, significant when |difference| > 2 sigma_DEM
//   yR(t):    RMS of yR_cont(t) - yR_DEM(t) over the DEM's samples; tau_DEM / tau_cont
//   interior: the same index over the bins at least one largest nominal diameter a (d_L, or
//             d) from either wall, a <= y <= h - a (physics::segregation_index over the slab
//             the bins cover, so that a uniform c reads 0):
//             the bulk's segregation without the layers a flat wall orders the grains into,
//             which the continuum (zero-flux walls, no layering) does not have. The DEM's from
//             each plateau output window's profile, block-averaged over the windows; the
//             continuum's from its steady profile on the same bins
// and D_z is compared with the case's prediction C_D gdot d_bar^2. D_y, the gradient-direction
// diffusivity the model's diffusion term stands for, is reported beside it where the runs
// measured it (each run's mean over its MSD_y windows, with their standard error).

#include <array>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "segmix/compare/dem_record.hpp"
#include "segmix/compare/statistics.hpp"
#include "segmix/config/case.hpp"
#include "segmix/numerics/grid1d.hpp"

namespace segmix::compare {

struct CompareOptions {
  std::optional<std::pair<double, double>> window;  // s of sheared time; default: detected
  // detected, then settled (unless false: the detected window as it is): the start moves on
  // (half-way to the end each time) while the window's yR drifts by more than twice the
  // drift's error, for a run whose relaxation has a slow second stage that the one-stage fit
  // misses (docs/validation.md section 1)
  bool settled_window = true;
  // s of sheared time over which D_z and D_y are fitted; default: each run's
  // [dem.fit_start, dem.fit_end]
  std::optional<std::pair<double, double>> diffusion_window;
  bool diffusion_on_plateau = false;  // D_z and D_y over the plateau window instead
};

struct ContinuumCurve {
  double C_D = 0.0;                  // -, the closure used
  std::vector<double> yR;            // -, at the DEM's sample times
  std::vector<double> c_steady;      // -, steady profile averaged over each DEM bin
  double yR_f = 0.0;                 // -, of the steady profile
  Relaxation relaxation;             // of yR(t)
  double profile_rms = 0.0;          // -, over the bins inside the bed
  double profile_max = 0.0;          // -
  double yR_f_relative_error = 0.0;  // -, (continuum - DEM) / DEM
  bool yR_f_significant = false;     // |continuum - DEM| > 2 sigma_DEM
  double yR_t_rms = 0.0;             // -, RMS over the samples of yR_cont(t) - yR_DEM(t)
  double yR_f_interior = 0.0;        // -, of the steady profile's interior bins (NaN: none)
  double yR_f_interior_relative_error = 0.0;  // -, (continuum - DEM) / DEM
  bool yR_f_interior_significant = false;     // |continuum - DEM| > 2 sigma_DEM
  double tau_ratio = 0.0;                     // -, tau_DEM / tau_continuum
};

struct Comparison {
  std::vector<std::string> sources;                   // the DEM files
  double height = 0.0, phi = 0.0, rho_B = 0.0;        // the DEM bed (means over the runs)
  double overburden = 0.0;                            // Pa, as the DEM imposed it
  Estimate D_z, C_D;                                  // m^2/s, -
  double D_z_predicted = 0.0;                         // m^2/s, case C_D gdot d_bar^2
  double diffusion_start = 0.0, diffusion_end = 0.0;  // s, the window D_z and D_y are fitted over
  // gradient-direction D_y and C_D_y = D_y/(gdot d_bar^2) over the fit window, when every run
  // holds MSD_y windows there (dem/measurements.hpp); the windows summed over the runs
  bool has_D_y = false;
  Estimate D_y, C_D_y;  // m^2/s, -
  std::size_t D_y_windows = 0;
  // D_y through the bed (dem::fit_gradient_profile), bottom band first, when every run holds
  // at least 2 band windows in the diffusion window: the bands' mean heights (of the first
  // run) and each band's D_y combined over the runs; empty otherwise
  std::vector<double> D_y_band_y;               // m
  std::vector<Estimate> D_y_band;               // m^2/s
  double window_start = 0.0, window_end = 0.0;  // s
  bool window_detected = true;
  // settled_window: the times its start moved on, whether the last window's drift (yR over
  // it, least squares) is within twice its error, that drift and its error
  int window_moves = 0;
  bool window_settled = true;
  double window_drift = 0.0, window_drift_error = 0.0;
  Estimate yR_f;                      // DEM plateau value
  Relaxation relaxation;              // DEM
  double relaxation_times_run = 0.0;  // t_end / tau_DEM
  std::vector<double> t, yR;          // DEM series (mean over the runs)
  // s, with runs of different lengths: the end of the sheared time they all hold, over which
  // their mean series (yR(t), the relaxation, the detected window's start, D_z) is taken; 0
  // when every run is whole. Each run's plateau figures then run from the window's start to
  // its own end (window_ends, per run), unless the window was given.
  double pooled_until = 0.0;
  std::vector<double> window_ends;   // s, per run
  std::vector<double> profile_y;     // m, bin centres
  double bin_width = 0.0;            // m
  std::vector<std::uint8_t> inside;  // bin entirely inside the bed (compared)
  std::vector<double> profile_c, profile_c_error, initial_c;  // DEM plateau and start
  // u_x(y) over the plateau's output windows (m/s), with its standard error; empty when a run
  // holds no u_x profiles (files of the first DEM output)
  std::vector<double> profile_ux, profile_ux_error;
  Estimate plateau_height;  // m, mean top-wall height over the plateau window (blocked error)
  // the interior slab [interior_lo, interior_hi] (m) and its bins (entirely inside it), and
  // the DEM's plateau index over it; NaN with fewer than two such bins
  double interior_lo = 0.0, interior_hi = 0.0;
  std::vector<std::uint8_t> interior;
  Estimate yR_f_interior;
  std::array<ContinuumCurve, 2> continuum;  // [0]: case C_D, [1]: measured C_D
};

/// The factor (>= 1) by which the blocked standard error of the relaxation fit's residuals
/// exceeds their naive one, sqrt(n / n_eff): the fit's tau error assumes independent samples,
/// a DEM's yR(t) is correlated; multiply tau_error by it for the correlated series' error.
double relaxation_correlation_factor(const Comparison& dem);

/// The interior index (see the top of this file) of a continuum profile c on grid g: its cells
/// averaged over each of `dem`'s interior bins. NaN when `dem` has fewer than two.
double continuum_interior_index(const Comparison& dem, const numerics::Grid1D& g,
                                std::span<const double> c);

/// The DEM side of compare_runs (every field but `continuum`), with the same checks.
Comparison measure_runs(const config::Case& c, std::span<const DemRecord> runs,
                        const CompareOptions& options = {});

/// The continuum case on the DEM's bed (h, phi and the overburden in Pa as measured, t_end and
/// the output interval of the DEM's samples) and its initial cells (the DEM's first profile,
/// interpolated and rescaled to initial.c0); InputError when the profile has fewer than two
/// bins inside the bed.
struct BedSetup {
  config::Case c;
  std::vector<double> initial;  // -, one per cell of numerics::grid_of(c)
};
BedSetup continuum_on_bed(const config::Case& c, const Comparison& dem);

/// The continuum's yR (a transient's, at `times`) at the DEM's sample times t. The transient of
/// continuum_on_bed's case samples at the DEM's regular output times; a run extended in stages
/// also sampled at each stage's end, between two of them, where yR is interpolated linearly
/// over the one interval (constant beyond the ends).
std::vector<double> continuum_yR_at(std::span<const double> times, std::span<const double> yR,
                                    std::span<const double> t);

/// The run's stored case (its continuum sections), as compare reads it.
config::Case stored_case(const DemRecord& r);

/// InputError unless `run` has the mixture (kind, diameters, densities) and initial.c0 of `c`.
void check_mixture_matches(const config::Case& c, const config::Case& run, const std::string& file);

/// Combine per-run estimates: the mean, with the larger of the runs' scatter (n >= 2) and the
/// runs' own errors propagated through the mean.
Estimate combine(std::span<const Estimate> e);

/// Compare the case with DEM runs of it. Bad input (a run of another mixture or flow, runs of
/// different lengths, an empty window, a run too short to reach its plateau) throws
/// config::InputError; a failing continuum solve throws std::runtime_error.
Comparison compare_runs(const config::Case& c, std::span<const DemRecord> runs,
                        const CompareOptions& options = {});

}  // namespace segmix::compare
