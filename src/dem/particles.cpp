#include "segmix/dem/particles.hpp"

#include <numbers>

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
  radius[k] = r;
  mass[k] = m;
  inv_mass[k] = 1.0 / m;
  inv_inertia[k] = 1.0 / (0.4 * m * r * r);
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

}  // namespace segmix::dem
