#pragma once
// The 2D velocity-file fuzz targets (CSV and HDF5) share this body: a small 2D case whose
// velocity.file is the fuzz input, read by numerics2d::velocity_of. Accepted: every face velocity
// finite (the advection flux multiplies by it); or config::InputError naming the file.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "segmix/config/case.hpp"
#include "segmix/numerics2d/case_2d.hpp"
#include "segmix/numerics2d/continuum_2d.hpp"

namespace segmix::fuzz {

/// A 4 x 3 grid (cells_x x cells) keeps the inputs small; walled x exercises the wall faces.
/// The case's velocity.file (a placeholder when parsed) is `file`.
inline numerics2d::Case2D velocity_case(const std::filesystem::path& file) {
  static const numerics2d::Case2D base = numerics2d::load_case_2d(
      std::nullopt, std::vector<std::string>{
                        "numerics.dimension=2", "numerics.cells=3", "numerics.cells_x=4",
                        "flow.length=0.1", "numerics.x_boundary=walled", "velocity.kind=file",
                        "velocity.file=placeholder.csv", "initial.kind=mixed"});
  numerics2d::Case2D c = base;
  c.velocity.file = file;
  return c;
}

/// velocity_of on case `c`: the face velocities when the file is accepted (each one finite,
/// else abort), nothing when it is rejected with an InputError (whose message must name the
/// file). Any other exception escapes: libFuzzer reports it.
inline std::optional<numerics2d::FaceVelocity> read_velocity(const numerics2d::Case2D& c,
                                                             const numerics2d::Grid2D& grid) {
  try {
    numerics2d::FaceVelocity u = numerics2d::velocity_of(c, grid);
    for (long j = 0; j < grid.ny; ++j)
      for (long i = 0; i <= grid.nx; ++i) require(std::isfinite(u.u(i, j)), "finite u on x-faces");
    for (long j = 0; j <= grid.ny; ++j)
      for (long i = 0; i < grid.nx; ++i) require(std::isfinite(u.v(i, j)), "finite v on y-faces");
    return u;
  } catch (const config::InputError& e) {
    require(std::string(e.what()).find(c.velocity.file.string()) != std::string::npos,
            "the InputError names the velocity file");
  }
  return std::nullopt;
}

inline int fuzz_velocity_file(const std::uint8_t* data, std::size_t size, const std::string& ext) {
  const InputFile file(data, size, ext);
  const numerics2d::Case2D c = velocity_case(file.path());
  read_velocity(c, numerics2d::grid_of(c));
  return 0;
}

}  // namespace segmix::fuzz
