#pragma once
// Helpers shared by the subcommands' --json output.

#include <nlohmann/json.hpp>

#include <span>

#include "segmix/config/case.hpp"

namespace segmix::io {

/// Case-level fields every continuum summary carries: pressure mode, overburden, p_crit (Pa or
/// null), rho_B, lithostatic (rho_B g h), cells, mean_c, the resolved case itself and
/// the software provenance (io::provenance_json()).
nlohmann::json case_summary(const config::Case& c);

inline nlohmann::json to_json_array(std::span<const double> v) {
  return nlohmann::json(std::vector<double>(v.begin(), v.end()));
}

}  // namespace segmix::io
