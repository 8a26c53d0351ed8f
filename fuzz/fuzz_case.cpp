// Fuzz target: case file text -> the continuum case (1D and 2D keys, parse_case) and the DEM
// parameters (parse_dem_params, validate_for_dem), the way `segmix dem` reads a case.
// Accepted: a Case whose derived quantities are finite (the solvers divide by them), or
// config::InputError.

#include <cstdint>
#include <string_view>

#include "fuzz_support.hpp"
#include "segmix/config/case.hpp"
#include "segmix/dem/params.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace segmix;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    auto continuum = config::CaseReader::from_string(text, "fuzz.toml");
    const config::Case c = config::parse_case(continuum);
    fuzz::require(std::isfinite(c.lithostatic()) && c.lithostatic() > 0.0,
                  "rho_B g h finite and positive");
    fuzz::require(std::isfinite(c.diffusivity()) && c.diffusivity() > 0.0, "D finite and positive");
    fuzz::require(std::isfinite(c.overburden()), "overburden finite");
    // The DEM reads [dem] on its own reader; the continuum keys it ignores are not its to reject.
    auto dem_reader = config::CaseReader::from_string(text, "fuzz.toml");
    const dem::DemParams d = dem::parse_dem_params(dem_reader);
    dem::validate_for_dem(c, d, continuum);
  } catch (const config::InputError&) {
    // The documented outcome for bad input.
  }
  return 0;
}
