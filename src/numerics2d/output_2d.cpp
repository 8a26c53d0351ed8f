#include "segmix/numerics2d/output_2d.hpp"

#include "segmix/io/interrupt.hpp"

namespace segmix::numerics2d {

Transient2DFiles::Transient2DFiles(const std::filesystem::path& h5_path, const config::Case& c,
                                   const Grid2D& grid)
    : file_(h5_path, "run2d", c.resolved_toml,
            io::TransientGrid{io::uniform_edges(static_cast<std::size_t>(grid.ny), grid.height),
                              io::uniform_edges(static_cast<std::size_t>(grid.nx), grid.length)}) {
  file_.attribute("x_boundary", std::string(to_string(grid.x_boundary)));
}

void Transient2DFiles::append(double t, std::span<const double> c, double yR, double mass) {
  file_.append(t, c, yR, mass);
}

void Transient2DFiles::finish(const Transient2DOutcome& r) {
  io::Numbers numbers{{"mass_drift", r.mass_drift},
                      {"ranks", static_cast<double>(r.ranks)},
                      {"cvode_steps", static_cast<double>(r.stats.steps)},
                      {"krylov_iterations", static_cast<double>(r.stats.lin_iters)}};
  if (!r.yR.empty()) numbers.emplace_back("yR_final", r.yR.back());
  file_.finish(r.failure   ? "failed: " + *r.failure
               : r.stopped ? io::StopSignals::status()
                           : std::string("complete"),
               numbers);
}

}  // namespace segmix::numerics2d
