#pragma once
// Forcing terms the shear cell adds to the particles' step (docs/dem.md sections 1 and 2), each
// with its state and its update rule; the engine applies them in pass B.
//
//   stabilising drag  F_x = A_i (gdot y - u_x),  A_i = k_A P(y) d_i^2 / (gdot d_bar),
//                     P(y) = P + rho_B g (h_s - y)  (contact_kernels.hpp: stabilising_*),
//                     taken implicitly in u_x, stable for any gain:
//                       u_x(n+1) = [u_x(n) + (F_x,other + A gdot y) dt/m] / (1 + A dt/m)
//   massive top wall  M dv/dt = F_push - M g - M c v  (c: drag rate, while settling only),
//                     symplectic Euler with the drag implicit:
//                       v(n+1) = [v(n) + (F_push - M g)/M dt] / (1 + c dt),  y += v(n+1) dt
//                     F_push is the exact (fixed-point) sum of the particles' push, so every
//                     thread advancing its own copy gets the same bits.
//
// Each writes and reads its own group of a checkpoint (docs/dem.md section 5).

#include "segmix/dem/contact_kernels.hpp"

namespace segmix::io {
class H5Group;
}

namespace segmix::dem {

/// The top wall: a flat frictional plane of mass M, free in y, translating at ux in x.
struct TopWall {
  double y = 0.0;        // m, position
  double vy = 0.0;       // m/s, vertical velocity
  double ux = 0.0;       // m/s, imposed streamwise velocity
  double mass = 0.0;     // kg, M = P l w / g
  double force = 0.0;    // N, y-force of the particles on the wall at the last evaluation
  bool fixed = false;    // held in place (not integrated), e.g. while the bed first settles
  double damping = 0.0;  // 1/s, drag rate on vy (implicit), used only while settling; default 0

  /// One step under the particles' push (N, upward), gravity g (m/s^2), time step dt (s).
  void advance(double push, double gravity, double dt) {
    force = push;
    if (mass > 0.0 && !fixed) {
      const double fy = force - mass * gravity;
      vy = (vy + fy / mass * dt) / (1.0 + damping * dt);
      y += vy * dt;
    }
  }

  /// Every field, to / from the checkpoint group `g` (read: config::InputError if one is
  /// missing or of other units).
  void write_checkpoint(const io::H5Group& g) const;
  static TopWall read_checkpoint(const io::H5Group& g);
};

/// Streamwise stabilising drag F_x = A_i (gdot y - u_x), A_i = k_A P(y) d_i^2/(gdot d_bar),
/// P(y) = P_top + rho_B g (h - y).
struct Stabiliser {
  bool active = false;      // applied only while shearing
  double gain = 0.0;        // -, k_A
  double shear_rate = 0.0;  // 1/s, gdot
  double d_bar = 0.0;       // m
  double p_top = 0.0;       // Pa, overburden P
  double rho_B_g = 0.0;     // Pa/m, rho_B g
  double height = 0.0;      // m, h

  /// The drag's constants for a pass over the particles (computed once, outside the loop).
  struct Pass {
    double scale = 0.0;       // s/m, k_A / (gdot d_bar)
    double p_bottom = 0.0;    // Pa, P(0) = P_top + rho_B g h
    double rho_B_g = 0.0;     // Pa/m
    double shear_rate = 0.0;  // 1/s
    /// A_i (N s/m) of a particle of radius r at height y.
    double coefficient(double y, double r) const {
      return stabilising_coefficient(scale, p_bottom - rho_B_g * y, 2.0 * r);
    }
    /// u_x(n+1) with the drag implicit: the other forces f_x (N), a = dt/m (s/kg).
    double implicit_velocity(double u, double f_x, double A, double y, double a) const {
      return (u + (f_x + A * shear_rate * y) * a) / (1.0 + A * a);
    }
  };
  Pass pass() const {
    return {active ? stabilising_scale(gain, shear_rate, d_bar) : 0.0, p_top + rho_B_g * height,
            rho_B_g, shear_rate};
  }

  /// Every field, to / from the checkpoint group `g` (as TopWall's).
  void write_checkpoint(const io::H5Group& g) const;
  static Stabiliser read_checkpoint(const io::H5Group& g);
};

}  // namespace segmix::dem
