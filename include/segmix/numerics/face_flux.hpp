#pragma once
// Exponentially fitted face flux for the segregation-diffusion flux  F = S gdot c (1 - c) - D c_y.
//
// Between cells L (below) and R (above) a distance dy apart, with face Peclet number
//   Pe = (gdot / D) * integral_{y_L}^{y_R} S(y) dy,
//   F  = a c_L (1 - c_R) - b c_R (1 - c_L),    a = (D/dy) B(-Pe),  b = (D/dy) B(Pe),
// B(x) = x / (e^x - 1) the Bernoulli function. Properties (proofs in docs/numerics.md):
//  * a, b > 0 for every Pe, so the semi-discrete scheme keeps c in [0, 1] at any cell Peclet;
//  * F = 0 exactly when logit(c_R) - logit(c_L) = Pe: the discrete steady state is the exact
//    zero-flux profile (E1/E2) sampled at cell centres, up to the discrete mass constraint;
//  * for smooth c, F = S gdot c(1-c) - D c_y + O(dy^2): second order.
// It reduces to the Scharfetter-Gummel flux when c(1-c) is linearised, and to central
// differences of D c_y when S = 0 (Pe = 0, a = b = D/dy).

namespace segmix::numerics {

/// Face coefficients a = (D/dy) B(-Pe), b = (D/dy) B(Pe), in m/s.
struct FaceCoefficients {
  double a;
  double b;
};

FaceCoefficients face_coefficients(double D, double dy, double peclet);

/// F in m/s (flux of rising-species volume fraction per unit area, upward positive).
inline double face_flux(FaceCoefficients k, double cL, double cR) {
  return k.a * cL * (1.0 - cR) - k.b * cR * (1.0 - cL);
}
/// dF/dc_L.
inline double face_flux_dcL(FaceCoefficients k, double cR) { return k.a * (1.0 - cR) + k.b * cR; }
/// dF/dc_R.
inline double face_flux_dcR(FaceCoefficients k, double cL) { return -k.a * cL - k.b * (1.0 - cL); }

}  // namespace segmix::numerics
