#pragma once
// Helpers shared by the subcommands' --json output.

#include <nlohmann/json.hpp>

#include <optional>
#include <span>
#include <string>

#include "segmix/config/calibration_envelope.hpp"
#include "segmix/config/case.hpp"

namespace segmix::io {

/// Case-level fields every continuum summary carries: pressure mode, overburden, p_crit (Pa or
/// null), rho_B, lithostatic (rho_B g h), cells, mean_c, the resolved case itself and
/// the software provenance (io::provenance_json()), and, when the case has a [calibration]
/// section, its envelope as calibration_json() gives it.
nlohmann::json case_summary(const config::Case& c);

/// {"runs": N or null, "within": bool, "outside": [the quantities outside their ranges, e.g.
/// "flow.shear_rate"], "held_out_yR_f_error": x or null} (config/calibration_envelope.hpp).
nlohmann::json calibration_json(const config::CalibrationEnvelope& e);

inline nlohmann::json to_json_array(std::span<const double> v) {
  return nlohmann::json(std::vector<double>(v.begin(), v.end()));
}

/// Where `j` holds a number that is not finite (NaN or infinite, which JSON cannot hold and
/// nlohmann::json would print as null): the JSON pointer of the first, in document order
/// ("/continuum_case_C_D/yR_t_rms"); nullopt when every number is finite. An explicit null (a
/// figure a command reports as unknown) is not a number and passes.
std::optional<std::string> first_non_finite(const nlohmann::json& j);

}  // namespace segmix::io
