#include "segmix/compare/dem_record.hpp"

#include <fmt/format.h>
#include <hdf5.h>

#include <cmath>

#include "segmix/config/case_reader.hpp"
#include "segmix/config/input_error.hpp"
#include "segmix/io/hdf5_writer.hpp"

namespace segmix::compare {

namespace {

[[noreturn]] void not_a_run(const std::filesystem::path& path, const std::string& what) {
  throw config::InputError(path.string(), "--dem", fmt::format("not a segmix DEM run: {}", what));
}

bool exists(hid_t file, const char* name) {
  return H5Lexists(file, name, H5P_DEFAULT) > 0 && H5Oexists_by_name(file, name, H5P_DEFAULT) > 0;
}

std::vector<double> read_doubles(hid_t file, const std::filesystem::path& path, const char* name) {
  if (!exists(file, "/series") || !exists(file, name))
    not_a_run(path, fmt::format("no dataset {}", name));
  io::H5Handle ds(H5Dopen2(file, name, H5P_DEFAULT), H5Dclose);
  if (ds.get() < 0) not_a_run(path, fmt::format("{} cannot be opened", name));
  io::H5Handle space(H5Dget_space(ds.get()), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  std::vector<double> v(static_cast<std::size_t>(std::max<hssize_t>(n, 0)));
  if (n < 0 || H5Dread(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
    not_a_run(path, fmt::format("{} cannot be read as numbers", name));
  return v;
}

double read_number(hid_t file, const std::filesystem::path& path, const char* name) {
  if (H5Aexists(file, name) <= 0) not_a_run(path, fmt::format("no attribute {}", name));
  io::H5Handle attr(H5Aopen(file, name, H5P_DEFAULT), H5Aclose);
  double v = 0.0;
  if (H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &v) < 0)
    not_a_run(path, fmt::format("attribute {} is not a number", name));
  return v;
}

std::string read_string(hid_t file, const std::filesystem::path& path, const char* name) {
  if (H5Aexists(file, name) <= 0) not_a_run(path, fmt::format("no attribute {}", name));
  io::H5Handle attr(H5Aopen(file, name, H5P_DEFAULT), H5Aclose);
  io::H5Handle type(H5Aget_type(attr.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) > 0)
    not_a_run(path, fmt::format("attribute {} is not a fixed-length string", name));
  std::string s(H5Tget_size(type.get()), '\0');
  if (H5Aread(attr.get(), type.get(), s.data()) < 0)
    not_a_run(path, fmt::format("attribute {} cannot be read", name));
  s.resize(s.find('\0') == std::string::npos ? s.size() : s.find('\0'));
  return s;
}

}  // namespace

RunCase parse_run_case(const std::string& toml, const std::string& source) {
  auto r1 = config::CaseReader::from_string(toml, source);
  RunCase out{config::parse_case(r1), {}};
  auto r2 = config::CaseReader::from_string(toml, source);
  out.d = dem::parse_dem_params(r2);
  return out;
}

DemRecord read_dem_record(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw config::InputError(path.string(), "--dem", "no such file (or not a regular file)");
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // segmix reports errors itself
  if (H5Fis_hdf5(path.c_str()) <= 0) not_a_run(path, "not an HDF5 file");
  io::H5Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (file.get() < 0) not_a_run(path, "the HDF5 file cannot be opened");
  const hid_t f = file.get();
  DemRecord r;
  r.source = path.string();
  r.case_toml = read_string(f, path, "case");
  r.height = read_number(f, path, "height");
  r.phi = read_number(f, path, "phi");
  r.rho_B = read_number(f, path, "rho_B");
  r.D_z = read_number(f, path, "D_z");
  r.C_D = read_number(f, path, "C_D");
  r.wall_pressure = read_number(f, path, "top_wall_pressure_mean");
  r.bin_width = read_number(f, path, "bin_width");
  r.t = read_doubles(f, path, "/series/t");
  r.yR = read_doubles(f, path, "/series/yR");
  r.wall_y = read_doubles(f, path, "/series/wall_y");
  r.msd_z = read_doubles(f, path, "/series/msd_z");
  // the MSD_y windows of D_y: in the output of every segmix whose DEM measures D_y
  if (exists(f, "/msd_y/t_origin")) {
    r.has_msd_y = true;
    r.msd_y.t_origin = read_doubles(f, path, "/msd_y/t_origin");
    r.msd_y.t_lag = read_doubles(f, path, "/msd_y/t_lag");
    r.msd_y.t_end = read_doubles(f, path, "/msd_y/t_end");
    r.msd_y.msd_lag = read_doubles(f, path, "/msd_y/lag");
    r.msd_y.msd_end = read_doubles(f, path, "/msd_y/end");
    for (const auto* v : {&r.msd_y.t_lag, &r.msd_y.t_end, &r.msd_y.msd_lag, &r.msd_y.msd_end})
      if (v->size() != r.msd_y.t_origin.size())
        not_a_run(path, "the /msd_y datasets have different lengths");
    // the bands: in the output of every segmix whose DEM measures D_y through the bed
    if (exists(f, "/msd_y/band_t_origin")) {
      auto& w = r.msd_y;
      w.band_t_origin = read_doubles(f, path, "/msd_y/band_t_origin");
      w.band_height = read_doubles(f, path, "/msd_y/band_height");
      w.band_lag = read_doubles(f, path, "/msd_y/band_lag");
      w.band_end = read_doubles(f, path, "/msd_y/band_end");
      const std::size_t n = w.band_t_origin.size(), nb = dem::GradientWindows::kBands;
      if (w.band_height.size() != n || w.band_lag.size() != n * nb || w.band_end.size() != n * nb)
        not_a_run(path, "the /msd_y band datasets have different lengths");
    }
  }
  r.profile_t = read_doubles(f, path, "/profiles/t");
  // Bin centres: /grid/y since output schema 1 (docs/output.md), /profiles/y before.
  r.profile_y = read_doubles(f, path, exists(f, "/grid/y") ? "/grid/y" : "/profiles/y");
  r.c = read_doubles(f, path, "/profiles/c");
  // u_x(y) and phi(y) since the first DEM output; held for readers, not compared
  if (exists(f, "/profiles/u_x")) r.ux = read_doubles(f, path, "/profiles/u_x");
  if (exists(f, "/profiles/phi")) r.phi_y = read_doubles(f, path, "/profiles/phi");
  if (r.yR.size() != r.t.size() || r.wall_y.size() != r.t.size() || r.msd_z.size() != r.t.size())
    not_a_run(path, "the /series datasets have different lengths");
  if (r.c.size() != r.rows() * r.bins()) not_a_run(path, "/profiles/c is not [t, y]");
  for (const auto* v : {&r.ux, &r.phi_y})
    if (!v->empty() && v->size() != r.c.size())
      not_a_run(path, "/profiles/u_x or /profiles/phi is not [t, y]");
  if (r.t.size() < 2) not_a_run(path, "fewer than two samples of the sheared phase");
  return r;
}

}  // namespace segmix::compare
