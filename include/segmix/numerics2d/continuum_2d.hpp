#pragma once
// Driver of the 2D (x-y) continuum model: turn a validated case (numerics.dimension = 2) into
// the distributed finite-volume operator and integrate it with CVODE on PETSc vectors.
//
//   dc/dt + div(u c) + d/dy[S(y) gdot c (1 - c)] = div(D grad c),   0 < x < l, 0 < y < h,
//   S gdot c (1 - c) - D dc/dy = 0 at y = 0, h;  x periodic, or zero flux at x = 0, l (walled),
//   u from [velocity] (default simple shear u = (gdot y, 0)),
//   c(x, y, 0) from [initial]: mixed, rising_top, rising_bottom (as in 1D, x-uniform), patch
//   (c = patch_c in a rectangle, c0 elsewhere) or lateral_half (c = 1 for x < c0 l, 0 beyond).
//
// Collective over `comm`: every rank calls it with the same case. Fields are gathered to rank 0.

#include <mpi.h>

#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "segmix/numerics2d/case_2d.hpp"
#include "segmix/numerics2d/cvode_petsc.hpp"
#include "segmix/numerics2d/grid2d.hpp"
#include "segmix/numerics2d/transport_2d.hpp"
#include "segmix/numerics2d/velocity_field.hpp"

namespace segmix::numerics2d {

Grid2D grid_of(const Case2D& c);
Transport2DParams transport_params_of(const Case2D& c);
/// The case's velocity; reads velocity.file and checks its shape against the grid (InputError).
FaceVelocity velocity_of(const Case2D& c, const Grid2D& grid);
/// Cell average of the initial condition over cell (i, j) (so the discrete mass is exact).
double initial_cell_value(const Case2D& c, const Grid2D& grid, long i, long j);
/// Refuse (InputError) a grid PETSc cannot index, or a run whose arrays on `ranks` ranks exceed
/// the machine's memory (config/resources.hpp). run_transient_2d calls it first.
void check_run_size_2d(const Case2D& c, int ranks);
/// Tolerances ([numerics]) and integrator switches ([solver]) of the case.
CvodePetscOptions cvode_options_of(const Case2D& c);

struct Transient2DOutcome {
  Grid2D grid;
  std::vector<double> times;        // s, output times (t = 0 first)
  std::vector<double> yR;           // segregation index at `times`
  std::vector<double> mass;         // m^2, integral of c over the bed at `times`
  double mass_drift = 0.0;          // max |M(t) - M(0)| / M(0)
  double c_min = 0.0, c_max = 0.0;  // extremes of c over all outputs (boundedness check)
  std::vector<double> c_final;      // rank 0: c at the last output time, [ny][nx]
  CvodePetscStats stats;
  int ranks = 1;
  double wall_time = 0.0;              // s, integration only (max over ranks)
  double max_rss_mb = 0.0;             // MB, peak resident set, max over ranks
  double sum_rss_mb = 0.0;             // MB, peak resident set summed over ranks
  std::optional<std::string> failure;  // set when CVODE failed; the data up to then is kept
  bool stopped = false;                // a rank's StopCheck asked to stop after the last output
};

/// Field diagnostics of a gathered c [ny][nx] (rank 0).
struct FieldSummary {
  double c_min = 0.0, c_max = 0.0;  // extremes over the bed
  double x_contrast = 0.0;  // max over rows j of (max_i c_ij - min_i c_ij): 0 when x-uniform
};
FieldSummary summarize_field(const Grid2D& grid, std::span<const double> c);

/// Called on rank 0 after each output time with (t, c [ny][nx], yR, mass).
using FieldObserver2D =
    std::function<void(double t, std::span<const double> c, double yR, double mass)>;

/// Integrate from the case's initial condition to run.t_end, reporting every
/// run.output_interval. Initialises PETSc if needed. A CVODE failure is returned in `failure`.
/// `stop` is asked on every rank after each output time (as numerics::StopCheck in 1D); when any
/// rank says so, all stop there together with `stopped` set.
using StopCheck = std::function<bool()>;
Transient2DOutcome run_transient_2d(const Case2D& c, MPI_Comm comm,
                                    const FieldObserver2D& observer = {},
                                    const StopCheck& stop = {});

}  // namespace segmix::numerics2d
