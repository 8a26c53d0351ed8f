#include "segmix/numerics/segregation_diffusion_1d.hpp"

#include <algorithm>
#include <cassert>

#include "segmix/physics/closures.hpp"
#include "segmix/physics/segregation_index.hpp"

namespace segmix::numerics {

FaceCoefficients face_coefficients(double D, double dy, double peclet) {
  const double k = D / dy;
  return {k * physics::bernoulli(-peclet), k * physics::bernoulli(peclet)};
}

std::vector<double> Grid1D::centers() const {
  std::vector<double> y(cells);
  for (std::size_t i = 0; i < cells; ++i) y[i] = center(i);
  return y;
}

SegregationDiffusion1D::SegregationDiffusion1D(Grid1D grid, const physics::SegregationField& field,
                                               double shear_rate, double D_bulk,
                                               const physics::WallDamping& damping)
    : grid_(grid) {
  const std::size_t n = grid_.cells;
  faces_.resize(n - 1);
  peclet_.resize(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    // Pe over the centre-to-centre interval: the exact integral of S, so a cutoff inside the
    // interval and the P^(-1/2) variation are both integrated exactly.
    const double D = damping.damped()
                         ? D_bulk * damping.harmonic_mean(grid_.center(i), grid_.center(i + 1))
                         : D_bulk;
    peclet_[i] = shear_rate / D * field.integral(grid_.center(i), grid_.center(i + 1));
    faces_[i] = face_coefficients(D, grid_.dy(), peclet_[i]);
  }
}

void SegregationDiffusion1D::rhs(std::span<const double> c, std::span<double> dcdt) const {
  const std::size_t n = grid_.cells;
  assert(c.size() == n && dcdt.size() == n);
  const double inv_dy = 1.0 / grid_.dy();
  double flux_below = 0.0;  // wall: zero total flux
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double flux_above = face_flux(faces_[i], c[i], c[i + 1]);
    dcdt[i] = (flux_below - flux_above) * inv_dy;
    flux_below = flux_above;
  }
  dcdt[n - 1] = flux_below * inv_dy;  // top wall: zero flux
}

void SegregationDiffusion1D::jacobian(std::span<const double> c, std::span<double> lower,
                                      std::span<double> diag, std::span<double> upper) const {
  const std::size_t n = grid_.cells;
  const double inv_dy = 1.0 / grid_.dy();
  std::fill(diag.begin(), diag.end(), 0.0);
  lower[0] = 0.0;
  upper[n - 1] = 0.0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    // Face i+1/2 enters rhs_i with sign -1 and rhs_{i+1} with sign +1.
    const double dF_dcL = face_flux_dcL(faces_[i], c[i + 1]) * inv_dy;
    const double dF_dcR = face_flux_dcR(faces_[i], c[i]) * inv_dy;
    diag[i] -= dF_dcL;
    upper[i] = -dF_dcR;
    lower[i + 1] = dF_dcL;
    diag[i + 1] += dF_dcR;
  }
}

std::vector<double> uniform_profile(const Grid1D& grid, double c0) {
  return std::vector<double>(grid.cells, c0);
}

namespace {
// Cell averages of the indicator of [lo, hi].
std::vector<double> layer_profile(const Grid1D& grid, double lo, double hi) {
  std::vector<double> c(grid.cells);
  for (std::size_t i = 0; i < grid.cells; ++i) {
    const double a = grid.face(i), b = grid.face(i + 1);
    c[i] = std::max(0.0, std::min(b, hi) - std::max(a, lo)) / grid.dy();
  }
  return c;
}
}  // namespace

std::vector<double> rising_top_profile(const Grid1D& grid, double c0) {
  return layer_profile(grid, (1.0 - c0) * grid.height, grid.height);
}

std::vector<double> rising_bottom_profile(const Grid1D& grid, double c0) {
  return layer_profile(grid, 0.0, c0 * grid.height);
}

double total_amount(const Grid1D& grid, std::span<const double> c) {
  double s = 0.0;
  for (double v : c) s += v;
  return s * grid.dy();
}

double segregation_index(const Grid1D& grid, std::span<const double> c) {
  physics::RisingMoments m;
  for (std::size_t i = 0; i < c.size(); ++i) m.add(grid.center(i), c[i]);
  return physics::segregation_index(m, grid.height);
}

}  // namespace segmix::numerics
