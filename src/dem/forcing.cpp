// The forcing terms (include/segmix/dem/forcing.hpp, docs/dem.md sections 1-3): the stabilising
// drag's coefficients for a block of particles, and each term's checkpoint group, field by
// field (docs/dem.md section 5).
#include "segmix/dem/forcing.hpp"

#include "segmix/dem/particles.hpp"
#include "segmix/io/hdf5_group.hpp"

namespace segmix::dem {

void TopWall::write_checkpoint(const io::H5Group& g) const {
  g.write_scalar("y", y, "m");
  g.write_scalar("vy", vy, "m/s");
  g.write_scalar("ux", ux, "m/s");
  g.write_scalar("mass", mass, "kg");
  g.write_scalar("force", force, "N");
  g.describe("force", "y-force of the particles on the wall at the last evaluation");
  g.write_flag("fixed", fixed);
  g.describe("fixed", "1 while the wall is held in place (first settling stage)");
  g.write_scalar("damping", damping, "1/s");
  g.describe("damping", "drag rate on vy, while settling only");
}

TopWall TopWall::read_checkpoint(const io::H5Group& g) {
  TopWall w;
  w.y = g.read_scalar_double("y", "m");
  w.vy = g.read_scalar_double("vy", "m/s");
  w.ux = g.read_scalar_double("ux", "m/s");
  w.mass = g.read_scalar_double("mass", "kg");
  w.force = g.read_scalar_double("force", "N");
  w.fixed = g.read_flag("fixed");
  w.damping = g.read_scalar_double("damping", "1/s");
  return w;
}

void Stabiliser::add(const Particles& p, std::int64_t begin, std::int64_t end,
                     LinearForceBlock& out) const {
  // A_i = k_A P(y_i) d_i^2 / (gdot d_bar), the particle-independent parts once per block
  const double scale = stabilising_scale(gain, shear_rate, d_bar);
  const double p_bottom = p_top + rho_B_g * height;  // P(0)
  const double rg = rho_B_g, gdot = shear_rate;
  // (locals and restrict: the block's rows alias neither the particle arrays nor this term, so
  // the loop vectorises)
  const double* __restrict Y = p.y.data() + begin;
  const double* __restrict R = p.radius.data() + begin;
  double* __restrict Ax = out.A[0];
  double* __restrict bx = out.b[0];
  const std::int64_t n = end - begin;
  for (std::int64_t k = 0; k < n; ++k) {
    const double A = stabilising_coefficient(scale, p_bottom - rg * Y[k], 2.0 * R[k]);
    Ax[k] += A;
    bx[k] += A * gdot * Y[k];
  }
}

void Stabiliser::write_checkpoint(const io::H5Group& g) const {
  g.write_flag("active", active);
  g.write_scalar("gain", gain, "1");
  g.write_scalar("shear_rate", shear_rate, "1/s");
  g.write_scalar("d_bar", d_bar, "m");
  g.write_scalar("p_top", p_top, "Pa");
  g.write_scalar("rho_B_g", rho_B_g, "Pa/m");
  g.write_scalar("height", height, "m");
}

void Stabiliser::read_checkpoint(const io::H5Group& g) {
  // every field read before any is replaced: a refused group leaves the term as it was
  const bool a = g.read_flag("active");
  const double k = g.read_scalar_double("gain", "1");
  const double s = g.read_scalar_double("shear_rate", "1/s");
  const double d = g.read_scalar_double("d_bar", "m");
  const double pt = g.read_scalar_double("p_top", "Pa");
  const double rg = g.read_scalar_double("rho_B_g", "Pa/m");
  const double h = g.read_scalar_double("height", "m");
  active = a;
  gain = k;
  shear_rate = s;
  d_bar = d;
  p_top = pt;
  rho_B_g = rg;
  height = h;
}

}  // namespace segmix::dem
