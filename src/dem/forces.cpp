// Pass A of a DEM step (include/segmix/dem/forces.hpp): every pair of the half neighbour list,
// once, through the one contact geometry (minimum image, overlap, normal) and the
// spring-dashpot kernel of contact_kernels.hpp:
//
//   d = wrap(x_i - x_j),  delta = r_i + r_j - |d|,  n = d/|d|,
//   v_ij = (v_i - v_j) - (r_i w_i + r_j w_j) x n,  m_eff = m_i m_j/(m_i + m_j),
//   F = contact_force(delta, n, v_ij, m_eff),  added with n x F_t to the sums of i (+) and j
//   (-F, +arm) in fixed point (add_contact), and stored in the pair's entry on a measured step.
//
// Each entry and its spring are written by the thread that owns its row and by no one else;
// the sums of a particle in a higher thread's block are its cross sums, added atomically.
#include "segmix/dem/forces.hpp"

#include "detail/pair_force_passes.hpp"
#include "segmix/dem/engine.hpp"

namespace segmix::dem {

bool avx512_available() {
  static const bool available = detail::avx512_pair_forces_available();
  return available;
}

PairKernel resolve(PairKernel k) {
  if (k != PairKernel::automatic) return k;
  return avx512_available() ? PairKernel::avx512 : PairKernel::scalar;
}

void pair_forces(PairKernel kernel, const ContactCoefficients& c, double dt,
                 const PeriodicBox& periodic_box, const Particles& p, NeighbourList& list,
                 std::int64_t begin, std::int64_t end, PairPassTarget target) {
  if (kernel == PairKernel::avx512)
    detail::avx512_pair_forces(c, dt, periodic_box, p, list, begin, end, target);
  else
    detail::scalar_pair_forces(c, dt, periodic_box, p, list, begin, end, target);
}

namespace detail {

void scalar_pair_forces(const ContactCoefficients& c, double dt, const PeriodicBox& periodic_box,
                        const Particles& p, NeighbourList& list, std::int64_t begin,
                        std::int64_t end, PairPassTarget target) {
  const PeriodicBox box = periodic_box;  // a local copy stays in registers through the loop
  const double* __restrict X = p.x.data();
  const double* __restrict Y = p.y.data();
  const double* __restrict Z = p.z.data();
  const double* __restrict VX = p.vx.data();
  const double* __restrict VY = p.vy.data();
  const double* __restrict VZ = p.vz.data();
  const double* __restrict WX = p.wx.data();
  const double* __restrict WY = p.wy.data();
  const double* __restrict WZ = p.wz.data();
  const double* __restrict R = p.radius.data();
  const double* __restrict M = p.mass.data();
  const std::int64_t* __restrict OFF = list.offset.data();
  const std::int32_t* __restrict NB = list.neighbour.data();
  Vec3* __restrict SP = list.spring.data();
  PairForce* __restrict PF = list.pair.data();
  const ContactSums sums(list, target.cross_from, target.shared_cross);

  for (std::int64_t i = begin; i < end; ++i) {
    const double xi = X[i], yi = Y[i], zi = Z[i];
    const double ri = R[i], mi = M[i];
    for (std::int64_t k = OFF[i]; k < OFF[i + 1]; ++k) {
      const std::int32_t j = NB[k];
      ContactGeometry g;
      if (!sphere_contact(box.branch(xi, yi, zi, X[j], Y[j], Z[j]), ri + R[j], g)) {
        if (target.store_pairs) PF[k] = PairForce{};
        if (SP[k].x != 0.0 || SP[k].y != 0.0 || SP[k].z != 0.0) SP[k] = Vec3{};
        continue;
      }
      const Vec3 vrel =
          contact_velocity({VX[i], VY[i], VZ[i]}, {WX[i], WY[i], WZ[i]}, ri, {VX[j], VY[j], VZ[j]},
                           {WX[j], WY[j], WZ[j]}, R[j], g.normal);
      const double meff = effective_mass(mi, M[j]);
      const ContactForce cf = contact_force(c, g.overlap, g.normal, vrel, meff, dt, SP[k]);
      const PairForce pf{cf.force, cross(g.normal, cf.tangential)};
      if (target.store_pairs) PF[k] = pf;
      const std::int64_t q[6] = {to_force_units(pf.force.x), to_force_units(pf.force.y),
                                 to_force_units(pf.force.z), to_force_units(pf.arm.x),
                                 to_force_units(pf.arm.y),   to_force_units(pf.arm.z)};
      sums.add(static_cast<std::int32_t>(i), j, q);
    }
  }
}

}  // namespace detail

}  // namespace segmix::dem
