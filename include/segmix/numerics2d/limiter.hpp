#pragma once
// Slope limiters of the MUSCL upwind advection flux (docs/numerics2d.md).
//
// At a face with upwind cell U, far-upwind cell UU and downwind cell D, the face value is
//   c_f = c_U + (1/2) phi(r) (c_D - c_U),   r = (c_U - c_UU) / (c_D - c_U),
// with phi(r) = 0 for r <= 0 (an extremum: first-order upwind there), phi(1) = 1 (smooth
// monotone data: second order), and 0 <= phi(r) <= min(2 r, 2): the TVD region, so the
// semi-discrete advection neither creates new extrema nor leaves [0, 1].
//   minmod:   phi = max(0, min(r, 1))
//   van_leer: phi = (r + |r|) / (1 + |r|)
//   koren:    phi = max(0, min(2 r, (1 + 2 r)/3, 2))     (third-order upwind-biased where smooth)
//   upwind:   phi = 0                                     (first order; for comparison)

#include <algorithm>
#include <cmath>

#include "segmix/numerics2d/choices.hpp"

namespace segmix::numerics2d {

/// phi(r) of the chosen limiter.
inline double limiter_phi(Limiter l, double r) {
  switch (l) {
    case Limiter::VanLeer:
      return (r + std::fabs(r)) / (1.0 + std::fabs(r));
    case Limiter::Koren:
      return std::max(0.0, std::min({2.0 * r, (1.0 + 2.0 * r) / 3.0, 2.0}));
    case Limiter::Minmod:
      return std::max(0.0, std::min(r, 1.0));
    case Limiter::Upwind:
      return 0.0;
  }
  return 0.0;
}

/// Limited correction (1/2) phi(r) (c_D - c_U) written without dividing by zero: when
/// c_D = c_U the correction is zero whatever r is (phi is bounded by 2).
inline double limited_correction(Limiter l, double c_UU, double c_U, double c_D) {
  const double downwind = c_D - c_U;
  if (downwind == 0.0) return 0.0;
  return 0.5 * limiter_phi(l, (c_U - c_UU) / downwind) * downwind;
}

/// Upwind MUSCL face value for a face velocity w: cells L, R on either side of the face, LL
/// beyond L and RR beyond R (w > 0 uses LL, L, R; w < 0 uses RR, R, L).
inline double muscl_face_value(Limiter l, double w, double c_LL, double c_L, double c_R,
                               double c_RR) {
  return w >= 0.0 ? c_L + limited_correction(l, c_LL, c_L, c_R)
                  : c_R + limited_correction(l, c_RR, c_R, c_L);
}

}  // namespace segmix::numerics2d
