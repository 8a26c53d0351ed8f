// Fuzz target: bytes -> the 2D velocity file reader, HDF5 form (datasets /u and optional /v of
// shape [ny, nx]); the bytes are written to a temporary .h5 file and opened. Contract and
// checks: fuzz_velocity.hpp.

#include "fuzz_velocity.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return segmix::fuzz::fuzz_velocity_file(data, size, ".h5");
}
