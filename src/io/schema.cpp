#include "segmix/io/schema.hpp"

#include <fmt/format.h>
#include <sundials/sundials_config.h>

#include <algorithm>
#include <array>
#include <stdexcept>

#include "segmix/version.hpp"

namespace segmix::io {

namespace {

// The one table of datasets. Shapes: n_y cells (continuum) or bins (DEM) across the depth,
// n_x cells along the flow (2D), n_t output times, n_s samples of the scalar series, n_v swept
// values. A file holds the rows its command writes (docs/output.md says which).
constexpr std::array kFields{
    Field{"/grid/y", "[n_y]", "m", "cell (or DEM bin) centres across the depth, 0 = bottom"},
    Field{"/grid/y_edges", "[n_y + 1]", "m", "cell (or DEM bin) edges across the depth"},
    Field{"/grid/x", "[n_x]", "m", "cell centres along the flow (2D)"},
    Field{"/grid/x_edges", "[n_x + 1]", "m", "cell edges along the flow (2D)"},
    Field{"/series/t", "[n_s]", "s", "time of each sample (DEM: sheared time)"},
    Field{"/series/yR", "[n_s]", "1", "segregation index yR (0 mixed, +-1 segregated)"},
    Field{"/series/mass", "[n_s]", "m^2", "integral of c over the domain (2D)"},
    Field{"/series/wall_y", "[n_s]", "m", "top-wall height (DEM)"},
    Field{"/series/wall_pressure", "[n_s]", "Pa", "normal force of the bed on the top wall / area"},
    Field{"/series/bottom_pressure", "[n_s]", "Pa", "normal force on the bottom wall / area"},
    Field{"/series/phi", "[n_s]", "1", "solid volume fraction of the bed (DEM)"},
    Field{"/series/kinetic_energy", "[n_s]", "J", "translational kinetic energy (DEM)"},
    Field{"/series/msd_z", "[n_s]", "m^2", "mean squared spanwise displacement (DEM)"},
    Field{"/profiles/t", "[n_t]", "s", "output times of the profiles (DEM: window end times)"},
    Field{"/profiles/c", "[n_t, n_y] (2D: [n_t, n_y, n_x])", "1",
          "volume fraction of the rising species (steady: n_t = 1, the steady state)"},
    Field{"/profiles/u_x", "[n_t, n_y]", "m/s", "streamwise velocity, window average (DEM)"},
    Field{"/profiles/pressure", "[n_t, n_y]", "Pa", "pressure, window average (DEM)"},
    Field{"/profiles/phi", "[n_t, n_y]", "1", "solid volume fraction, window average (DEM)"},
    Field{"/profiles/u_x_mean", "[n_y]", "m/s",
          "u_x averaged over the fit window (DEM); 0 in a bin no particle visited"},
    Field{"/profiles/y_particles", "[n_y]", "m",
          "mass-weighted mean height of the particles in each bin over the fit window (DEM); "
          "the bin centre in a bin no particle visited"},
    Field{"/sweep/values", "[n_v]", "unit of the swept key (attribute key)",
          "values of the swept case key"},
    Field{"/sweep/yR_final", "[n_v]", "1", "steady segregation index for each value"},
    Field{"/sweep/yR_final_analytic", "[n_v]", "1",
          "E1 (analytic steady yR at the mid-height pressure) for each value"},
    Field{"/sweep/overburden_lithostatic", "[n_v]", "1", "P / (rho_B g h) for each value"},
};

}  // namespace

std::size_t Field::rank() const {
  const auto close = shape.find(']');
  const auto body = shape.substr(1, close - 1);
  if (body.empty()) return 0;
  return static_cast<std::size_t>(std::count(body.begin(), body.end(), ',')) + 1;
}

std::span<const Field> fields() { return kFields; }

const Field& field(std::string_view path) {
  const auto it =
      std::find_if(kFields.begin(), kFields.end(), [&](const Field& f) { return f.path == path; });
  if (it == kFields.end())
    throw std::logic_error(fmt::format("output schema: no field {} (src/io/schema.cpp)", path));
  return *it;
}

namespace {
void describe(H5Writer& h5, const Field& f) {
  h5.attribute(std::string(f.path), "units", std::string(f.unit));
  h5.attribute(std::string(f.path), "description", std::string(f.description));
}
}  // namespace

void write_field(H5Writer& h5, std::string_view path, std::span<const double> data,
                 const std::vector<hsize_t>& shape) {
  const Field& f = field(path);
  h5.write(std::string(path), data, shape);
  describe(h5, f);
}

H5GrowingDataset growing_field(H5Writer& h5, std::string_view path, std::vector<hsize_t> row_shape,
                               hsize_t chunk_rows) {
  const Field& f = field(path);
  auto ds = h5.growing(std::string(path), std::move(row_shape), chunk_rows);
  describe(h5, f);
  return ds;
}

void write_provenance(H5Writer& h5, std::string_view kind, const std::string& case_toml) {
  const auto j = provenance_json();
  for (const auto& [key, value] : j.items()) {
    if (value.is_number())
      h5.attribute("/", key, value.get<double>());
    else
      h5.attribute("/", key, value.get<std::string>());
  }
  h5.attribute("/", "kind", std::string(kind));
  h5.attribute("/", "case", case_toml);
}

nlohmann::json provenance_json() {
  unsigned major = 0, minor = 0, release = 0;
  H5get_libversion(&major, &minor, &release);  // the library linked, not only the headers
  return {{"schema", "segmix-output"},
          {"schema_version", kSchemaVersion},
          {"segmix_version", build_info::kVersion},
          {"segmix_commit", build_info::kGitDescribe},
          {"segmix_commit_full", build_info::kGitCommit},
          {"sundials_version", SUNDIALS_VERSION},
          {"petsc_version", build_info::kPetscVersion},
          {"hdf5_version", fmt::format("{}.{}.{}", major, minor, release)}};
}

std::string provenance_line() {
  const auto j = provenance_json();
  return fmt::format("segmix {} (commit {}), output schema {}; SUNDIALS {}, PETSc {}, HDF5 {}",
                     j["segmix_version"].get<std::string>(), j["segmix_commit"].get<std::string>(),
                     kSchemaVersion, j["sundials_version"].get<std::string>(),
                     j["petsc_version"].get<std::string>(), j["hdf5_version"].get<std::string>());
}

}  // namespace segmix::io
