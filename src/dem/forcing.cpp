// The forcing terms' groups of a checkpoint (include/segmix/dem/forcing.hpp, docs/dem.md
// section 5): the top wall's state and the stabilising drag's constants, field by field.
#include "segmix/dem/forcing.hpp"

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

void Stabiliser::write_checkpoint(const io::H5Group& g) const {
  g.write_flag("active", active);
  g.write_scalar("gain", gain, "1");
  g.write_scalar("shear_rate", shear_rate, "1/s");
  g.write_scalar("d_bar", d_bar, "m");
  g.write_scalar("p_top", p_top, "Pa");
  g.write_scalar("rho_B_g", rho_B_g, "Pa/m");
  g.write_scalar("height", height, "m");
}

Stabiliser Stabiliser::read_checkpoint(const io::H5Group& g) {
  Stabiliser s;
  s.active = g.read_flag("active");
  s.gain = g.read_scalar_double("gain", "1");
  s.shear_rate = g.read_scalar_double("shear_rate", "1/s");
  s.d_bar = g.read_scalar_double("d_bar", "m");
  s.p_top = g.read_scalar_double("p_top", "Pa");
  s.rho_B_g = g.read_scalar_double("rho_B_g", "Pa/m");
  s.height = g.read_scalar_double("height", "m");
  return s;
}

}  // namespace segmix::dem
