// Fuzz target: bytes -> the 2D velocity file reader, CSV form (rows of u values, bottom row
// first). Contract and checks: fuzz_velocity.hpp.

#include "fuzz_velocity.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return segmix::fuzz::fuzz_velocity_file(data, size, ".csv");
}
