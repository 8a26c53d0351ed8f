#pragma once
// Semi-discrete finite-volume operator of the 2D transport equation (docs/model.md section 2, eq.
// 3)
//
//   dc/dt + div(u c) + d/dy[S(y) gdot c (1 - c)] = div(D grad c),   0 < x < l, 0 < y < h,
//   zero total normal flux at y = 0, h (and at x = 0, l when x is walled), periodic in x else,
//
//   dc_ij/dt = -(Fx_{i+1/2,j} - Fx_{i-1/2,j}) / dx - (Fy_{i,j+1/2} - Fy_{i,j-1/2}) / dy,
//   Fx = u_f c_f^MUSCL - D (c_{i+1,j} - c_ij) / dx,
//   Fy = a_j c_ij (1 - c_{i,j+1}) - b_j c_{i,j+1} (1 - c_ij) + v_f c_f^MUSCL,
// with the exponentially fitted segregation-diffusion face flux of numerics/face_flux.hpp in y
// (a_j, b_j from Pe_j = (gdot/D) int_{y_j}^{y_{j+1}} S dy, exactly as the 1D operator) and the
// limited upwind advection flux of limiter.hpp. S depends on y only: the local pressure
// P(y) = P_top + rho_B g (h - y) is x-uniform in a shear cell (uniform overburden, hydrostatic
// bed), so S(x, y) = S(P(y)) and one set of y-face coefficients serves every column.
//
// The operator knows nothing about PETSc or CVODE: it works on plain row-major arrays covering a
// Box of cells. A distributed adapter hands it each process's ghosted patch (stencil width 2).

#include <functional>
#include <vector>

#include "segmix/numerics/face_flux.hpp"
#include "segmix/numerics2d/grid2d.hpp"
#include "segmix/numerics2d/limiter.hpp"
#include "segmix/numerics2d/velocity_field.hpp"
#include "segmix/physics/segregation_field.hpp"
#include "segmix/physics/segregation_index.hpp"

namespace segmix::numerics2d {

struct Transport2DParams {
  double shear_rate = 0.0;  // 1/s, gdot in w_p = S gdot (1 - c) and Pe; > 0
  double D = 0.0;           // m^2/s, isotropic diffusivity; >= 0 (0 only for pure advection)
  Limiter limiter = Limiter::VanLeer;
};

/// One entry of a Jacobian row: d f_row / d c(i, j) = value (global cell indices; i may fall
/// outside [0, nx) in a periodic x, to be wrapped by the caller's index map).
struct StencilEntry {
  long i, j;
  double value;
};

class Transport2D {
 public:
  /// Ghost layer the rhs needs around the owned box (MUSCL reads two cells upwind).
  static constexpr long kStencilWidth = 2;

  /// `owned`: the cells this process computes; face velocities are evaluated for them only.
  Transport2D(const Grid2D& grid, const physics::SegregationField& field,
              const FaceVelocity& velocity, const Transport2DParams& params, const Box& owned);

  /// f = dc/dt on the owned box. `c` covers `ghosted` (owned plus kStencilWidth on every side
  /// that has a neighbour: periodic x always, walls never need one); f covers `owned`.
  void rhs(const double* c, const Box& ghosted, double* f) const;

  /// Approximate Jacobian for preconditioning: the exact derivative of the fitted flux and the
  /// diffusion, and the first-order upwind part of the advection (the limiter is dropped, which
  /// keeps the matrix a 5-point M-matrix-like stencil). Calls row(i, j, entries) per owned cell.
  using RowSink = std::function<void(long i, long j, std::span<const StencilEntry> entries)>;
  void jacobian(const double* c, const Box& ghosted, const RowSink& row) const;

  const Grid2D& grid() const { return grid_; }
  const Box& owned() const { return owned_; }
  std::span<const numerics::FaceCoefficients> y_faces() const { return yfaces_; }

 private:
  // Face velocity arrays of the owned box: ux_[(j - ys) * (xm + 1) + (i - xs)] for x-faces
  // i = xs..xs+xm, vy_[(j - ys) * xm + (i - xs)] for y-faces j = ys..ys+ym.
  double ux(long i, long j) const {
    return ux_[(j - owned_.ys) * (owned_.xm + 1) + (i - owned_.xs)];
  }
  double vy(long i, long j) const { return vy_[(j - owned_.ys) * owned_.xm + (i - owned_.xs)]; }
  // rhs for one limiter, row by row; the inner loops are branch-free and vectorise.
  template <Limiter L>
  void rhs_rows(const double* c, const Box& ghosted, double* f) const;

  Grid2D grid_;
  Transport2DParams p_;
  Box owned_;
  std::vector<numerics::FaceCoefficients> yfaces_;  // ny - 1 interior y-faces, bottom to top
  std::vector<double> ux_, vy_;
  bool advect_y_ = false;  // some y-face of the owned box has v != 0 (cellular, file)
};

/// Sum of c and of y c over the owned box (cell values times nothing: multiply by dx dy for
/// the integrals). The integrals over the whole bed are the sums over all processes.
struct Moments {
  double sum_c = 0.0;   // -, sum_ij c_ij
  double sum_yc = 0.0;  // m, sum_ij y_j c_ij
  double min_c = 0.0, max_c = 0.0;
};
Moments moments(const Grid2D& grid, const double* c_owned, const Box& owned);

/// yR = (yR_bar - h/2) / (h/4) with yR_bar = int y c dA / int c dA (docs/model.md section 4).
/// An empty bed (sum_c <= 0) reads 0.
inline double segregation_index(double sum_c, double sum_yc, double h) {
  return sum_c > 0.0 ? physics::segregation_index({sum_c, sum_yc}, h) : 0.0;
}

}  // namespace segmix::numerics2d
