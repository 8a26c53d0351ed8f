#include "segmix/numerics/continuum_1d.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "segmix/config/resources.hpp"
#include "segmix/io/profile_csv.hpp"
#include "segmix/physics/closures.hpp"
#include "segmix/physics/exact_solutions.hpp"

namespace segmix::numerics {

Grid1D grid_of(const config::Case& c) {
  return Grid1D{static_cast<std::size_t>(c.numerics.cells), c.flow.height};
}

physics::SegregationField segregation_field_of(const config::Case& c) {
  return physics::SegregationField(c.segregation_field_params());
}

namespace {

// Inputs that pass their own range checks can still combine into pressures or coefficients
// that are not finite positive numbers in double precision (rho = 1e308 makes rho_B g h
// infinite; phi = 1e-320 makes it zero). The operator would then produce NaN: refuse the case
// instead, naming the keys the quantity is made of.
void check_derived_scales(const config::Case& c) {
  const std::string_view rho_keys =
      c.mixture.kind == config::MixtureKind::Size ? "mixture.rho" : "mixture.rho_L, mixture.rho_H";
  auto require = [&](double value, std::string_view what, std::string keys) {
    if (std::isnormal(value) && value > 0.0) return;
    // A subnormal value (below 2.2e-308) has lost its precision, and its inverse square root
    // (S ~ P^(-1/2)) segregates the bed beyond double precision.
    throw config::InputError(
        c.source, std::move(keys),
        fmt::format(
            "these values make {} = {}, which is not a positive finite number{}", what,
            config::format_value(value),
            value > 0.0 && std::isfinite(value) ? " of full precision (it is subnormal)" : ""));
  };
  require(c.rho_B(), "rho_B = phi rho_bar (kg/m^3)", fmt::format("mixture.phi, {}", rho_keys));
  require(c.lithostatic(), "rho_B g h (Pa)",
          fmt::format("mixture.phi, {}, flow.gravity, flow.height", rho_keys));
  const double p_bar = c.overburden() + 0.5 * c.lithostatic();
  require(p_bar, "the mid-height pressure P + rho_B g h / 2 (Pa)",
          "flow.overburden or flow.overburden_lithostatic");
  require(c.diffusivity(), "D = C_D gdot d_bar^2 (m^2/s)",
          "model.C_D, flow.shear_rate, mixture diameters");
  require(c.segregation_prefactor(), "the segregation prefactor K of S = K / sqrt(P)",
          fmt::format("mixture diameters, {}, flow.gravity", rho_keys));
}

// Doubles per cell the 1D solvers hold, counted from the code (config/resources.hpp: a lower
// bound of what they allocate). Steady: the operator's face coefficients and Peclet numbers (3),
// Newton's state and trial state (u, c, E: 6), its step vectors p, q, d (3) and the result (1).
// Transient: the operator (3), CVODE's vectors y, ewt, acor, tempv, ftemp and the BDF history
// zn[0..5] (11), the band matrix and CVODE's saved copy of it (4 per column each: 8), the
// Jacobian scratch (3) and the driver's state (1).
constexpr double kSteadyDoublesPerCell = 13.0;
constexpr double kTransientDoublesPerCell = 26.0;

// Refuse a solve whose cells (and output times, `rows` of `row_bytes` kept in memory) exceed
// the machine's memory, naming the keys of the larger part.
void check_memory(const config::Case& c, double doubles_per_cell, std::string_view what,
                  double rows = 0.0, double row_bytes = 0.0) {
  const double cell_bytes = 8.0 * doubles_per_cell * static_cast<double>(c.numerics.cells);
  const double row_total = rows * row_bytes;
  config::require_memory(
      c.source, row_total > cell_bytes ? "run.t_end, run.output_interval" : "numerics.cells",
      cell_bytes + row_total,
      rows > 0.0 ? fmt::format("{} of {} cells and {} output times", what, c.numerics.cells,
                               config::format_value(rows))
                 : fmt::format("{} of {} cells", what, c.numerics.cells));
}

}  // namespace

SegregationDiffusion1D operator_of(const config::Case& c) {
  check_derived_scales(c);
  return SegregationDiffusion1D(grid_of(c), segregation_field_of(c), c.flow.shear_rate,
                                c.diffusivity(), c.wall_damping());
}

std::vector<double> initial_profile(const config::Case& c, const Grid1D& grid) {
  switch (c.initial.kind) {
    case config::InitialKind::Mixed:
      return uniform_profile(grid, c.initial.c0);
    case config::InitialKind::RisingTop:
      return rising_top_profile(grid, c.initial.c0);
    case config::InitialKind::RisingBottom:
      return rising_bottom_profile(grid, c.initial.c0);
    case config::InitialKind::Profile: {
      const auto p = io::read_profile_csv(c.initial.file);
      io::check_profile_extent(p, c.flow.height, c.initial.file);
      std::vector<double> v(grid.cells);
      for (std::size_t i = 0; i < grid.cells; ++i) v[i] = io::interpolate(p, grid.center(i));
      return v;
    }
    default:
      break;
  }
  throw config::InputError(c.source, "initial.kind",
                           fmt::format("\"{}\" is a 2D initial condition (numerics.dimension = 2)",
                                       config::to_string(c.initial.kind)));
}

double analytic_mean_pressure_yR(const config::Case& c) {
  auto params = c.segregation_field_params();
  params.mode = physics::PressureMode::Mean;
  const physics::SegregationField field(params);
  const double S = field.S(0.5 * c.flow.height);
  const double c0 = c.initial.c0;
  if (!(S > 0.0) || c0 <= 0.0 || c0 >= 1.0) return 0.0;  // no segregation, or one species only
  const double lam = physics::segregation_lambda(c.model.C_D, c.mixture.d_bar(), S, c.flow.height);
  return exact::SteadyConstantS(lam, c0).segregation_index();
}

void check_steady_case(const config::Case& c) {
  // The steady state conserves the mean concentration and forgets the start: a profile file
  // would be read for nothing (and its mean silently replaced by initial.c0).
  if (c.initial.kind == config::InitialKind::Profile) {
    throw config::InputError(
        c.source, "initial.kind",
        "\"profile\" is a start for segmix run; the steady state depends only on the mean "
        "concentration: set initial.c0 (and initial.kind = \"mixed\") instead of initial.file");
  }
  check_memory(c, kSteadyDoublesPerCell, "the steady solve");
  check_derived_scales(c);
}

SteadyOutcome solve_steady_case(const config::Case& c) {
  check_steady_case(c);
  const auto op = operator_of(c);
  SteadyOutcome out;
  out.grid = op.grid();
  const double c0 = c.initial.c0;
  if (c0 <= 0.0 || c0 >= 1.0) {  // one species only: the uniform state is the steady state
    out.c.assign(out.grid.cells, c0);
  } else {
    auto r = solve_steady(op, c0);
    if (!r.converged) {
      // The logit of the steady profile rises by the cell Peclet numbers' sum across the bed
      // (1/lam for constant S): beyond ~700, c(1 - c) underflows in double precision.
      double span = 0.0;
      for (const double pe : op.face_peclet()) span += pe;
      // Beyond ~700 the residual is not the reason (it is measured on values that underflow,
      // 4e-80 or 0): name the cause alone.
      if (std::fabs(span) > 700.0) {
        throw std::runtime_error(fmt::format(
            "steady Newton solve did not converge: the profile's logit spans {:.3g} across the "
            "bed (beyond ~700, c (1 - c) underflows in double precision: the bed is segregated "
            "to round-off; raise model.C_D or lower the segregation); stopped after {} "
            "iterations",
            span, r.iterations));
      }
      throw std::runtime_error(fmt::format(
          "steady Newton solve did not converge in {} iterations (largest face-flux residual "
          "{:.3g}); the profile's logit spans {:.3g} across the bed",
          r.iterations, r.residual, span));
    }
    out.c = std::move(r.c);
    out.newton_iterations = r.iterations;
    out.residual = r.residual;
  }
  out.yR = c0 > 0.0 ? segregation_index(out.grid, out.c) : 0.0;
  return out;
}

std::optional<double> steady_time(std::span<const double> times, std::span<const double> yR) {
  if (yR.empty()) return std::nullopt;
  const double final_value = yR.back();
  const double tol = std::max(0.01 * std::fabs(final_value), 1e-3);
  std::size_t first = yR.size() - 1;
  for (std::size_t i = yR.size(); i-- > 0;) {
    if (std::fabs(yR[i] - final_value) > tol) break;
    first = i;
  }
  return times[first];
}

namespace {
void check_transient_size(const config::Case& c, bool keep_profiles) {
  // Per output time: t and yR, and without an observer the whole profile (TransientOutcome::c).
  const double rows = static_cast<double>(config::output_times(c));
  const double row_bytes =
      16.0 + (keep_profiles ? 8.0 * static_cast<double>(c.numerics.cells) : 0.0);
  check_memory(c, kTransientDoublesPerCell, "the transient", rows, row_bytes);
}
}  // namespace

TransientOutcome run_transient_case(const config::Case& c, const OutputObserver& observer,
                                    const StopCheck& stop) {
  check_transient_size(c, !observer);
  return run_transient_case(c, initial_profile(c, grid_of(c)), observer, stop);
}

TransientOutcome run_transient_case(const config::Case& c, std::vector<double> initial,
                                    const OutputObserver& observer, const StopCheck& stop) {
  check_transient_size(c, !observer);
  const auto op = operator_of(c);
  TransientOutcome out;
  out.grid = op.grid();
  if (initial.size() != out.grid.cells) {
    throw std::invalid_argument(
        fmt::format("initial profile has {} values for {} cells", initial.size(), out.grid.cells));
  }
  std::vector<double> state = std::move(initial);
  const double mass0 = total_amount(out.grid, state);

  auto record = [&](double t) {
    out.times.push_back(t);
    if (!observer) out.c.push_back(state);  // with an observer the profiles stream to it
    out.yR.push_back(mass0 > 0.0 ? segregation_index(out.grid, state) : 0.0);
    if (mass0 > 0.0) {
      out.mass_drift =
          std::max(out.mass_drift, std::fabs(total_amount(out.grid, state) - mass0) / mass0);
    }
    if (observer) observer(t, state);
  };
  record(0.0);
  // An output time is the safe point to stop at: the state and the rows agree.
  auto stop_here = [&] { return stop && (out.stopped = stop()); };

  CvodeOptions opts;
  opts.rtol = c.numerics.rtol;
  opts.atol = c.numerics.atol;
  opts.max_steps = c.numerics.max_steps;
  CvodeBdf integrator(op, state, 0.0, opts);
  const double dt = c.run.output_interval, t_end = c.run.t_end;
  const std::int64_t n_out = config::output_times(c) - 1;
  for (std::int64_t k = 1; k <= n_out && !stop_here(); ++k) {
    const double tout = std::min(t_end, static_cast<double>(k) * dt);
    try {
      integrator.advance_to(tout, state);
    } catch (const IntegrationFailure& e) {
      out.failure = e.what();
      break;
    }
    record(tout);
  }
  out.stats = integrator.stats();
  out.t_steady = steady_time(out.times, out.yR);
  return out;
}

}  // namespace segmix::numerics
