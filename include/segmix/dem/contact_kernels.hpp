#pragma once
// Pointwise DEM kernels (docs/dem.md section 1; manuscript appendix): the linear spring-dashpot
// contact with Cundall-Strack tangential spring history, the wall contact (same law, flat
// frictional plane, m_eff = m_particle) and the streamwise stabilising force. Plain scalars and
// Vec3 in, forces out: the engine calls them in its hot loop and the tests call them alone.
//
//   F_n  = [k_n delta - 2 gamma_n m_eff (v_ij . n)] n                     n from j to i
//   F_t  = -min(|k_t beta + 2 gamma_t m_eff v_t|, mu |F_n|) unit(k_t beta + 2 gamma_t m_eff v_t)
//   beta = integral of v_t over the contact's life, rotated into the current tangent plane each
//          step (normal part removed, length kept) and truncated to k_t |beta| <= mu |F_n|
//          while sliding
//   k_n  = [(pi/t_c)^2 + gamma_n^2] m_eff,  gamma_n = -ln(e)/t_c,  k_t = 2/7 k_n,
//   gamma_t = 2/7 gamma_n
//   torque on i: (-r_i n) x F_t
//
// Because k_n scales with m_eff every pair has the same collision time t_c and restitution e.
//
// Exact antisymmetry: evaluating the kernel for (j, i) with n -> -n, v_ij -> -v_ij and
// beta -> -beta gives exactly the negated force (every operation is odd under the sign flip and
// round-to-nearest is symmetric), so a full neighbour list that computes each pair from both
// sides keeps Newton's third law bitwise.

#include <cmath>
#include <numbers>

#include "segmix/dem/vec3.hpp"

namespace segmix::dem {

/// The contact law's physical parameters (manuscript appendix values as defaults).
struct ContactLaw {
  double collision_time = 1.25e-4;  // s, binary collision time t_c > 0; default 1.25e-4
  double restitution = 0.8;         // -, normal restitution e in (0, 1]; default 0.8
  double friction = 0.4;            // -, Coulomb friction mu >= 0; default 0.4
};

/// Per-unit-effective-mass coefficients of a ContactLaw (computed once per run; multiply by
/// m_eff per contact).
struct ContactCoefficients {
  double kn_per_mass = 0.0;  // 1/s^2, (pi/t_c)^2 + gamma_n^2
  double two_gamma_n = 0.0;  // 1/s, 2 gamma_n
  double kt_per_mass = 0.0;  // 1/s^2, 2/7 of kn_per_mass
  double two_gamma_t = 0.0;  // 1/s, 2 gamma_t = 2 (2/7) gamma_n
  double mu = 0.0;           // -, friction coefficient
};

/// gamma_n = -ln(e)/t_c in 1/s.
inline double normal_damping_rate(const ContactLaw& law) {
  return -std::log(law.restitution) / law.collision_time;
}

inline ContactCoefficients make_coefficients(const ContactLaw& law) {
  const double gamma_n = normal_damping_rate(law);
  const double omega = std::numbers::pi / law.collision_time;
  ContactCoefficients c;
  c.kn_per_mass = omega * omega + gamma_n * gamma_n;
  c.two_gamma_n = 2.0 * gamma_n;
  c.kt_per_mass = (2.0 / 7.0) * c.kn_per_mass;
  c.two_gamma_t = 2.0 * (2.0 / 7.0) * gamma_n;
  c.mu = law.friction;
  return c;
}

/// m_eff = m_i m_j / (m_i + m_j) in kg (symmetric bitwise in i, j).
inline double effective_mass(double m_i, double m_j) { return m_i * m_j / (m_i + m_j); }

/// Velocity of i relative to j at the contact point (translation and rotation), m/s.
/// n is the unit normal from j to i; r_i, r_j are the radii (r_j = 0 and w_j = 0 for a wall).
/// The contact point on i is at x_i - r_i n, on j at x_j + r_j n.
inline Vec3 contact_velocity(Vec3 v_i, Vec3 w_i, double r_i, Vec3 v_j, Vec3 w_j, double r_j,
                             Vec3 n) {
  return (v_i - v_j) - cross(r_i * w_i + r_j * w_j, n);
}

/// Result of one contact evaluation: the total force on i and its tangential part (for the
/// torque (-r_i n) x tangential).
struct ContactForce {
  Vec3 force;           // N, F_n + F_t on i
  Vec3 tangential;      // N, F_t on i
  double normal = 0.0;  // N, signed normal magnitude k_n delta - 2 gamma_n m_eff v_n
};

/// Evaluate the contact of overlap delta > 0 (m), unit normal n (j to i), relative contact
/// velocity v_ij (m/s), effective mass m_eff (kg), time step dt (s). `spring` (m) is the stored
/// tangential displacement beta: on entry the previous step's value, on exit the current one
/// (rotated into the tangent plane, incremented by v_t dt, truncated while sliding).
inline ContactForce contact_force(const ContactCoefficients& c, double delta, Vec3 n, Vec3 v_ij,
                                  double m_eff, double dt, Vec3& spring) {
  const double v_n = dot(v_ij, n);
  const double f_n = (c.kn_per_mass * delta - c.two_gamma_n * v_n) * m_eff;
  const Vec3 v_t = v_ij - v_n * n;

  // Rotate the stored spring into the current tangent plane, keeping its length.
  Vec3 s = spring;
  const double s2_old = dot(s, s);
  if (s2_old > 0.0) {
    s -= dot(s, n) * n;
    const double s2_new = dot(s, s);
    if (s2_new > 0.0) s = std::sqrt(s2_old / s2_new) * s;
  }
  s += dt * v_t;

  const double k_t = c.kt_per_mass * m_eff;
  const double eta_t = c.two_gamma_t * m_eff;
  Vec3 f_t = -(k_t * s + eta_t * v_t);
  const double f_t2 = dot(f_t, f_t);
  const double f_cap = c.mu * std::fabs(f_n);
  if (f_t2 > f_cap * f_cap) {
    // Sliding: cap the force at mu |F_n| along the trial direction and truncate the spring so
    // that k_t |beta| <= mu |F_n| (Coulomb).
    f_t = (f_cap / std::sqrt(f_t2)) * f_t;
    const double ks2 = k_t * k_t * dot(s, s);
    if (ks2 > f_cap * f_cap) s = (f_cap / std::sqrt(ks2)) * s;
  }
  spring = s;
  return {f_n * n + f_t, f_t, f_n};
}

/// Torque on i (N m) from the tangential force f_t acting at -r_i n from its centre.
inline Vec3 contact_torque(double r_i, Vec3 n, Vec3 f_t) { return cross((-r_i) * n, f_t); }

/// The particle-independent factor k_A / (gdot d_bar) of the stabilising coefficient, in s/m
/// (computed once per step, outside the particle loop).
inline double stabilising_scale(double gain, double shear_rate, double d_bar) {
  return gain / (shear_rate * d_bar);
}

/// Stabilising-force coefficient A_i = [k_A / (gdot d_bar)] P(y) d_i^2 in N s/m, from its
/// scale (stabilising_scale), the local pressure P(y) (Pa) and the diameter d_i (m).
inline double stabilising_coefficient(double scale, double local_pressure, double d_i) {
  return scale * local_pressure * (d_i * d_i);
}

/// A_i = k_A P(y) d_i^2 / (gdot d_bar) in N s/m (docs/dem.md section 1).
inline double stabilising_coefficient(double gain, double local_pressure, double d_i,
                                      double shear_rate, double d_bar) {
  return stabilising_coefficient(stabilising_scale(gain, shear_rate, d_bar), local_pressure, d_i);
}

/// Streamwise stabilising force F_x = A (gdot y - u_x) in N.
inline double stabilising_force(double A, double shear_rate, double y, double u_x) {
  return A * (shear_rate * y - u_x);
}

}  // namespace segmix::dem
