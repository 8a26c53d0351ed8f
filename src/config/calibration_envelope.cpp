// The calibration envelope (calibration_envelope.hpp): the case's shear rate, overburden in
// multiples of rho_B g h and height against the ranges of its [calibration] section.

#include "segmix/config/calibration_envelope.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace segmix::config {

namespace {

bool inside(double v, const CalibrationRange& r) {
  const double slack = kEnvelopeRelativeSlack * std::max(std::fabs(r.min), std::fabs(r.max));
  return v >= r.min - slack && v <= r.max + slack;
}

}  // namespace

std::optional<CalibrationEnvelope> calibration_envelope(const Case& c) {
  if (!c.calibration) return std::nullopt;
  const auto& cal = *c.calibration;
  CalibrationEnvelope e{cal.runs, {}, cal.held_out_yR_f_error};
  auto check = [&](std::string_view quantity, double value,
                   const std::optional<CalibrationRange>& r, std::string_view unit,
                   std::string case_value) {
    if (r && !inside(value, *r))
      e.outside.push_back({quantity, std::move(case_value), value, *r, unit});
  };
  check("flow.shear_rate", c.flow.shear_rate, cal.shear_rate, "1/s",
        format_value(c.flow.shear_rate) + " 1/s");
  // The overburden as the case gives it, and in the range's unit when that is another.
  const double P = c.overburden_lithostatic();
  check("flow.overburden_lithostatic", P, cal.overburden_lithostatic, "rho_B g h",
        c.flow.overburden
            ? fmt::format("{} Pa = {:.4g} rho_B g h", format_value(*c.flow.overburden), P)
            : format_value(P) + " rho_B g h");
  check("flow.height", c.flow.height, cal.height, "m", format_value(c.flow.height) + " m");
  return e;
}

std::string describe(const Case& c, const RangeExcursion& e) {
  // An overburden given in Pa is named by its own key, with the multiple the range is in.
  const bool in_pa = e.quantity == "flow.overburden_lithostatic" && c.flow.overburden;
  return fmt::format(
      "{}: {} = {} is outside the calibration's DEM runs ({}-{} {}): the closure "
      "is extrapolated",
      c.source, in_pa ? std::string_view("flow.overburden") : e.quantity, e.case_value,
      format_value(e.range.min), format_value(e.range.max), e.unit);
}

}  // namespace segmix::config
