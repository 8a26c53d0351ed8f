#pragma once
// Prescribed steady velocity u = (u, v)(x, y) of the 2D solver, as the face-normal velocities the
// finite-volume fluxes need (docs/numerics2d.md, "Velocity").
//
// Analytic kinds are given by a stream function psi, u = d psi/dy, v = -d psi/dx, and the face
// velocity is the exact face average, e.g. on the x-face at x_i between y_{j-1/2} and y_{j+1/2}:
//   u_face = (psi(x_i, y_{j+1/2}) - psi(x_i, y_{j-1/2})) / dy,
// so the discrete divergence of every cell is zero to round-off (a uniform c stays uniform and
// the limited advection keeps c in [0, 1]).
//   simple_shear: psi = gdot y^2 / 2                       u = gdot y, v = 0     (docs/model.md)
//   uniform:      psi = U y                               u = U,      v = 0
//   cellular:     psi = U (h/pi) sin(2 pi x/l) sin(pi y/h)  u = U sin(2 pi x/l) cos(pi y/h),
//                                                         v = -2 U (h/l) cos(2 pi x/l) sin(pi y/h)
//   none:         psi = 0
// File kind: cell-centre values u[j][i] (and optionally v[j][i]) on the case's grid; a face
// takes the mean of its two cells (periodic wrap in x). Wall faces carry no flux whatever the
// velocity (the operator imposes it), so tangential slip at a wall is allowed.

#include <functional>
#include <span>
#include <vector>

#include "segmix/numerics2d/grid2d.hpp"

namespace segmix::numerics2d {

class FaceVelocity {
 public:
  /// Stream function psi(x, y) in m^2/s.
  using StreamFunction = std::function<double(double x, double y)>;

  /// Analytic kind (not File). shear_rate: 1/s (simple_shear); speed: m/s, U (uniform, cellular).
  static FaceVelocity analytic(VelocityKind kind, double shear_rate, double speed,
                               const Grid2D& grid);
  static FaceVelocity from_stream_function(StreamFunction psi, const Grid2D& grid);
  /// Cell values [ny][nx] in m/s; v may be empty (v = 0). Sizes must equal grid.cells().
  static FaceVelocity from_cell_values(std::vector<double> u, std::vector<double> v,
                                       const Grid2D& grid);

  /// Normal velocity (m/s) through the x-face at x_i (i = 0..nx) of row j, positive along +x.
  double u(long i, long j) const;
  /// Normal velocity (m/s) through the y-face at y_j (j = 0..ny) of column i, positive along +y.
  double v(long i, long j) const;
  const Grid2D& grid() const { return grid_; }

 private:
  Grid2D grid_;
  StreamFunction psi_;           // analytic kinds
  std::vector<double> cu_, cv_;  // file kind: cell values
};

}  // namespace segmix::numerics2d
