#include "segmix/dem/output.hpp"

#include <fmt/format.h>

#include <fstream>

#include "segmix/io/atomic_output.hpp"
#include "segmix/io/hdf5_writer.hpp"

namespace segmix::dem {

void write_results_h5(const std::filesystem::path& path, const ShearCell& cell, const Summary& s,
                      const RunInfo& info) {
  const Measurements& m = cell.measurements();
  io::H5Writer h5(path);
  h5.write("/series/t", m.t);
  h5.write("/series/yR", m.yR);
  h5.write("/series/wall_y", m.wall_y);
  h5.write("/series/wall_pressure", m.wall_pressure);
  h5.write("/series/bottom_pressure", m.bottom_pressure);
  h5.write("/series/phi", m.phi);
  h5.write("/series/kinetic_energy", m.kinetic_energy);
  h5.write("/series/msd_z", m.msd);
  const int nb = m.bins.count;
  std::vector<double> y(static_cast<std::size_t>(nb));
  for (int b = 0; b < nb; ++b) y[static_cast<std::size_t>(b)] = m.bins.centre(b);
  h5.write("/profiles/y", y);
  h5.write("/profiles/t", m.profile_t);
  const std::vector<hsize_t> shape{static_cast<hsize_t>(m.profile_t.size()),
                                   static_cast<hsize_t>(nb)};
  h5.write("/profiles/c", m.c, shape);
  h5.write("/profiles/u_x", m.ux, shape);
  h5.write("/profiles/pressure", m.pressure, shape);
  h5.write("/profiles/phi", m.phi_y, shape);
  std::vector<double> umean(static_cast<std::size_t>(nb));
  for (std::size_t b = 0; b < umean.size(); ++b)
    umean[b] = m.dev_mass[b] > 0.0 ? m.dev_mom[b] / m.dev_mass[b] : std::nan("");
  h5.write("/profiles/u_x_mean", umean);
  h5.write("/profiles/y_particles", s.profile_y_particles);
  auto a = [&](const char* name, double v) { h5.attribute("/", name, v); };
  a("particles", static_cast<double>(s.particles));
  a("steps", static_cast<double>(s.steps));
  a("shear_steps", static_cast<double>(s.shear_steps));
  a("D_z", s.D_z);
  a("C_D", s.C_D);
  a("yR_final", s.yR_final);
  a("phi", s.phi);
  a("rho_B", s.rho_B);
  a("height", s.height);
  a("velocity_profile_max_dev", s.velocity_profile_max_dev);
  a("velocity_profile_max_dev_local", s.velocity_profile_max_dev_local);
  a("top_wall_pressure_mean", s.top_wall_pressure_mean);
  a("bottom_pressure_mean", s.bottom_pressure_mean);
  a("settle_time", s.settle_time);
  a("settled_bottom_pressure", s.settled_bottom_pressure);
  a("settled_expected_bottom_pressure", s.settled_expected_bottom_pressure);
  a("bin_width", m.bins.width);
  a("wall_s", info.wall_s);
  a("particle_steps_per_s", info.particle_steps_per_s);
  a("threads", info.threads);
  h5.attribute("/", "status", info.status);
  h5.attribute("/", "case", info.resolved_case);
  h5.attribute("/", "dem", info.resolved_dem);
  h5.attribute("/", "software", "segmix dem (issue 3)");
  h5.close();
}

void write_snapshot_vtp(const std::filesystem::path& path, const Particles& p, double time) {
  io::AtomicOutput out(path);
  {
    std::ofstream f(out.temporary_path());
    if (!f) throw std::runtime_error("cannot write snapshot " + path.string());
    const std::size_t n = p.size();
    f << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" "
         "byte_order=\"LittleEndian\">\n<PolyData>\n";
    f << "<FieldData><DataArray type=\"Float64\" Name=\"TIME\" NumberOfTuples=\"1\" "
         "format=\"ascii\">"
      << fmt::format("{:.9g}", time) << "</DataArray></FieldData>\n";
    f << fmt::format("<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\">\n", n, n);
    f << "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      f << fmt::format("{:.7g} {:.7g} {:.7g}\n", p.x[i], p.y[i], p.z[i]);
    f << "</DataArray></Points>\n<PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
    f << "<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i) f << fmt::format("{:.7g}\n", p.radius[i]);
    f << "</DataArray>\n<DataArray type=\"Int32\" Name=\"species\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i) f << p.species[i] << '\n';
    f << "</DataArray>\n<DataArray type=\"Int32\" Name=\"id\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i) f << p.id[i] << '\n';
    f << "</DataArray>\n<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" "
         "format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      f << fmt::format("{:.7g} {:.7g} {:.7g}\n", p.vx[i], p.vy[i], p.vz[i]);
    f << "</DataArray>\n</PointData>\n<Verts>\n"
         "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i) f << i << '\n';
    f << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i) f << i + 1 << '\n';
    f << "</DataArray>\n</Verts>\n</Piece>\n</PolyData>\n</VTKFile>\n";
    if (!f) throw std::runtime_error("I/O error writing snapshot " + path.string());
  }
  out.publish();
}

}  // namespace segmix::dem
