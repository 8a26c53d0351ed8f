#pragma once
// The calibration envelope: whether a case lies inside the conditions its [calibration] section
// records (the ranges of shear rate, overburden in multiples of rho_B g h, and height of the DEM
// runs `segmix calibrate` fitted its [model] to). Outside, the closure constants are used where
// no DEM run measured them: the prediction is an extrapolation. `segmix steady`, `run` and
// `sweep` report it (docs/cli.md); the exit status does not change.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "segmix/config/case.hpp"

namespace segmix::config {

/// One condition of the case outside its calibrated range.
struct RangeExcursion {
  std::string_view quantity;  // what is compared: "flow.shear_rate",
                              // "flow.overburden_lithostatic" or "flow.height"
  std::string case_value;     // the case's value as the note quotes it ("60 1/s"; an
                              // overburden given in Pa: "5000 Pa = 13.61 rho_B g h")
  double value = 0.0;         // in the range's unit
  CalibrationRange range;     // the calibration's, in its unit
  std::string_view unit;      // "1/s", "rho_B g h", "m"
};

struct CalibrationEnvelope {
  std::optional<long> runs;                   // calibration.runs
  std::vector<RangeExcursion> outside;        // in the order shear rate, overburden, height
  std::optional<double> held_out_yR_f_error;  // calibration.held_out_yR_f_error
  bool within() const { return outside.empty(); }
};

/// Relative slack of a range's ends: the ends went through a decimal file (format_value round
/// trips, so a run's own case sits exactly on them), but an overburden in Pa is converted to
/// multiples of rho_B g h, a quotient that may differ from the run's by an ulp.
inline constexpr double kEnvelopeRelativeSlack = 1e-9;

/// The envelope of `c` against its own [calibration]; nullopt when the case has none. A range
/// the section does not give is not checked.
std::optional<CalibrationEnvelope> calibration_envelope(const Case& c);

/// The note of one excursion, without the command's prefix: "FILE: flow.shear_rate = 60 1/s is
/// outside the calibration's DEM runs (5-40 1/s): the closure is extrapolated".
std::string describe(const Case& c, const RangeExcursion& e);

}  // namespace segmix::config
