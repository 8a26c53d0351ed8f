#pragma once
// The 2D velocity-file fuzz targets (CSV and HDF5) share this body: a small 2D case whose
// velocity.file is the fuzz input, read by numerics2d::velocity_of. Accepted: every face velocity
// finite (the advection flux multiplies by it); or config::InputError.

#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "segmix/config/case.hpp"
#include "segmix/numerics2d/case_2d.hpp"
#include "segmix/numerics2d/continuum_2d.hpp"

namespace segmix::fuzz {

// A 4 x 3 grid (cells_x x cells) keeps the seed files small; walled x exercises the wall faces.
inline int fuzz_velocity_file(const std::uint8_t* data, std::size_t size, const std::string& ext) {
  const InputFile file(data, size, ext);
  static const numerics2d::Case2D base = numerics2d::load_case_2d(
      std::nullopt, std::vector<std::string>{
                        "numerics.dimension=2", "numerics.cells=3", "numerics.cells_x=4",
                        "flow.length=0.1", "numerics.x_boundary=walled", "velocity.kind=file",
                        "velocity.file=segmix-fuzz-velocity" + ext, "initial.kind=mixed"});
  numerics2d::Case2D c = base;
  c.velocity.file = file.path();
  const numerics2d::Grid2D grid = numerics2d::grid_of(c);
  try {
    const numerics2d::FaceVelocity u = numerics2d::velocity_of(c, grid);
    for (long j = 0; j < grid.ny; ++j)
      for (long i = 0; i <= grid.nx; ++i) require(std::isfinite(u.u(i, j)), "finite u on x-faces");
    for (long j = 0; j <= grid.ny; ++j)
      for (long i = 0; i < grid.nx; ++i) require(std::isfinite(u.v(i, j)), "finite v on y-faces");
  } catch (const config::InputError&) {
  }
  return 0;
}

}  // namespace segmix::fuzz
