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
  advect_y_ = std::any_of(vy_.begin(), vy_.end(), [](double v) { return v != 0.0; });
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

namespace {

// Total fluxes through the x-faces k = 0..n of a row segment, face k between its cells k - 1 and
// k: row[m] = c of cell m - 2 (two cells beyond each end), u[k] the face velocities.
template <Limiter L>
void x_face_fluxes(const double* row, const double* u, double D_dx, long n, double* F) {
  for (long k = 0; k <= n; ++k) {
    const double cL = row[k + 1], cR = row[k + 2];
    F[k] = u[k] * muscl_face_value<L>(u[k], row[k], cL, cR, row[k + 3]) - D_dx * (cR - cL);
  }
}

// Total fluxes through n y-faces between the rows L (below) and R (above); LL is the row below L
// and RR the row above R (or L and R themselves beyond a wall), v the face velocities.
template <Limiter L, bool Advect>
void y_face_fluxes(const double* LL, const double* cL, const double* cR, const double* RR,
                   const double* v, numerics::FaceCoefficients k, long n, double* F) {
  for (long i = 0; i < n; ++i) {
    double flux = numerics::face_flux(k, cL[i], cR[i]);
    if constexpr (Advect) flux += v[i] * muscl_face_value<L>(v[i], LL[i], cL[i], cR[i], RR[i]);
    F[i] = flux;
  }
}

}  // namespace

void Transport2D::rhs(const double* c, const Box& ghosted, double* f) const {
  switch (p_.limiter) {
    case Limiter::VanLeer:
      return rhs_rows<Limiter::VanLeer>(c, ghosted, f);
    case Limiter::Koren:
      return rhs_rows<Limiter::Koren>(c, ghosted, f);
    case Limiter::Minmod:
      return rhs_rows<Limiter::Minmod>(c, ghosted, f);
    case Limiter::Upwind:
      return rhs_rows<Limiter::Upwind>(c, ghosted, f);
  }
}

template <Limiter L>
void Transport2D::rhs_rows(const double* c, const Box& ghosted, double* f) const {
  const long nx = grid_.nx, ny = grid_.ny;
  const bool periodic = grid_.x_boundary == XBoundary::Periodic;
  const double inv_dx = 1.0 / grid_.dx(), inv_dy = 1.0 / grid_.dy();
  const double D_dx = p_.D * inv_dx;
  const long xs = owned_.xs, xm = owned_.xm, ys = owned_.ys, ym = owned_.ym;
  const auto n = static_cast<std::size_t>(xm);
  // Cell (xs, j) in the ghosted array; the ghost layer is kStencilWidth wide except at walls.
  auto row = [&](long j) { return c + ghosted.offset(xs, j); };
  const bool wall_left = !periodic && xs == 0, wall_right = !periodic && xs + xm == nx;

  // Total flux through the y-faces at y_j (rows j-1 | j) of the owned columns. Beyond a wall the
  // far-upwind row is replaced by the upwind row (r = 0: first order next to the wall).
  auto y_fluxes = [&](long j, double* F) {
    if (j == 0 || j == ny) {
      std::fill_n(F, n, 0.0);  // walls: zero total flux
      return;
    }
    const double *cL = row(j - 1), *cR = row(j);
    const double* LL = j - 2 >= 0 ? row(j - 2) : cL;
    const double* RR = j + 1 < ny ? row(j + 1) : cR;
    const double* v = vy_.data() + (j - ys) * xm;
    const auto& k = yfaces_[static_cast<std::size_t>(j - 1)];
    if (advect_y_) {
      y_face_fluxes<L, true>(LL, cL, cR, RR, v, k, xm, F);
    } else {
      y_face_fluxes<L, false>(LL, cL, cR, RR, v, k, xm, F);
    }
  };

  // Each face flux is computed once: x-faces row by row from a copy of the row with two cells
  // beyond each end (at a wall, copies of the wall cell: r = 0 at the face next to it), y-faces
  // carried from the row below.
  std::vector<double> padded(n + 4), fx(n + 1), below(n), above(n);
  y_fluxes(ys, below.data());
  for (long j = ys; j < ys + ym; ++j) {
    const double* r = row(j);
    std::copy_n(r, n, padded.begin() + 2);
    padded[0] = wall_left ? r[0] : r[-2];
    padded[1] = wall_left ? r[0] : r[-1];
    padded[n + 2] = wall_right ? r[xm - 1] : r[xm];
    padded[n + 3] = wall_right ? r[xm - 1] : r[xm + 1];
    x_face_fluxes<L>(padded.data(), ux_.data() + (j - ys) * (xm + 1), D_dx, xm, fx.data());
    if (wall_left) fx[0] = 0.0;  // walled x: zero total flux
    if (wall_right) fx[n] = 0.0;
    y_fluxes(j + 1, above.data());
    double* fr = f + owned_.offset(xs, j);
    for (std::size_t k = 0; k < n; ++k) {
      fr[k] = -(fx[k + 1] - fx[k]) * inv_dx - (above[k] - below[k]) * inv_dy;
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
