#pragma once
// Semi-discrete finite-volume operator of the 1D segregation-diffusion equation
//
//   dc/dt = -dF/dy,   F = S(y) gdot c (1 - c) - D(y) dc/dy,   F = 0 at y = 0 and y = h,
//
// with D(y) = D f(y), f the walls' damping (physics::WallDamping; 1 by default). At face i+1/2
// the diffusivity is D times the harmonic mean of f between the two centres and the Peclet
// number gdot int S / D(y) dy, taken as gdot (int S dy) / (D f_harmonic): exact for S uniform
// over the interval (mean-pressure mode), second order otherwise.
//
// on a uniform grid: dc_i/dt = -(F_{i+1/2} - F_{i-1/2}) / dy, with the exponentially fitted face
// flux of face_flux.hpp at interior faces and F = 0 at both walls (so sum_i c_i dy is conserved
// to round-off). The face coefficients depend only on the case (not on c) and are computed once.

#include <span>
#include <vector>

#include "segmix/numerics/face_flux.hpp"
#include "segmix/numerics/grid1d.hpp"
#include "segmix/numerics/tridiagonal_operator.hpp"
#include "segmix/physics/closures.hpp"
#include "segmix/physics/segregation_field.hpp"

namespace segmix::numerics {

class SegregationDiffusion1D final : public TridiagonalOperator {
 public:
  /// shear_rate: 1/s, > 0; D: m^2/s, > 0 (the bulk's, with `damping` at the walls).
  SegregationDiffusion1D(Grid1D grid, const physics::SegregationField& field, double shear_rate,
                         double D, const physics::WallDamping& damping = {});

  std::size_t size() const override { return grid_.cells; }
  void rhs(std::span<const double> c, std::span<double> dcdt) const override;
  void jacobian(std::span<const double> c, std::span<double> lower, std::span<double> diag,
                std::span<double> upper) const override;

  const Grid1D& grid() const { return grid_; }
  /// Coefficients of the cells-1 interior faces, bottom to top.
  std::span<const FaceCoefficients> faces() const { return faces_; }
  /// Face Peclet numbers, bottom to top (for diagnostics and docs).
  std::span<const double> face_peclet() const { return peclet_; }

 private:
  Grid1D grid_;
  std::vector<FaceCoefficients> faces_;
  std::vector<double> peclet_;
};

/// Cell values of the initial conditions. Each returns cell averages, so the discrete mass is
/// exactly c0 h for the step profiles (the cell holding the interface gets its volume fraction).
std::vector<double> uniform_profile(const Grid1D& grid, double c0);
/// Rising species (amount c0 h) on top: c = 1 for y > (1 - c0) h, 0 below.
std::vector<double> rising_top_profile(const Grid1D& grid, double c0);
/// Rising species at the bottom: c = 1 for y < c0 h, 0 above.
std::vector<double> rising_bottom_profile(const Grid1D& grid, double c0);

/// Depth-integrated quantities.
double total_amount(const Grid1D& grid, std::span<const double> c);  // m, integral of c dy
/// yR = (yR_bar - h/2)/(h/4), yR_bar = integral y c dy / integral c dy (docs/model.md section 4).
double segregation_index(const Grid1D& grid, std::span<const double> c);

}  // namespace segmix::numerics
