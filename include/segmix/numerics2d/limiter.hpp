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

/// Limited correction (1/2) phi(r) (c_D - c_U) from the upwind slope a = c_U - c_UU and the
/// downwind slope b = c_D - c_U (r = a/b), written without dividing by b: phi(r) = 0 unless
/// a b > 0, and then a, b have one sign and
///   van Leer:  (1/2) phi b = a b / (a + b)                          (the harmonic mean)
///   minmod:    (1/2) phi b = (1/2) sign(b) min(|a|, |b|)
///   Koren:     (1/2) phi b = (1/2) sign(b) min(2|a|, (|b| + 2|a|)/3, 2|b|).
/// Branch-free, so the operator's cost does not depend on the data: a rank owning the smooth
/// part of the field would otherwise wait for one owning the fronts (measured: 1.5x more
/// right-hand-side time on one of two ranks). The division of van Leer is always done, by 1
/// where the correction is zero, so that it never traps and the loop vectorises.
template <Limiter L>
inline double limited_correction(double a, double b) {
  const double p = a * b;
  if constexpr (L == Limiter::VanLeer) {
    const double q = p / (p > 0.0 ? a + b : 1.0);
    return p > 0.0 ? q : 0.0;
  } else if constexpr (L == Limiter::Minmod) {
    return p > 0.0 ? std::copysign(0.5 * std::min(std::fabs(a), std::fabs(b)), b) : 0.0;
  } else if constexpr (L == Limiter::Koren) {
    const double aa = std::fabs(a), ab = std::fabs(b);
    const double m = std::min({2.0 * aa, (ab + 2.0 * aa) / 3.0, 2.0 * ab});
    return p > 0.0 ? std::copysign(0.5 * m, b) : 0.0;
  } else {
    return 0.0;
  }
}

/// Upwind MUSCL face value for a face velocity w: cells L, R on either side of the face, LL
/// beyond L and RR beyond R (w >= 0 uses LL, L, R; w < 0 uses RR, R, L). The upwind side is
/// chosen by selects, not branches (see limited_correction).
template <Limiter L>
inline double muscl_face_value(double w, double c_LL, double c_L, double c_R, double c_RR) {
  const bool forward = w >= 0.0;
  const double c_UU = forward ? c_LL : c_RR, c_U = forward ? c_L : c_R, c_D = forward ? c_R : c_L;
  return c_U + limited_correction<L>(c_U - c_UU, c_D - c_U);
}

/// The same, limiter chosen at run time.
inline double muscl_face_value(Limiter l, double w, double c_LL, double c_L, double c_R,
                               double c_RR) {
  switch (l) {
    case Limiter::VanLeer:
      return muscl_face_value<Limiter::VanLeer>(w, c_LL, c_L, c_R, c_RR);
    case Limiter::Koren:
      return muscl_face_value<Limiter::Koren>(w, c_LL, c_L, c_R, c_RR);
    case Limiter::Minmod:
      return muscl_face_value<Limiter::Minmod>(w, c_LL, c_L, c_R, c_RR);
    case Limiter::Upwind:
      break;
  }
  return muscl_face_value<Limiter::Upwind>(w, c_LL, c_L, c_R, c_RR);
}

}  // namespace segmix::numerics2d
