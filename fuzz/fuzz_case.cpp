// Fuzz target: case file text -> the shared keys (read_case), the 2D keys or their rejection
// in 1D (read_case_2d / reject_2d_keys), and the DEM case (load_dem_case), the way the
// commands read a case.
// Accepted: a Case whose derived quantities are finite (the solvers divide by them), or
// config::InputError.

#include <cstdint>
#include <string_view>

#include "fuzz_support.hpp"
#include "segmix/config/case.hpp"
#include "segmix/dem/params.hpp"
#include "segmix/numerics2d/case_2d.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace segmix;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    // As the commands read a case: the shared keys, then each component's own from the same
    // reader (1D rejects the 2D keys; 2D reads them; the DEM reads [dem]).
    auto reader = config::CaseReader::from_string(text, "fuzz.toml");
    const config::Case shared = config::read_case(reader);
    fuzz::require(std::isfinite(shared.lithostatic()) && shared.lithostatic() > 0.0,
                  "rho_B g h finite and positive");
    fuzz::require(std::isfinite(shared.diffusivity()) && shared.diffusivity() > 0.0,
                  "D finite and positive");
    fuzz::require(std::isfinite(shared.overburden()), "overburden finite");
    if (shared.numerics.dimension == 2) {
      const numerics2d::Case2D c2 = numerics2d::read_case_2d(reader, shared);
      fuzz::require(c2.numerics_2d.cells_x >= 3, "cells_x >= 3 in 2D");
    } else {
      numerics2d::reject_2d_keys(reader, shared);
    }
    const dem::DemCase d = dem::load_dem_case(text, "fuzz.toml", {});
    fuzz::require(d.dem.law.restitution > 0.0 && d.dem.law.restitution <= 1.0, "0 < e <= 1");
  } catch (const config::InputError&) {
    // The documented outcome for bad input.
  }
  return 0;
}
