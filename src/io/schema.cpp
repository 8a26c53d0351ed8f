#include "segmix/io/schema.hpp"

#include <fmt/format.h>
#include <sundials/sundials_config.h>

#include <algorithm>
#include <array>
#include <cmath>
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
    Field{"/msd_y/t_origin", "[n_w]", "s",
          "origin of each closed MSD_y window (DEM; n_w windows, docs/dem.md section 4)"},
    Field{"/msd_y/t_lag", "[n_w]", "s", "time of the window's first lag (DEM)"},
    Field{"/msd_y/t_end", "[n_w]", "s", "time of the window's second lag, its end (DEM)"},
    Field{"/msd_y/lag", "[n_w]", "m^2",
          "MSD_y of the central half's grains at the first lag, species drift removed (DEM)"},
    Field{"/msd_y/end", "[n_w]", "m^2", "MSD_y at the second lag (DEM)"},
    Field{"/msd_y/band_t_origin", "[n_b]", "s",
          "origin of each closed MSD_y window with band data (DEM; n_b windows)"},
    Field{"/msd_y/band_height", "[n_b]", "m", "bed height at the window's origin (DEM)"},
    Field{"/msd_y/band_lag", "[n_b, 8]", "m^2",
          "MSD_y of each eighth of the bed (by origin, bottom first) at the first lag (DEM)"},
    Field{"/msd_y/band_end", "[n_b, 8]", "m^2", "the same at the second lag (DEM)"},
    Field{"/msd_y/band_y", "[8]", "m", "mean centre height of each band (DEM)"},
    Field{"/msd_y/band_D_y", "[8]", "m^2/s",
          "D_y of each band over the fit window (DEM; absent without a window in it)"},
    Field{"/msd_y/band_D_y_error", "[8]", "m^2/s", "standard error of /msd_y/band_D_y (DEM)"},
    Field{"/profiles/t", "[n_t]", "s", "output times of the profiles (DEM: window end times)"},
    Field{"/profiles/c", "[n_t, n_y] (2D: [n_t, n_y, n_x])", "1",
          "volume fraction of the rising species (steady: n_t = 1, the steady state; DEM: 0 in "
          "a bin without particle volume, where /profiles/phi is 0)"},
    Field{"/profiles/u_x", "[n_t, n_y]", "m/s",
          "streamwise velocity, window average (DEM); 0 in a bin without particle centres, "
          "where /profiles/mass is 0"},
    Field{"/profiles/mass", "[n_t, n_y]", "kg",
          "mass of the particles centred in the bin, window average (DEM): the weight of u_x"},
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
    // segmix compare: /grid/y are the DEM's bins, /series/{t, yR} the DEM's (mean over the
    // runs); n_k = 2 continuum curves, [0] with the case's C_D, [1] with the measured one.
    Field{"/compare/inside_bed", "[n_y]", "1", "1 where the bin lies entirely inside the bed"},
    Field{"/compare/dem_c", "[n_y]", "1", "DEM plateau profile of the rising species"},
    Field{"/compare/dem_c_error", "[n_y]", "1", "standard error of /compare/dem_c"},
    Field{"/compare/dem_c_initial", "[n_y]", "1", "DEM profile of the first output window"},
    Field{"/compare/continuum_yR", "[n_k, n_s]", "1", "continuum yR at the DEM's sample times"},
    Field{"/compare/continuum_c_steady", "[n_k, n_y]", "1",
          "continuum steady profile averaged over each DEM bin"},
    Field{"/compare/continuum_C_D", "[n_k]", "1", "C_D of each continuum curve"},
    Field{"/compare/continuum_yR_final", "[n_k]", "1", "steady yR of each continuum curve"},
    Field{"/compare/continuum_tau", "[n_k]", "s", "relaxation time of each continuum curve"},
    Field{"/compare/yR_final_relative_error", "[n_k]", "1",
          "(continuum - DEM) / DEM of the steady yR"},
    Field{"/compare/profile_rms", "[n_k]", "1", "RMS of continuum - DEM plateau profile"},
    Field{"/compare/profile_max", "[n_k]", "1", "max abs of continuum - DEM plateau profile"},
    Field{"/compare/yR_t_rms", "[n_k]", "1", "RMS of continuum - DEM yR(t) over the samples"},
    Field{"/compare/continuum_yR_final_interior", "[n_k]", "1",
          "steady yR of each continuum curve over the interior bins (a largest diameter from "
          "either wall)"},
};

// The summary numbers (root attributes). Counts are dimensionless ("1").
constexpr std::array kScalars{
    Scalar{"yR_final", "1", "segregation index at the end (steady: of the steady state)"},
    Scalar{"yR_final_analytic", "1", "E1: the analytic steady yR at the mid-height pressure"},
    Scalar{"mean_c", "1", "mean volume fraction of the rising species"},
    Scalar{"lithostatic", "Pa", "rho_B g h"},
    Scalar{"overburden", "Pa", "confining pressure P on the top of the bed"},
    Scalar{"mass_drift", "1", "max over the run of abs(M(t) - M(0)) / M(0), M the integral of c"},
    Scalar{"t_steady", "s", "time the run reached the steady state (absent if it did not)"},
    Scalar{"cvode_steps", "1", "CVODE internal steps", true},
    Scalar{"ranks", "1", "MPI ranks of the 2D run", true},
    Scalar{"krylov_iterations", "1", "linear iterations of the 2D run", true},
    Scalar{"particles", "1", "DEM particles", true},
    Scalar{"wall_grains_bottom", "1", "glued grains of a rough bottom wall (not in particles)",
           true},
    Scalar{"wall_grains_top", "1", "glued grains of a rough top wall (not in particles)", true},
    Scalar{"steps", "1", "DEM time steps, settling included", true},
    Scalar{"shear_steps", "1", "DEM time steps of the sheared phase", true},
    Scalar{"D_z", "m^2/s", "spanwise self-diffusivity from the MSD fit"},
    Scalar{"C_D", "1", "D_z / (gdot d_bar^2)"},
    Scalar{"D_y", "m^2/s", "gradient-direction diffusivity: mean over the MSD_y windows"},
    Scalar{"D_y_error", "m^2/s",
           "standard error of D_y over its windows (compare: over the runs' windows)"},
    Scalar{"C_D_y", "1", "D_y / (gdot d_bar^2)"},
    Scalar{"D_y_windows", "1", "MSD_y windows inside the fit window that D_y is the mean of", true},
    Scalar{"phi", "1", "mean solid volume fraction while shearing"},
    Scalar{"rho_B", "kg/m^3", "bulk density while shearing"},
    Scalar{"height", "m", "mean top-wall height while shearing"},
    Scalar{"velocity_profile_max_dev", "1",
           "max abs(u_x - gdot y_p) / (gdot h) over the interior bins"},
    Scalar{"velocity_profile_max_dev_local", "1",
           "max abs(u_x - gdot y_p) / (gdot y_p) over the interior bins"},
    Scalar{"contacts", "1", "touching pairs at the end of the DEM run", true},
    Scalar{"contact_overlap_mean", "1",
           "mean overlap delta / min(r_i, r_j) of the contacts at the end of the DEM run"},
    Scalar{"contact_overlap_max", "1",
           "largest overlap delta / min(r_i, r_j) of the contacts at the end of the DEM run"},
    Scalar{"top_wall_pressure_mean", "Pa", "mean normal stress on the top wall while shearing"},
    Scalar{"bottom_pressure_mean", "Pa", "mean normal stress on the bottom wall while shearing"},
    Scalar{"settle_time", "s", "time the bed took to settle"},
    Scalar{"settled_bottom_pressure", "Pa", "bottom-wall stress when settled"},
    Scalar{"settled_expected_bottom_pressure", "Pa", "P + particle weight / area when settled"},
    Scalar{"bin_width", "m", "width of the DEM profile bins"},
    Scalar{"wall_s", "s", "wall-clock time of the process"},
    Scalar{"particle_steps_per_s", "1/s", "particle time steps per second, sheared phase"},
    Scalar{"threads", "1", "threads of the DEM time step", true},
    Scalar{"yR_final_error", "1", "standard error of the DEM's plateau yR (compare)"},
    Scalar{"D_z_error", "m^2/s", "standard error of the DEM's D_z (compare)"},
    Scalar{"C_D_error", "1", "standard error of the DEM's C_D (compare)"},
    Scalar{"C_D_y_error", "1", "standard error of the DEM's C_D_y (compare)"},
    Scalar{"D_z_predicted", "m^2/s", "C_D gdot d_bar^2 with the case's C_D (compare)"},
    Scalar{"tau", "s", "relaxation time of the DEM's yR(t) (compare)"},
    Scalar{"window_start", "s", "start of the plateau window, sheared time (compare)"},
    Scalar{"window_end", "s", "end of the plateau window, sheared time (compare)"},
    Scalar{"yR_final_interior", "1",
           "DEM's plateau yR over the interior bins, a largest diameter from the walls (compare)"},
    Scalar{"yR_final_interior_error", "1", "standard error of yR_final_interior (compare)"},
    Scalar{"interior_low", "m", "bottom of the interior slab of yR_final_interior (compare)"},
    Scalar{"interior_high", "m", "top of the interior slab of yR_final_interior (compare)"},
};

}  // namespace

std::span<const Scalar> scalars() { return kScalars; }

const Scalar& scalar(std::string_view name) {
  const auto it = std::find_if(kScalars.begin(), kScalars.end(),
                               [&](const Scalar& s) { return s.name == name; });
  if (it == kScalars.end())
    throw std::logic_error(fmt::format("output schema: no scalar {} (src/io/schema.cpp)", name));
  return *it;
}

void write_scalars(H5Writer& h5, const Numbers& numbers) {
  nlohmann::json units = nlohmann::json::object();
  for (const auto& [name, value] : numbers) {
    units[name] = std::string(scalar(name).unit);
    h5.attribute("/", name, value);
  }
  h5.attribute("/", "units", units.dump());
}

void add_scalars(nlohmann::json& j, const Numbers& numbers) {
  for (const auto& [name, value] : numbers) {
    if (scalar(name).count)  // the same names as the files; counts stay integers in JSON
      j[name] = static_cast<long long>(value);
    else
      j[name] = value;
  }
}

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
  // No dataset holds a NaN (docs/output.md): a non-finite value here is a bug upstream, and the
  // file is not published with it (its temporary is discarded; exit 4, internal error).
  for (std::size_t k = 0; k < data.size(); ++k)
    if (!std::isfinite(data[k]))
      throw std::logic_error(
          fmt::format("{}: element {} is not finite ({}); not written", path, k, data[k]));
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
