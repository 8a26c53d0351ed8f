#include "segmix/numerics2d/transport_2d.hpp"

#include <algorithm>
#include <array>
#include <limits>

namespace segmix::numerics2d {

Transport2D::Transport2D(const Grid2D& grid, const physics::SegregationField& field,
                         const FaceVelocity& velocity, const Transport2DParams& params,
                         const Box& owned)
    : grid_(grid), p_(params), owned_(owned) {
  // y-faces: the 1D operator's fitted-flux coefficients, Pe from the exact integral of S over
  // the centre-to-centre interval (a cutoff or the P^(-1/2) variation inside it is exact).
  // With D = 0 (pure advection tests) there is no segregation-diffusion flux at all.
  yfaces_.resize(static_cast<std::size_t>(grid_.ny - 1));
  for (long j = 0; j + 1 < grid_.ny; ++j) {
    if (p_.D > 0.0) {
      const double pe = p_.shear_rate / p_.D * field.integral(grid_.yc(j), grid_.yc(j + 1));
      yfaces_[static_cast<std::size_t>(j)] = numerics::face_coefficients(p_.D, grid_.dy(), pe);
    } else {
      yfaces_[static_cast<std::size_t>(j)] = {0.0, 0.0};
    }
  }
  ux_.resize(static_cast<std::size_t>((owned_.xm + 1) * owned_.ym));
  vy_.resize(static_cast<std::size_t>(owned_.xm * (owned_.ym + 1)));
  for (long j = owned_.ys; j < owned_.ys + owned_.ym; ++j) {
    for (long i = owned_.xs; i <= owned_.xs + owned_.xm; ++i) {
      ux_[static_cast<std::size_t>((j - owned_.ys) * (owned_.xm + 1) + (i - owned_.xs))] =
          velocity.u(i, j);
    }
  }
  for (long j = owned_.ys; j <= owned_.ys + owned_.ym; ++j) {
    for (long i = owned_.xs; i < owned_.xs + owned_.xm; ++i) {
      vy_[static_cast<std::size_t>((j - owned_.ys) * owned_.xm + (i - owned_.xs))] =
          velocity.v(i, j);
    }
  }
}

namespace {

// Read access to a ghosted patch, with the wall treatment of the limiter's far-upwind cell:
// beyond a wall the stencil reuses the near cell, which makes r = 0 and the face first order.
struct Patch {
  const double* c;
  const Box& box;
  double operator()(long i, long j) const { return c[box.offset(i, j)]; }
};

}  // namespace

void Transport2D::rhs(const double* c, const Box& ghosted, double* f) const {
  const Patch C{c, ghosted};
  const long nx = grid_.nx, ny = grid_.ny;
  const bool periodic = grid_.x_boundary == XBoundary::Periodic;
  const double inv_dx = 1.0 / grid_.dx(), inv_dy = 1.0 / grid_.dy();
  const double D_dx = p_.D * inv_dx;
  const long xs = owned_.xs, xm = owned_.xm, ys = owned_.ys, ym = owned_.ym;

  // Total flux through the x-face at x_i of row j (cells i-1 | i).
  auto flux_x = [&](long i, long j) {
    if (!periodic && (i == 0 || i == nx)) return 0.0;  // walled x: zero total flux
    const double cL = C(i - 1, j), cR = C(i, j);
    const double cLL = (periodic || i - 2 >= 0) ? C(i - 2, j) : cL;
    const double cRR = (periodic || i + 1 < nx) ? C(i + 1, j) : cR;
    const double w = ux(i, j);
    return w * muscl_face_value(p_.limiter, w, cLL, cL, cR, cRR) - D_dx * (cR - cL);
  };
  // Total flux through the y-face at y_j of column i (cells j-1 | j).
  auto flux_y = [&](long i, long j) {
    if (j == 0 || j == ny) return 0.0;  // walls: zero total flux
    const double cL = C(i, j - 1), cR = C(i, j);
    double F = numerics::face_flux(yfaces_[static_cast<std::size_t>(j - 1)], cL, cR);
    const double w = vy(i, j);
    if (w != 0.0) {
      const double cLL = j - 2 >= 0 ? C(i, j - 2) : cL;
      const double cRR = j + 1 < ny ? C(i, j + 1) : cR;
      F += w * muscl_face_value(p_.limiter, w, cLL, cL, cR, cRR);
    }
    return F;
  };

  // Each face flux is computed once: x-faces row by row, y-faces carried from the row below.
  std::vector<double> fx(static_cast<std::size_t>(xm + 1)), below(static_cast<std::size_t>(xm)),
      above(static_cast<std::size_t>(xm));
  for (long i = xs; i < xs + xm; ++i) below[static_cast<std::size_t>(i - xs)] = flux_y(i, ys);
  for (long j = ys; j < ys + ym; ++j) {
    for (long i = xs; i <= xs + xm; ++i) fx[static_cast<std::size_t>(i - xs)] = flux_x(i, j);
    for (long i = xs; i < xs + xm; ++i) {
      const auto k = static_cast<std::size_t>(i - xs);
      above[k] = flux_y(i, j + 1);
      f[owned_.offset(i, j)] = -(fx[k + 1] - fx[k]) * inv_dx - (above[k] - below[k]) * inv_dy;
    }
    std::swap(below, above);
  }
}

void Transport2D::jacobian(const double* c, const Box& ghosted, const RowSink& row) const {
  const Patch C{c, ghosted};
  const long nx = grid_.nx, ny = grid_.ny;
  const bool periodic = grid_.x_boundary == XBoundary::Periodic;
  const double inv_dx = 1.0 / grid_.dx(), inv_dy = 1.0 / grid_.dy();
  const double D_dx = p_.D * inv_dx;
  std::array<StencilEntry, 5> e{};
  for (long j = owned_.ys; j < owned_.ys + owned_.ym; ++j) {
    for (long i = owned_.xs; i < owned_.xs + owned_.xm; ++i) {
      std::size_t n = 0;
      double diag = 0.0;
      // West face (this cell is R): f += F_w / dx.
      if (periodic || i > 0) {
        const double w = ux(i, j);
        diag += (std::min(w, 0.0) - D_dx) * inv_dx;
        e[n++] = {i - 1, j, (std::max(w, 0.0) + D_dx) * inv_dx};
      }
      // East face (this cell is L): f -= F_e / dx.
      if (periodic || i + 1 < nx) {
        const double w = ux(i + 1, j);
        diag -= (std::max(w, 0.0) + D_dx) * inv_dx;
        e[n++] = {i + 1, j, -(std::min(w, 0.0) - D_dx) * inv_dx};
      }
      // South face (this cell is R): f += F_s / dy.
      if (j > 0) {
        const auto& k = yfaces_[static_cast<std::size_t>(j - 1)];
        const double w = vy(i, j);
        diag += (numerics::face_flux_dcR(k, C(i, j - 1)) + std::min(w, 0.0)) * inv_dy;
        e[n++] = {i, j - 1, (numerics::face_flux_dcL(k, C(i, j)) + std::max(w, 0.0)) * inv_dy};
      }
      // North face (this cell is L): f -= F_n / dy.
      if (j + 1 < ny) {
        const auto& k = yfaces_[static_cast<std::size_t>(j)];
        const double w = vy(i, j + 1);
        diag -= (numerics::face_flux_dcL(k, C(i, j + 1)) + std::max(w, 0.0)) * inv_dy;
        e[n++] = {i, j + 1, -(numerics::face_flux_dcR(k, C(i, j)) + std::min(w, 0.0)) * inv_dy};
      }
      e[n++] = {i, j, diag};
      row(i, j, std::span<const StencilEntry>(e.data(), n));
    }
  }
}

Moments moments(const Grid2D& grid, const double* c_owned, const Box& owned) {
  Moments m;
  m.min_c = std::numeric_limits<double>::infinity();
  m.max_c = -std::numeric_limits<double>::infinity();
  for (long j = owned.ys; j < owned.ys + owned.ym; ++j) {
    const double y = grid.yc(j);
    for (long i = owned.xs; i < owned.xs + owned.xm; ++i) {
      const double v = c_owned[owned.offset(i, j)];
      m.sum_c += v;
      m.sum_yc += y * v;
      m.min_c = std::min(m.min_c, v);
      m.max_c = std::max(m.max_c, v);
    }
  }
  return m;
}

}  // namespace segmix::numerics2d
