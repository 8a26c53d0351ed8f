#pragma once
// Contact forces of one DEM step (docs/dem.md section 1): the geometry of a contact, computed by
// one kernel for every use (the step, the stability check, the fill, the diagnostics), and the
// force each contact applies through the kernels of contact_kernels.hpp.
//
//   branch   d = x_i - x_j, minimum image in x (length l) and z (width w); exactly
//            antisymmetric: wrap(-d) = -wrap(d)
//   pair     overlap delta = r_i + r_j - |d|,  normal n = d / |d| (from j to i),
//            m_eff = m_i m_j / (m_i + m_j); in contact when |d|^2 < (r_i + r_j)^2
//   wall     a flat plane with inward normal n_w at distance s from the centre of i:
//            overlap delta = r_i - s, normal n_w, m_eff = m_i, the wall's velocity in v_ij
//   force    F = F_n + F_t (contact_force), torque on i (-r_i n) x F_t (contact_torque)
//
// Pass A of a step (pair_forces) evaluates every pair of the half neighbour list once and adds
// its force on i and n x F_t to both particles' sums (i: +F, +arm; j: -F, +arm), in fixed point:
//
//   q = round(2^40 x) (int64; x clamped to +-2^22 N, far beyond any contact of a stable run),
//
// so that every sum is exact, whatever the order of its terms and however the rows are split
// among threads (the run stays bitwise independent of the thread count; the price is a
// resolution of 2^-40 N = 9e-13 N per contact, 3e-9 of the weight of a 3 mm grain). A pair
// whose j lies in a higher thread's block adds into that particle's `cross` sums instead, with
// atomic adds (the block's own sums have one writer, its thread). Pass B takes each particle's
// sums (and its cross sums where flagged) and zeroes them. On the steps a measurement reads
// (the last step of Engine::run) pass A also stores, per list entry, the force on i and n x F_t
// (PairForce): the plane-crossing stress reads the forces the step applied instead of
// evaluating the contacts again.

#include <cmath>
#include <cstdint>
#include <limits>
#include <string_view>
#include <vector>

#include "segmix/dem/contact_kernels.hpp"
#include "segmix/dem/particles.hpp"
#include "segmix/dem/vec3.hpp"

namespace segmix::dem {

struct NeighbourList;

/// The box, periodic in x (length l) and z (width w): minimum-image displacements.
struct PeriodicBox {
  double length = 0.0;  // m, l
  double width = 0.0;   // m, w
  double half_l = 0.0;  // m, l/2
  double half_w = 0.0;  // m, w/2
  PeriodicBox() = default;
  PeriodicBox(double l, double w) : length(l), width(w), half_l(0.5 * l), half_w(0.5 * w) {}

  /// Minimum image of a displacement in x (or z), for |d| < l: exactly antisymmetric.
  double wrap_dx(double d) const noexcept {
    if (d > half_l) return d - length;
    if (d < -half_l) return d + length;
    return d;
  }
  double wrap_dz(double d) const noexcept {
    if (d > half_w) return d - width;
    if (d < -half_w) return d + width;
    return d;
  }
  /// Branch vector d = x_i - x_j from j to i (minimum image).
  Vec3 branch(double xi, double yi, double zi, double xj, double yj, double zj) const noexcept {
    return {wrap_dx(xi - xj), yi - yj, wrap_dz(zi - zj)};
  }
};

/// Geometry of one contact: overlap delta (m, > 0 in contact) and unit normal n (towards i).
struct ContactGeometry {
  double overlap = 0.0;
  Vec3 normal;
};

/// |d|^2 < (r_i + r_j)^2: the two spheres of branch d and radius sum rs overlap.
inline bool spheres_touch(Vec3 d, double rs) { return dot(d, d) < rs * rs; }

/// The contact geometry of two spheres of branch d (from j to i) and radius sum rs; false
/// (and g untouched) when they do not touch.
inline bool sphere_contact(Vec3 d, double rs, ContactGeometry& g) {
  const double d2 = dot(d, d);
  if (d2 >= rs * rs) return false;
  const double len = std::sqrt(d2);
  const double inv = 1.0 / len;
  g.normal = {d.x * inv, d.y * inv, d.z * inv};
  g.overlap = rs - len;
  return true;
}

/// Overlap of a sphere of radius r whose centre is at distance s from a wall (m; > 0: contact).
inline double wall_overlap(double r, double s) { return r - s; }

/// Force of one pair evaluation, kept per list entry for the gather pass and the measurements.
struct PairForce {
  Vec3 force;  // N, on i (j receives the negative)
  Vec3 arm;    // N, n x F_t: the torque on i is -r_i arm, on j -r_j arm
};

/// Implementation of pass A (the key dem.pair_kernel, docs/dem.md section 7): `automatic`
/// takes AVX-512 where the CPU has it, else scalar. The two give the same physics but not the
/// same bits (fused multiply-adds): each is bitwise reproducible on its own.
enum class PairKernel { automatic, scalar, avx512 };
inline constexpr std::string_view kPairKernelNames[] = {"auto", "scalar", "avx512"};

/// True when this CPU can run PairKernel::avx512 (AVX-512 F, DQ, VL and FMA).
bool avx512_available();

/// The kernel `k` resolves to on this CPU (automatic -> avx512 or scalar).
PairKernel resolve(PairKernel k);

/// Units of the fixed-point contact sums: 2^-40 N (and N for n x F_t).
inline constexpr double kForceUnits = 0x1p40;
/// A force component in those units, rounded to nearest; a NaN or a component beyond +-2^63
/// units (8.4e6 N) gives -2^63, as the AVX-512 conversion does: a blow-up stays one, which the
/// next step's skin test or the stability check reports (the sums add modulo 2^64).
inline std::int64_t to_force_units(double f) {
  const double s = f * kForceUnits;
  if (!(std::fabs(s) < 0x1p63)) return std::numeric_limits<std::int64_t>::min();
  return std::llrint(s);
}

/// Where pass A of one thread puts what it computes: the rows from `cross_from` on belong to
/// higher blocks (their sums go to the cross sums, atomically if `shared_cross`);
/// `store_pairs` also stores every entry's PairForce in list.pair (the step a measurement
/// reads).
struct PairPassTarget {
  std::int64_t cross_from = 0;
  bool store_pairs = false;
  bool shared_cross = false;  // several lower blocks may add to one cross sum (ContactSums)
};

/// Pass A over the rows [begin, end) of the half list: each entry's contact force at the current
/// positions and velocities, added to both particles' sums (and stored in list.pair if
/// target.store_pairs), with its tangential spring advanced by dt (zeroed once the pair has
/// separated). `kernel` is scalar or avx512 (resolved), the latter only where avx512_available().
void pair_forces(PairKernel kernel, const ContactCoefficients& c, double dt, const PeriodicBox& box,
                 const Particles& p, NeighbourList& list, std::int64_t begin, std::int64_t end,
                 PairPassTarget target);

/// The contact of particle i (radius ri, mass mi, velocity vi, spin wi) with a flat wall of
/// inward normal n moving at v_wall, of overlap delta > 0. Advances the wall spring (s) and
/// adds the force and torque to f and t. Returns the contact force on i.
inline Vec3 wall_contact(const ContactCoefficients& c, double dt, double delta, Vec3 n, Vec3 v_wall,
                         Vec3 vi, Vec3 wi, double ri, double mi, Vec3& s, Vec3& f, Vec3& t) {
  const Vec3 vrel = contact_velocity(vi, wi, ri, v_wall, Vec3{}, 0.0, n);
  const ContactForce cf = contact_force(c, delta, n, vrel, mi, dt, s);
  f += cf.force;
  t += contact_torque(ri, n, cf.tangential);
  return cf.force;
}

}  // namespace segmix::dem
