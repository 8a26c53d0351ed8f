#include "segmix/numerics/continuum_1d.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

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
    if (std::isfinite(value) && value > 0.0) return;
    throw config::InputError(
        c.source, std::move(keys),
        fmt::format("these values make {} = {}, which is not a positive finite number", what,
                    config::format_value(value)));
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

}  // namespace

SegregationDiffusion1D operator_of(const config::Case& c) {
  check_derived_scales(c);
  return SegregationDiffusion1D(grid_of(c), segregation_field_of(c), c.flow.shear_rate,
                                c.diffusivity());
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

SteadyOutcome solve_steady_case(const config::Case& c) {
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
      throw std::runtime_error(fmt::format(
          "steady Newton solve did not converge in {} iterations (residual {:.3g}); the "
          "profile's logit spans {:.3g} across the bed{}",
          r.iterations, r.residual, span,
          std::fabs(span) > 700.0
              ? " (beyond ~700, c (1 - c) underflows in double precision: the bed is "
                "segregated to round-off; raise model.C_D or lower the segregation)"
              : ""));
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

TransientOutcome run_transient_case(const config::Case& c, const OutputObserver& observer) {
  return run_transient_case(c, initial_profile(c, grid_of(c)), observer);
}

TransientOutcome run_transient_case(const config::Case& c, std::vector<double> initial,
                                    const OutputObserver& observer) {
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
    out.c.push_back(state);
    out.yR.push_back(mass0 > 0.0 ? segregation_index(out.grid, state) : 0.0);
    if (mass0 > 0.0) {
      out.mass_drift =
          std::max(out.mass_drift, std::fabs(total_amount(out.grid, state) - mass0) / mass0);
    }
    if (observer) observer(t, state);
  };
  record(0.0);

  CvodeOptions opts;
  opts.rtol = c.numerics.rtol;
  opts.atol = c.numerics.atol;
  opts.max_steps = c.numerics.max_steps;
  CvodeBdf integrator(op, state, 0.0, opts);
  const double dt = c.run.output_interval, t_end = c.run.t_end;
  const auto n_out = static_cast<long>(std::ceil(t_end / dt - 1e-9));
  for (long k = 1; k <= n_out; ++k) {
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
