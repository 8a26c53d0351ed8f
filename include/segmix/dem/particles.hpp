#pragma once
// Particles: structure-of-arrays storage of the DEM state, kept sorted by cell at every
// neighbour-list rebuild so that neighbours are close in memory. Every per-particle array lives
// here and only here, so one permutation (Particles::permute) reorders all of them together.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace segmix::dem {

struct Particles {
  // kinematics
  std::vector<double> x, y, z;     // m, position (x in [0, l), z in [0, w) after each step)
  std::vector<double> vx, vy, vz;  // m/s, velocity
  std::vector<double> wx, wy, wz;  // rad/s, angular velocity
  // forces of the last force evaluation
  // properties
  std::vector<double> radius;         // m
  std::vector<double> mass;           // kg
  std::vector<double> inv_mass;       // 1/kg
  std::vector<double> inv_inertia;    // 1/(kg m^2), I = (2/5) m r^2
  std::vector<std::int32_t> species;  // 0 = sinking species, 1 = rising species
  std::vector<std::int32_t> id;       // stable identity (insertion order)
  // periodic images crossed (unwrapped x = x + image_x l)
  std::vector<std::int32_t> image_x, image_z;
  // tangential spring history of the wall contacts (bottom, top), m
  std::vector<double> sbx, sby, sbz, stx, sty, stz;
  // positions at the last neighbour-list build (for the Verlet-skin test), m
  std::vector<double> x_ref, y_ref, z_ref;
  // top-wall force contributions of the last force evaluation (N, y component on the wall)
  std::vector<double> top_force;
  std::vector<double> bottom_force;
  // unwrapped z at the start of shear (MSD origin), m
  std::vector<double> z_origin;

  std::size_t size() const noexcept { return x.size(); }

  /// Append a particle at rest (density rho kg/m^3, radius r m) with the given identity.
  void add(double px, double py, double pz, double r, double rho, std::int32_t spec,
           std::int32_t ident);

  /// Reorder every array: new index k holds old particle order[k]. The scratch vectors are
  /// reused buffers (no allocation once they have grown to size()).
  void permute(std::span<const std::int32_t> order, std::vector<double>& scratch_d,
               std::vector<std::int32_t>& scratch_i);

  /// Visit every double array (for serialisation and permutation) and every int array.
  template <class FD, class FI>
  void for_each_array(FD&& fd, FI&& fi) {
    for (auto* a :
         {&x,      &y,     &z,        &vx,          &vy,        &vz,           &wx,      &wy,  &wz,
          &radius, &mass,  &inv_mass, &inv_inertia, &sbx,       &sby,          &sbz,     &stx, &sty,
          &stz,    &x_ref, &y_ref,    &z_ref,       &top_force, &bottom_force, &z_origin})
      fd(*a);
    for (auto* a : {&species, &id, &image_x, &image_z}) fi(*a);
  }
};

}  // namespace segmix::dem
