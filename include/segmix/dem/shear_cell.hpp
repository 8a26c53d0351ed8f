#pragma once
// ShearCell: the manuscript's planar shear cell (docs/model.md; docs/dem.md section 2) on top of
// the engine: bidisperse particles from a seed, random insertion, settling under gravity and the
// top wall's weight, then shear with the top wall moving at gdot h and the stabilising force,
// with the measurements (docs/dem.md section 4) sampled on a fixed step schedule (so a restarted
// run samples at exactly the same steps as an uninterrupted one).
//
//   Settling, in two stages: (1) the particles settle under gravity with the top wall held at
//   the fill height; (2) the wall is placed at rest on the highest particle and released with
//   its full weight (with a drag on the wall's vertical motion while settling only), and the
//   bed settles again. Dropping a wall of mass M = P l w / g from the
//   fill height instead would hit the bed at ~0.7 m/s; at P = 20 rho_B g h that impact
//   overlaps particles by more than a quarter of their radius (the wall contact's stiffness
//   is set by the particle's mass, docs/dem.md section 1).
//
//   Walls (dem.wall_roughness): flat frictional planes, or the planes each with a random
//   monolayer of grains glued to it (centres on the plane, projected area fraction
//   dem.wall_grain_coverage, no two overlapping), the engine's wall grains (particles.hpp).
//   The grains are not measured: every per-particle figure is of the free particles.
//
//   Box: periodic in x (l) and z (w); bottom wall fixed at y = 0; top wall of mass
//   M = P l w / g, free in y, translating at U = gdot h_s in x, where h_s is the wall height
//   when shear starts. Stabilising force F_x = k_A P(y) d_i^2/(gdot d_bar) (gdot y - u_x) with
//   P(y) = P + rho_B g (h_s - y), rho_B the bed's measured bulk density at shear start.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "segmix/config/case.hpp"
#include "segmix/dem/engine.hpp"
#include "segmix/dem/measurements.hpp"
#include "segmix/dem/params.hpp"

namespace segmix::io {
class H5Group;
}

namespace segmix::dem {

enum class Phase : std::int32_t { Settling = 0, Shearing = 1, Done = 2 };

/// Generate the particles (species, sizes, densities) and place them at random without
/// overlap in the box 0 <= y <= fill height (returned), in the arrangement of initial.kind.
Particles fill_box(const config::Case& c, const DemParams& d, double& fill_height);

/// The cell's particles: fill_box's, and with dem.wall_roughness = "grains" the wall grains,
/// a random monolayer on each wall (grains counts them): the bottom one centred on y = 0 in
/// the first rows, the top one on y = fill height in the last rows, the free particles lifted
/// by a grain radius and the fill height raised by a grain diameter, so that none overlaps a
/// grain. A grain's mass is kWallGrainMass, so a contact's m_eff is the particle's (as a flat
/// wall's).
Particles fill_cell(const config::Case& c, const DemParams& d, double& fill_height,
                    WallGrains& grains);
inline constexpr double kWallGrainMass = 1e30;  // kg
/// The sampling schedule of a case in steps of dt = t_c / timestep_fraction (from the start of
/// shear): a sample every dem.sample_interval, an output window every run.output_interval (at
/// least one sample), run.t_end of shear. Readers of other engines' frames use the same one.
struct Schedule {
  double dt = 0.0;                // s
  std::int64_t sample_every = 1;  // steps between samples
  std::int64_t output_every = 1;  // steps per output window
  std::int64_t shear_steps = 0;   // steps of the sheared phase
};
Schedule schedule_of(const config::Case& c, const DemParams& d);

/// The profile bins of a case: width dem.bin_width (0 = d_bar / 2) from y = 0, as many as cover
/// 1.15 h (the bed dilates under shear).
Bins profile_bins(const config::Case& c, const DemParams& d);

/// Everything measured, kept in memory (small) so that a checkpoint carries it whole.
struct Measurements {
  Bins bins;
  // time series, one entry per sample (t = sheared time, s)
  std::vector<double> t, yR, wall_y, wall_pressure, bottom_pressure, phi, kinetic_energy, msd;
  // profiles: one row of bins.count per output interval, averaged over its samples (c and ux
  // kEmptyBin where the bin holds no particle volume, or no particle centre: profile_mass 0)
  std::vector<double> profile_t, c, ux, profile_mass, pressure, phi_y;
  // accumulators of the current output window
  std::vector<double> w_vol_rising, w_vol_total, w_mass, w_mom, w_force;
  std::int64_t w_samples = 0;
  // accumulators of the time-averaged velocity profile (samples with t >= fit_start): mass,
  // x-momentum and mass x height of the particles whose centres are in each bin
  std::vector<double> dev_mass, dev_mom, dev_mass_y;
  std::int64_t dev_samples = 0;
  // the MSD_y windows of D_y (measurements.hpp)
  GradientWindows gradient;
  // settling record
  double settle_time = 0.0;              // s
  double settled_bottom_pressure = 0.0;  // Pa, bottom-wall force / (l w) when settled
  double settled_height = 0.0;           // m, top-wall height when settled

  /// Every field, to / from the checkpoint group `g` (read: config::InputError if one is
  /// missing, of other units or of a length that does not fit the bins and samples).
  void write_checkpoint(const io::H5Group& g) const;
  static Measurements read_checkpoint(const io::H5Group& g);
};

/// Summary numbers of a run (the --json object).
struct Summary {
  std::size_t particles = 0;     // the free particles (the bed, without wall grains)
  WallGrains wall_grains;        // the glued grains of rough walls (dem.wall_roughness)
  std::int64_t steps = 0;        // all steps (settling + shear)
  std::int64_t shear_steps = 0;  // steps of the sheared phase
  double D_z = 0.0, C_D = 0.0;   // m^2/s, -
  // gradient-direction diffusivity from the MSD_y windows in the fit window, its standard
  // error, C_D_y = D_y / (gdot d_bar^2), and the windows it is the mean of
  double D_y = 0.0, D_y_error = 0.0, C_D_y = 0.0;  // m^2/s, m^2/s, -
  std::size_t D_y_windows = 0;
  // D_y through the bed: each band's over the band windows in the fit window (bottom first),
  // at the bands' mean centre heights; empty, and D_y_band_windows 0, without such a window
  std::vector<double> D_y_band, D_y_band_error, D_y_band_y;  // m^2/s, m^2/s, m
  std::size_t D_y_band_windows = 0;
  double yR_final = 0.0;  // -
  double phi = 0.0;       // -, mean over the sheared phase
  double rho_B = 0.0;     // kg/m^3, phi * rho_bar (measured)
  double height = 0.0;    // m, mean top-wall height while shearing
  // Deviation of the time-averaged profile from the imposed one over the interior (bins at
  // least d_bar from either wall), bin by bin at the mean height y_p of the particles in the
  // bin: max |u - gdot y_p| / (gdot h), and max |u - gdot y_p| / (gdot y_p).
  double velocity_profile_max_dev = 0.0;        // -
  double velocity_profile_max_dev_local = 0.0;  // -
  // the contacts at the end of the run: how many, and their overlap delta / min(r_i, r_j),
  // mean and largest (how soft the grains are at this pressure; Engine::contact_overlaps)
  std::size_t contacts = 0;
  double contact_overlap_mean = 0.0;              // -
  double contact_overlap_max = 0.0;               // -
  double top_wall_pressure_mean = 0.0;            // Pa
  double bottom_pressure_mean = 0.0;              // Pa
  double settle_time = 0.0;                       // s
  double settled_bottom_pressure = 0.0;           // Pa
  double settled_expected_bottom_pressure = 0.0;  // Pa, P + rho_B g h at settling
  std::vector<double> profile_y;                  // m, bin centres
  std::vector<double> profile_y_particles;  // m, mass-weighted mean height of the bin's particles
  std::vector<double> profile_ux;           // m/s, time-averaged u_x (t >= fit_start), kEmptyBin
                                            // where no particle was (y_particles: the centre)
};

class ShearCell {
 public:
  /// Fill the box and set up the engine (no step taken). Throws InputError-free
  /// std::invalid_argument only for internal misuse; case validation happens before.
  ShearCell(const config::Case& c, const DemParams& d);
  /// The cell of (c, d) built from a checkpoint's root group (restore_shear_cell in
  /// checkpoint.hpp), without a fill. Throws config::InputError as read_checkpoint.
  ShearCell(const config::Case& c, const DemParams& d, const io::H5Group& checkpoint);

  Engine& engine() noexcept { return engine_; }
  const Engine& engine() const noexcept { return engine_; }
  const Measurements& measurements() const noexcept { return meas_; }
  Measurements& measurements() noexcept { return meas_; }
  Phase phase() const noexcept { return phase_; }

  /// One time step plus the phase logic and the sampling schedule.
  void step() { advance(1); }
  /// Up to max_steps steps, stopping early at the next event of the schedule (settling check,
  /// sample, output window, end of the run), so the engine runs them as one block: the same
  /// trajectory and measurements as that many step() calls. Returns the steps taken.
  std::int64_t advance(std::int64_t max_steps);
  bool done() const noexcept { return phase_ == Phase::Done; }

  /// Sheared time (s), 0 while settling.
  double sheared_time() const;
  /// Total steps the run will take from now on (estimate while settling).
  double progress_fraction() const;
  std::int64_t shear_steps_total() const noexcept { return shear_steps_total_; }
  std::int64_t shear_start_step() const noexcept { return shear_start_step_; }

  Summary summary() const;

  /// Write the whole state to the checkpoint root `root` (docs/dem.md section 5): the
  /// engine's groups, /shear_cell (phase, shear start, the bed at shear start, settling
  /// stage) and /measurements.
  void write_checkpoint(const io::H5Group& root) const;
  /// Replace the state by the one write_checkpoint wrote (the case and [dem] parameters, and
  /// so the schedule, stay this cell's: a longer run.t_end continues a finished run). Throws
  /// config::InputError naming the file and the dataset, leaving the cell as it was.
  void read_checkpoint(const io::H5Group& root);

 private:
  ShearCell(const config::Case& c, const DemParams& d, Particles particles, double fill_height,
            bool fill);
  void check_settled();
  void start_shear();
  void sample();
  void flush_window();
  void recompute_totals();
  /// The free particles' rows (the wall grains' excluded).
  Rows free_rows() const { return engine_.free_rows(); }
  double area() const { return length_ * width_; }

  config::Case case_;
  DemParams dem_;
  double length_, width_;
  double fill_height_ = 0.0;
  WallGrains fill_grains_;  // the wall grains fill_cell placed (the engine holds them after)
  Engine engine_;
  Measurements meas_;
  Phase phase_ = Phase::Settling;
  std::int64_t shear_start_step_ = -1;
  std::int64_t shear_steps_total_ = 0;
  std::int64_t sample_every_ = 1, output_every_ = 1, settle_check_every_ = 1;
  double h_shear_ = 0.0;
  double rho_B_ = 0.0;
  std::int32_t settle_stage_ = 0;  // 0: wall held above the bed; 1: wall resting on it
  double release_time_ = 0.0;      // s, when the wall was lowered onto the bed
  double particle_volume_ = 0.0, particle_mass_ = 0.0;
  std::array<std::vector<double>, 6> scratch_;
};

/// Engine parameters for a case (dt = t_c / timestep_fraction, skin = skin * d_bar, ...).
EngineParams engine_params(const config::Case& c, const DemParams& d);

}  // namespace segmix::dem
