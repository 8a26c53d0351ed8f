#pragma once
// Particles: structure-of-arrays storage of the DEM state, kept sorted by cell at every
// neighbour-list rebuild so that neighbours are close in memory. Every per-particle array lives
// here and only here, so one permutation (Particles::permute) reorders all of them together.
// The particles write and read their own group of a checkpoint (docs/dem.md section 5).

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace segmix::io {
class H5Group;
}

namespace segmix::dem {

/// Rows [begin, end) of the particle arrays; the default is every row (end is clipped to the
/// count by whoever reads it: Rows::clip).
struct Rows {
  std::size_t begin = 0;
  std::size_t end = std::numeric_limits<std::size_t>::max();
  Rows clip(std::size_t n) const noexcept { return {std::min(begin, n), std::min(end, n)}; }
};

/// Grains glued to the walls (rough walls, docs/dem.md section 2): the first `bottom` rows of
/// the arrays sit on the bottom wall, at rest, and the last `top` rows move with the top wall.
/// They keep these places through every re-sort (Neighbours::rebuild), take part in the pair
/// contacts like any particle, and are not integrated: the engine moves them with their wall
/// and hands their contact forces to it. The free particles are the rows between.
struct WallGrains {
  std::size_t bottom = 0;
  std::size_t top = 0;
  bool any() const noexcept { return bottom + top > 0; }
  /// The free (integrated, measured) rows of n particles.
  Rows free_rows(std::size_t n) const noexcept { return {bottom, n - top}; }
};

/// The integrator's inverses of a solid sphere's mass and moment of inertia I = (2/5) m r^2
/// (the engine's step constants hold them; one formula for both).
inline double inverse_mass(double mass) { return 1.0 / mass; }
inline double inverse_inertia(double mass, double radius) {
  return 1.0 / (0.4 * mass * radius * radius);
}

struct Particles {
  // kinematics
  std::vector<double> x, y, z;     // m, position (x in [0, l), z in [0, w) after each step)
  std::vector<double> vx, vy, vz;  // m/s, velocity
  std::vector<double> wx, wy, wz;  // rad/s, angular velocity
  // forces of the last force evaluation
  // properties
  std::vector<double> radius;         // m
  std::vector<double> mass;           // kg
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
  // y at the origin of the open MSD_y window (measurements.hpp: GradientWindows), m
  std::vector<double> y_origin;

  std::size_t size() const noexcept { return x.size(); }

  /// Room for n particles in every array (no growth slack when the count is known).
  void reserve(std::size_t n) {
    for_each_array([n](std::vector<double>& a) { a.reserve(n); },
                   [n](std::vector<std::int32_t>& a) { a.reserve(n); });
  }

  /// Append a particle at rest (density rho kg/m^3, radius r m) with the given identity.
  void add(double px, double py, double pz, double r, double rho, std::int32_t spec,
           std::int32_t ident);

  /// Reorder every array: new index k holds old particle order[k]. The scratch vectors are
  /// reused buffers (no allocation once they have grown to size()).
  void permute(std::span<const std::int32_t> order, std::vector<double>& scratch_d,
               std::vector<std::int32_t>& scratch_i);

  /// Visit every double array (for permutation and sizes) and every int array.
  template <class FD, class FI>
  void for_each_array(FD&& fd, FI&& fi) {
    visit_arrays(*this, fd, fi);
  }
  template <class FD, class FI>
  void for_each_array(FD&& fd, FI&& fi) const {
    visit_arrays(*this, fd, fi);
  }

  /// Write the state to the checkpoint group `g`, one dataset per array in the present order
  /// (the neighbour list refers to it). Not written: top_force, bottom_force (outputs of the last
  /// force evaluation, which the first step after a restart recomputes before anything reads them).
  void write_checkpoint(const io::H5Group& g) const;
  /// The particles of a group written by write_checkpoint. Throws config::InputError (naming
  /// the file and the dataset) if an array is missing, of other units or of another length.
  static Particles read_checkpoint(const io::H5Group& g);

 private:
  template <class Self, class FD, class FI>
  static void visit_arrays(Self& p, FD& fd, FI& fi) {
    for (auto* a : {&p.x,     &p.y,     &p.z,         &p.vx,           &p.vy,       &p.vz,
                    &p.wx,    &p.wy,    &p.wz,        &p.radius,       &p.mass,     &p.sbx,
                    &p.sby,   &p.sbz,   &p.stx,       &p.sty,          &p.stz,      &p.x_ref,
                    &p.y_ref, &p.z_ref, &p.top_force, &p.bottom_force, &p.z_origin, &p.y_origin})
      fd(*a);
    for (auto* a : {&p.species, &p.id, &p.image_x, &p.image_z}) fi(*a);
  }
};

}  // namespace segmix::dem
