#include "segmix/numerics2d/velocity_field.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace segmix::numerics2d {

FaceVelocity FaceVelocity::from_stream_function(StreamFunction psi, const Grid2D& grid) {
  FaceVelocity f;
  f.grid_ = grid;
  f.psi_ = std::move(psi);
  return f;
}

FaceVelocity FaceVelocity::analytic(VelocityKind kind, double shear_rate, double speed,
                                    const Grid2D& grid) {
  const double h = grid.height, l = grid.length;
  constexpr double pi = std::numbers::pi;
  switch (kind) {
    case VelocityKind::SimpleShear:
      return from_stream_function([=](double, double y) { return 0.5 * shear_rate * y * y; }, grid);
    case VelocityKind::Uniform:
      return from_stream_function([=](double, double y) { return speed * y; }, grid);
    case VelocityKind::Cellular:
      return from_stream_function(
          [=](double x, double y) {
            return speed * (h / pi) * std::sin(2.0 * pi * x / l) * std::sin(pi * y / h);
          },
          grid);
    case VelocityKind::None:
      return from_stream_function([](double, double) { return 0.0; }, grid);
    case VelocityKind::File:
      break;
  }
  throw std::logic_error("FaceVelocity::analytic: the file kind needs from_cell_values");
}

FaceVelocity FaceVelocity::from_cell_values(std::vector<double> u, std::vector<double> v,
                                            const Grid2D& grid) {
  if (u.size() != grid.cells() || (!v.empty() && v.size() != grid.cells())) {
    throw std::invalid_argument("FaceVelocity::from_cell_values: arrays must have ny * nx values");
  }
  FaceVelocity f;
  f.grid_ = grid;
  f.cu_ = std::move(u);
  f.cv_ = v.empty() ? std::vector<double>(grid.cells(), 0.0) : std::move(v);
  return f;
}

double FaceVelocity::u(long i, long j) const {
  const auto& g = grid_;
  if (psi_) return (psi_(g.xf(i), g.yf(j + 1)) - psi_(g.xf(i), g.yf(j))) / g.dy();
  auto cell = [&](long ii) {
    const long w = ((ii % g.nx) + g.nx) % g.nx;
    return cu_[static_cast<std::size_t>(j * g.nx + w)];
  };
  if (g.x_boundary == XBoundary::Walled && (i == 0 || i == g.nx))
    return cell(i == 0 ? 0 : g.nx - 1);
  return 0.5 * (cell(i - 1) + cell(i));
}

double FaceVelocity::v(long i, long j) const {
  const auto& g = grid_;
  if (psi_) return -(psi_(g.xf(i + 1), g.yf(j)) - psi_(g.xf(i), g.yf(j))) / g.dx();
  if (j == 0 || j == g.ny) return 0.0;  // walls
  return 0.5 * (cv_[static_cast<std::size_t>((j - 1) * g.nx + i)] +
                cv_[static_cast<std::size_t>(j * g.nx + i)]);
}

}  // namespace segmix::numerics2d
