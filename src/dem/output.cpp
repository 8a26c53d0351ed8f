#include "segmix/dem/output.hpp"

#include <fmt/format.h>

#include <cmath>

#include "segmix/io/hdf5_writer.hpp"
#include "segmix/io/schema.hpp"
#include "segmix/io/transient_file.hpp"
#include "segmix/io/vtk_xml.hpp"
#include "segmix/io/xdmf.hpp"

namespace segmix::dem {

namespace {
constexpr const char* kTimedProfiles[] = {"/profiles/c", "/profiles/u_x", "/profiles/pressure",
                                          "/profiles/phi"};
}  // namespace

io::Numbers summary_numbers(const Summary& s, const RunInfo& info) {
  io::Numbers numbers{{"particles", static_cast<double>(s.particles)},
                      {"steps", static_cast<double>(s.steps)},
                      {"shear_steps", static_cast<double>(s.shear_steps)},
                      {"D_z", s.D_z},
                      {"C_D", s.C_D},
                      {"D_y", s.D_y},
                      {"D_y_error", s.D_y_error},
                      {"C_D_y", s.C_D_y},
                      {"D_y_windows", static_cast<double>(s.D_y_windows)},
                      {"yR_final", s.yR_final},
                      {"phi", s.phi},
                      {"rho_B", s.rho_B},
                      {"height", s.height},
                      {"velocity_profile_max_dev", s.velocity_profile_max_dev},
                      {"velocity_profile_max_dev_local", s.velocity_profile_max_dev_local},
                      {"top_wall_pressure_mean", s.top_wall_pressure_mean},
                      {"bottom_pressure_mean", s.bottom_pressure_mean},
                      {"settle_time", s.settle_time},
                      {"settled_bottom_pressure", s.settled_bottom_pressure},
                      {"settled_expected_bottom_pressure", s.settled_expected_bottom_pressure},
                      {"wall_s", info.wall_s},
                      {"particle_steps_per_s", info.particle_steps_per_s},
                      {"threads", static_cast<double>(info.threads)}};
  if (s.contacts > 0) {  // (a bed without contacts has no overlap to report)
    numbers.emplace_back("contacts", static_cast<double>(s.contacts));
    numbers.emplace_back("contact_overlap_mean", s.contact_overlap_mean);
    numbers.emplace_back("contact_overlap_max", s.contact_overlap_max);
  }
  if (s.wall_grains.any()) {  // rough walls only: a flat-walled run's output is unchanged
    numbers.emplace_back("wall_grains_bottom", static_cast<double>(s.wall_grains.bottom));
    numbers.emplace_back("wall_grains_top", static_cast<double>(s.wall_grains.top));
  }
  // A number the run does not define (D_z from fewer than 3 samples in the fit window, the
  // means of a run stopped before shear, the profile deviation without an interior bin) is
  // left out, as t_steady is: no NaN leaves segmix (docs/output.md).
  std::erase_if(numbers, [](const auto& n) { return !std::isfinite(n.second); });
  return numbers;
}

void write_results_h5(const std::filesystem::path& path, const ShearCell& cell, const Summary& s,
                      const RunInfo& info) {
  const Measurements& m = cell.measurements();
  io::H5Writer h5(path);
  io::write_provenance(h5, "dem", info.resolved_case);
  h5.attribute("/", "dem", info.resolved_dem);
  h5.attribute("/", "status", info.status);
  const int nb = m.bins.count;
  const auto edges =
      io::uniform_edges(static_cast<std::size_t>(nb), m.bins.width * static_cast<double>(nb));
  io::write_field(h5, "/grid/y", io::centres_of(edges));
  io::write_field(h5, "/grid/y_edges", edges);
  io::write_field(h5, "/series/t", m.t);
  io::write_field(h5, "/series/yR", m.yR);
  io::write_field(h5, "/series/wall_y", m.wall_y);
  io::write_field(h5, "/series/wall_pressure", m.wall_pressure);
  io::write_field(h5, "/series/bottom_pressure", m.bottom_pressure);
  io::write_field(h5, "/series/phi", m.phi);
  io::write_field(h5, "/series/kinetic_energy", m.kinetic_energy);
  io::write_field(h5, "/series/msd_z", m.msd);
  io::write_field(h5, "/msd_y/t_origin", m.gradient.t_origin);
  io::write_field(h5, "/msd_y/t_lag", m.gradient.t_lag);
  io::write_field(h5, "/msd_y/t_end", m.gradient.t_end);
  io::write_field(h5, "/msd_y/lag", m.gradient.msd_lag);
  io::write_field(h5, "/msd_y/end", m.gradient.msd_end);
  const std::vector<hsize_t> band_shape{static_cast<hsize_t>(m.gradient.band_t_origin.size()),
                                        static_cast<hsize_t>(GradientWindows::kBands)};
  io::write_field(h5, "/msd_y/band_t_origin", m.gradient.band_t_origin);
  io::write_field(h5, "/msd_y/band_height", m.gradient.band_height);
  io::write_field(h5, "/msd_y/band_lag", m.gradient.band_lag, band_shape);
  io::write_field(h5, "/msd_y/band_end", m.gradient.band_end, band_shape);
  // D_y band by band over the fit window, where a window falls inside it
  if (s.D_y_band_windows > 0) {
    io::write_field(h5, "/msd_y/band_y", s.D_y_band_y);
    io::write_field(h5, "/msd_y/band_D_y", s.D_y_band);
    io::write_field(h5, "/msd_y/band_D_y_error", s.D_y_band_error);
  }
  io::write_field(h5, "/profiles/t", m.profile_t);
  const std::vector<hsize_t> shape{static_cast<hsize_t>(m.profile_t.size()),
                                   static_cast<hsize_t>(nb)};
  // A bin without particles (above the bed) has no c or u_x: they hold kEmptyBin there,
  // marked by phi = 0 or mass = 0 beside them, and say so in the attributes fill_value and
  // fill_where (docs/output.md). Not CF's _FillValue: c = 0 is also a genuine value.
  io::write_field(h5, "/profiles/c", m.c, shape);
  h5.attribute("/profiles/c", "fill_value", kEmptyBin);
  h5.attribute("/profiles/c", "fill_where", "/profiles/phi == 0");
  io::write_field(h5, "/profiles/u_x", m.ux, shape);
  h5.attribute("/profiles/u_x", "fill_value", kEmptyBin);
  h5.attribute("/profiles/u_x", "fill_where", "/profiles/mass == 0");
  io::write_field(h5, "/profiles/mass", m.profile_mass, shape);
  io::write_field(h5, "/profiles/pressure", m.pressure, shape);
  io::write_field(h5, "/profiles/phi", m.phi_y, shape);
  // over the fit window: a bin no particle visited has u_x kEmptyBin at the bin centre
  io::write_field(h5, "/profiles/u_x_mean", s.profile_ux);
  io::write_field(h5, "/profiles/y_particles", s.profile_y_particles);
  auto numbers = summary_numbers(s, info);
  numbers.emplace_back("bin_width", m.bins.width);
  io::write_scalars(h5, numbers);
  h5.close();
}

void write_results_xdmf(const std::filesystem::path& h5_target, const ShearCell& cell) {
  const Measurements& m = cell.measurements();
  const std::vector<std::string> timed(std::begin(kTimedProfiles), std::end(kTimedProfiles));
  const std::vector<std::string> steady{"/profiles/u_x_mean"};
  const auto nb = static_cast<std::size_t>(m.bins.count);
  io::write_xdmf(h5_target,
                 {nb, m.bins.width * static_cast<double>(nb), 1, cell.engine().params().length},
                 m.profile_t, timed, steady, m.profile_t.size());
}

std::string snapshot_name(const std::string& prefix, std::string_view part, std::int64_t index) {
  return fmt::format("{}{}_{:06d}.vtp", prefix, part, index);
}

namespace {

// The particles as points; the wall grains (if any) with species -1 (-2 on the top wall),
// so that a ParaView threshold on species shows the bed alone.
io::VtpPiece particles_piece(const Particles& p, WallGrains grains) {
  const std::size_t n = p.size();
  io::VtpPiece piece;
  io::VtpArray velocity{"velocity", 3, {}, {}};
  piece.points.reserve(3 * n);
  velocity.f64.reserve(3 * n);
  std::vector<std::int32_t> species = p.species;
  for (std::size_t i = 0; i < n; ++i) {
    piece.points.insert(piece.points.end(), {p.x[i], p.y[i], p.z[i]});
    velocity.f64.insert(velocity.f64.end(), {p.vx[i], p.vy[i], p.vz[i]});
    if (i < grains.bottom) species[i] = -1;
    if (i >= n - grains.top) species[i] = -2;
  }
  piece.point_data = {{"radius", 1, p.radius, {}},
                      {"species", 1, {}, std::move(species)},
                      {"id", 1, {}, p.id},
                      std::move(velocity)};
  return piece;
}

// The bottom wall (y = 0) and the top wall (y = its height) as two quads over the periodic
// box [0, l] x [0, w], with their streamwise velocity as cell data.
io::VtpPiece walls_piece(const Engine& e) {
  const double l = e.params().length, w = e.params().width, top = e.top_wall().y;
  io::VtpPiece piece;
  for (double y : {0.0, top})
    piece.points.insert(piece.points.end(), {0, y, 0, l, y, 0, l, y, w, 0, y, w});
  piece.poly_connectivity = {0, 1, 2, 3, 4, 5, 6, 7};
  piece.poly_offsets = {4, 8};
  piece.cell_data = {{"wall", 1, {}, {0, 1}}, {"u_x", 1, {0.0, e.top_wall().ux}, {}}};
  return piece;
}

}  // namespace

void write_snapshot(const std::string& prefix, std::int64_t index, const ShearCell& cell) {
  const double t = cell.sheared_time();
  io::write_vtp(snapshot_name(prefix, "", index),
                particles_piece(cell.engine().particles(), cell.engine().wall_grains()), t);
  io::write_vtp(snapshot_name(prefix, "-walls", index), walls_piece(cell.engine()), t);
}

void write_snapshot_collection(const std::string& prefix, std::int64_t last, double interval) {
  const std::string base = std::filesystem::path(prefix).filename().string();
  std::vector<io::PvdEntry> entries;
  for (std::int64_t k = 0; k <= last; ++k) {
    const double t = static_cast<double>(k) * interval;
    entries.push_back({t, 0, snapshot_name(base, "", k)});
    entries.push_back({t, 1, snapshot_name(base, "-walls", k)});
  }
  io::write_pvd(prefix + ".pvd", entries, {"particles", "walls"});
}

}  // namespace segmix::dem
