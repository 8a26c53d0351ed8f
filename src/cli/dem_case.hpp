#pragma once
// The DEM case as both `segmix dem` and `segmix dem export` read it: once, by
// dem::load_dem_case (the shared key table and the DEM's, one reader; unknown keys rejected).

#include <string>

#include "segmix/cli/common.hpp"
#include "segmix/config/case.hpp"
#include "segmix/dem/params.hpp"
#include "segmix/dem/run.hpp"

namespace segmix::cli {

struct DemCase {
  config::Case c;
  dem::DemParams d;
  std::string resolved_case;  // TOML of the shared sections as resolved
  std::string resolved_dem;   // TOML of the [dem] section as resolved
};

/// The case text named by CASE (or the built-in default case) with its --set overrides.
dem::CaseOrigin case_origin(const CommonOptions& o);

/// Parse and validate both passes (throws config::InputError).
DemCase parse_dem_case(const dem::CaseOrigin& origin);

/// `segmix dem export`: declared on the `dem` subcommand (cmd_dem_export.cpp).
void register_dem_export(CLI::App& dem, int& exit_status);

}  // namespace segmix::cli
