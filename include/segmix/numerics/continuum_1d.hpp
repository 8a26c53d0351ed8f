#pragma once
// Drivers of the 1D continuum model: turn a validated case into the finite-volume operator and
// run the steady solve or a transient. No I/O here; the CLI writes what these return.
//
//   dc/dt + d/dy[S(y) gdot c (1 - c)] = d/dy(D dc/dy),  0 < y < h,
//   S gdot c (1 - c) - D dc/dy = 0 at y = 0 and y = h,
//   c(y, 0) from [initial] (mixed, rising_top, rising_bottom or a profile file).

#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "segmix/config/case.hpp"
#include "segmix/numerics/cvode_bdf.hpp"
#include "segmix/numerics/segregation_diffusion_1d.hpp"
#include "segmix/numerics/steady_newton.hpp"

namespace segmix::numerics {

Grid1D grid_of(const config::Case& c);
physics::SegregationField segregation_field_of(const config::Case& c);
SegregationDiffusion1D operator_of(const config::Case& c);
/// Initial cell values from [initial] (reads initial.file for kind "profile": InputError).
std::vector<double> initial_profile(const config::Case& c, const Grid1D& grid);

/// yR_f of E1 at the mid-height pressure (the manuscript's analytic prediction for this case):
/// lam from S(P_bar) (0 when a cutoff removes segregation), mean concentration initial.c0.
double analytic_mean_pressure_yR(const config::Case& c);

struct SteadyOutcome {
  Grid1D grid;
  std::vector<double> c;
  double yR = 0.0;
  int newton_iterations = 0;
  double residual = 0.0;
};
/// The checks solve_steady_case makes before solving (InputError): initial.kind is not a
/// profile, the derived scales are finite and positive, the arrays fit the machine's memory.
void check_steady_case(const config::Case& c);
/// Steady profile by Newton (steady_newton.hpp). Throws std::runtime_error if it fails, and
/// InputError when its arrays exceed the machine's memory (config/resources.hpp).
SteadyOutcome solve_steady_case(const config::Case& c);

struct TransientOutcome {
  Grid1D grid;
  std::vector<double> times;           // s, output times (t = 0 first)
  std::vector<std::vector<double>> c;  // profiles at `times`; empty with an observer
  std::vector<double> yR;              // yR at `times`
  double mass_drift = 0.0;             // max |M(t) - M(0)| / M(0)
  std::optional<double> t_steady;      // s, see steady_time()
  CvodeStats stats;
  std::optional<std::string> failure;  // set when CVODE failed; the data up to then is kept
  bool stopped = false;                // the StopCheck asked to stop after the last output time
};

/// Asked after each output time whether to stop there (a SIGTERM arrived, io/interrupt.hpp): the
/// run then ends with the outputs so far and `stopped` set.
using StopCheck = std::function<bool()>;

/// Called after each output time with (t, c); lets the CLI stream rows to disk as they come
/// (the profiles are then not kept in TransientOutcome::c).
using OutputObserver = std::function<void(double, std::span<const double>)>;

/// Integrate from the case's initial condition to run.t_end, reporting every
/// run.output_interval. A CVODE failure is returned in `failure`, not thrown. A run whose
/// arrays exceed the machine's memory is refused first (InputError, config/resources.hpp).
TransientOutcome run_transient_case(const config::Case& c, const OutputObserver& observer = {},
                                    const StopCheck& stop = {});
/// The same from the given initial cell values (one per cell of grid_of(c)), e.g. a profile
/// measured in a DEM run; [initial] is not read.
TransientOutcome run_transient_case(const config::Case& c, std::vector<double> initial,
                                    const OutputObserver& observer = {},
                                    const StopCheck& stop = {});

/// First output time after which yR stays within 1 % of its final value (absolute floor 1e-3,
/// 0.1 % of the metric's full scale, so that a mixed end state, yR_f ~ 0, has a settling time).
std::optional<double> steady_time(std::span<const double> times, std::span<const double> yR);

}  // namespace segmix::numerics
