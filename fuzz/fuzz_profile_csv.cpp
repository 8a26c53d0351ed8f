// Fuzz target: bytes -> the initial-profile CSV reader (io::read_profile_csv, "y,c" rows).
// Accepted: at least two rows, y finite and strictly increasing, c in [0, 1]; or InputError.

#include <cstdint>

#include "fuzz_support.hpp"
#include "segmix/config/input_error.hpp"
#include "segmix/io/profile_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace segmix;
  const fuzz::InputFile file(data, size, ".csv");
  try {
    const io::Profile p = io::read_profile_csv(file.path());
    fuzz::require(p.y.size() == p.c.size() && p.y.size() >= 2, "two or more (y, c) rows");
    fuzz::require(fuzz::all_finite(p.y) && fuzz::all_finite(p.c), "finite y and c");
    for (std::size_t i = 0; i < p.y.size(); ++i) {
      fuzz::require(p.c[i] >= 0.0 && p.c[i] <= 1.0, "c in [0, 1]");
      if (i > 0) fuzz::require(p.y[i] > p.y[i - 1], "y strictly increasing");
    }
  } catch (const config::InputError&) {
  }
  return 0;
}
