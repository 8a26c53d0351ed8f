// Particles (include/segmix/dem/particles.hpp): insertion, the permutation of every array, and
// the particles' group of a checkpoint (docs/dem.md section 5). Mass m = rho (4/3) pi r^3,
// inertia I = (2/5) m r^2 (solid sphere), whose inverses the engine derives (particles.hpp).
#include "segmix/dem/particles.hpp"

#include <numbers>

#include "segmix/io/hdf5_group.hpp"

namespace segmix::dem {

void Particles::add(double px, double py, double pz, double r, double rho, std::int32_t spec,
                    std::int32_t ident) {
  const double m = rho * (4.0 / 3.0) * std::numbers::pi * r * r * r;
  for_each_array([](std::vector<double>& a) { a.push_back(0.0); },
                 [](std::vector<std::int32_t>& a) { a.push_back(0); });
  const std::size_t k = x.size() - 1;
  x[k] = px;
  y[k] = py;
  z[k] = pz;
  x_ref[k] = px;
  y_ref[k] = py;
  z_ref[k] = pz;
  z_origin[k] = pz;
  y_origin[k] = py;
  radius[k] = r;
  mass[k] = m;
  species[k] = spec;
  id[k] = ident;
}

void Particles::permute(std::span<const std::int32_t> order, std::vector<double>& tmp_d,
                        std::vector<std::int32_t>& tmp_i) {
  tmp_d.resize(order.size());
  tmp_i.resize(order.size());
  for_each_array(
      [&](std::vector<double>& a) {
        for (std::size_t k = 0; k < order.size(); ++k) tmp_d[k] = a[order[k]];
        a.swap(tmp_d);
      },
      [&](std::vector<std::int32_t>& a) {
        for (std::size_t k = 0; k < order.size(); ++k) tmp_i[k] = a[order[k]];
        a.swap(tmp_i);
      });
}

namespace {

// The arrays of the checkpoint: dataset name, member, units, description.
template <class T>
struct ArrayField {
  const char* name;
  std::vector<T> Particles::*array;
  const char* unit;
  const char* description;
};

constexpr ArrayField<double> kDoubleFields[] = {
    {"x", &Particles::x, "m", "position along the flow, in [0, l)"},
    {"y", &Particles::y, "m", "height above the bottom wall"},
    {"z", &Particles::z, "m", "spanwise position, in [0, w)"},
    {"vx", &Particles::vx, "m/s", "velocity"},
    {"vy", &Particles::vy, "m/s", "velocity"},
    {"vz", &Particles::vz, "m/s", "velocity"},
    {"wx", &Particles::wx, "rad/s", "angular velocity"},
    {"wy", &Particles::wy, "rad/s", "angular velocity"},
    {"wz", &Particles::wz, "rad/s", "angular velocity"},
    {"radius", &Particles::radius, "m", "radius"},
    {"mass", &Particles::mass, "kg", "mass"},
    {"sbx", &Particles::sbx, "m", "tangential spring of the bottom-wall contact"},
    {"sby", &Particles::sby, "m", "tangential spring of the bottom-wall contact"},
    {"sbz", &Particles::sbz, "m", "tangential spring of the bottom-wall contact"},
    {"stx", &Particles::stx, "m", "tangential spring of the top-wall contact"},
    {"sty", &Particles::sty, "m", "tangential spring of the top-wall contact"},
    {"stz", &Particles::stz, "m", "tangential spring of the top-wall contact"},
    {"x_ref", &Particles::x_ref, "m", "position at the last neighbour-list build"},
    {"y_ref", &Particles::y_ref, "m", "position at the last neighbour-list build"},
    {"z_ref", &Particles::z_ref, "m", "position at the last neighbour-list build"},
    {"z_origin", &Particles::z_origin, "m", "unwrapped z at the start of shear (MSD origin)"},
    {"y_origin", &Particles::y_origin, "m", "y at the origin of the open MSD_y window"},
};
constexpr ArrayField<std::int32_t> kIntFields[] = {
    {"species", &Particles::species, "1", "0 sinking species, 1 rising species"},
    {"id", &Particles::id, "1", "identity (insertion order)"},
    {"image_x", &Particles::image_x, "1",
     "periodic images crossed in x (unwrapped x = x + image_x l)"},
    {"image_z", &Particles::image_z, "1",
     "periodic images crossed in z (unwrapped z = z + image_z w)"},
};

}  // namespace

void Particles::write_checkpoint(const io::H5Group& g) const {
  for (const auto& f : kDoubleFields) {
    g.write(f.name, std::span<const double>(this->*f.array), f.unit);
    g.describe(f.name, f.description);
  }
  for (const auto& f : kIntFields) {
    g.write(f.name, std::span<const std::int32_t>(this->*f.array), f.unit);
    g.describe(f.name, f.description);
  }
}

Particles Particles::read_checkpoint(const io::H5Group& g) {
  Particles p;
  const std::size_t n = g.read_doubles("x", "m").size();
  for (const auto& f : kDoubleFields) {
    // checkpoint version 6 has no y_origin: no MSD_y window was open (y precedes it)
    if (f.array == &Particles::y_origin && !g.has(f.name))
      p.y_origin = p.y;
    else
      p.*f.array = g.read_doubles(f.name, f.unit, n);
  }
  for (const auto& f : kIntFields) p.*f.array = g.read_int32(f.name, f.unit, n);
  // the identities are 0 .. n-1, each once (the shear cell sums in identity order)
  std::vector<char> seen(n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(p.id[k]);
    if (p.id[k] < 0 || i >= n || seen[i])
      g.fail("id", "is not a permutation of 0 .. " + std::to_string(n) + " - 1");
    seen[i] = 1;
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (!(p.radius[k] > 0.0) || !(p.mass[k] > 0.0))
      g.fail("mass", "particle " + std::to_string(k) + " has a radius or mass that is not > 0");
    if (p.species[k] != 0 && p.species[k] != 1)
      g.fail("species", "particle " + std::to_string(k) + " has species " +
                            std::to_string(p.species[k]) + ", expected 0 or 1");
  }
  p.top_force.assign(n, 0.0);
  p.bottom_force.assign(n, 0.0);
  return p;
}

}  // namespace segmix::dem
