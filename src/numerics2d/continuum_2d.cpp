#include "segmix/numerics2d/continuum_2d.hpp"

#include <fmt/format.h>
#include <hdf5.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "segmix/config/input_error.hpp"
#include "segmix/config/resources.hpp"
#include "segmix/io/hdf5_writer.hpp"
#include "segmix/numerics/continuum_1d.hpp"

namespace segmix::numerics2d {

Grid2D grid_of(const Case2D& c) {
  return Grid2D{c.numerics_2d.cells_x, c.numerics.cells, c.flow.length.value_or(0.0), c.flow.height,
                c.numerics_2d.x_boundary};
}

Transport2DParams transport_params_of(const Case2D& c) {
  return {c.flow.shear_rate, c.diffusivity(), c.numerics_2d.limiter};
}

namespace {

[[noreturn]] void bad_file(const Case2D& c, const std::string& reason) {
  throw config::InputError(c.source, "velocity.file",
                           fmt::format("{}: {}", c.velocity.file.string(), reason));
}

// Largest cell speed accepted: a face takes the mean of its two cells, 0.5 (a + b), which is
// finite for any two values of at most half the largest double.
constexpr double kMaxCellSpeed = 0.5 * std::numeric_limits<double>::max();  // m/s

// Every value of a velocity file is finite and at most kMaxCellSpeed in magnitude.
void check_cell_values(const Case2D& c, const char* name, const std::vector<double>& v,
                       const Grid2D& g) {
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (!(std::fabs(v[k]) <= kMaxCellSpeed)) {
      const long j = static_cast<long>(k) / g.nx, i = static_cast<long>(k) % g.nx;
      bad_file(c, fmt::format("{}[{}, {}] = {} must be finite and at most {} m/s in magnitude "
                              "(a face takes the mean of its two cells)",
                              name, j, i, config::format_value(v[k]),
                              config::format_value(kMaxCellSpeed)));
    }
  }
}

// CSV: ny rows (bottom row j = 0 first) of nx comma-separated u values; '#' lines are comments.
std::vector<double> read_csv_cells(const Case2D& c, const Grid2D& g) {
  std::error_code ec;
  if (std::filesystem::is_directory(c.velocity.file, ec)) bad_file(c, "is a directory, not a file");
  std::ifstream in(c.velocity.file);
  if (!in) bad_file(c, "cannot be opened");
  std::vector<double> u;
  std::string line;
  long rows = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    // Stop at the first row beyond the grid: a huge file is not read into memory whole.
    if (rows == g.ny) {
      bad_file(c,
               fmt::format("has more than {} rows, the grid has numerics.cells = {}", g.ny, g.ny));
    }
    std::stringstream ss(line);
    std::string cell;
    long cols = 0;
    while (std::getline(ss, cell, ',')) {
      // The whole cell is the number (blanks around it allowed, e.g. the '\r' of CRLF files):
      // "0&1" is not read as 0.
      std::size_t used = 0;
      try {
        u.push_back(std::stod(cell, &used));
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || cell.find_first_not_of(" \t\r", used) != std::string::npos)
        bad_file(c, fmt::format("row {}: '{}' is not a number", rows + 1, config::echo(cell)));
      ++cols;
    }
    if (cols != g.nx) {
      bad_file(c, fmt::format("row {} has {} values, the grid has numerics.cells_x = {}", rows + 1,
                              cols, g.nx));
    }
    ++rows;
  }
  if (rows != g.ny) {
    bad_file(c, fmt::format("has {} rows, the grid has numerics.cells = {}", rows, g.ny));
  }
  check_cell_values(c, "u", u, g);
  return u;
}

// HDF5: 2D double datasets /u and optionally /v of shape [ny, nx].
std::vector<double> read_h5_cells(const Case2D& c, const Grid2D& g, hid_t file, const char* name,
                                  bool required) {
  if (H5Lexists(file, name, H5P_DEFAULT) <= 0) {
    if (required) bad_file(c, fmt::format("has no dataset {}", name));
    return {};
  }
  io::H5Handle ds(H5Dopen2(file, name, H5P_DEFAULT), H5Dclose);
  // A group, a dangling soft link or a cycle of them has the name but is no dataset.
  if (ds.get() < 0) bad_file(c, fmt::format("{} is not a dataset", name));
  io::H5Handle space(H5Dget_space(ds.get()), H5Sclose);
  hsize_t dims[2] = {0, 0};
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank != 2) bad_file(c, fmt::format("{} has rank {}, expected 2 ([ny, nx])", name, rank));
  H5Sget_simple_extent_dims(space.get(), dims, nullptr);
  if (dims[0] != static_cast<hsize_t>(g.ny) || dims[1] != static_cast<hsize_t>(g.nx)) {
    bad_file(c, fmt::format("{} has shape [{}, {}], the grid is [numerics.cells, "
                            "numerics.cells_x] = [{}, {}]",
                            name, dims[0], dims[1], g.ny, g.nx));
  }
  std::vector<double> v(g.cells());
  if (H5Dread(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0) {
    bad_file(c, fmt::format("{} could not be read as doubles", name));
  }
  check_cell_values(c, name, v, g);
  return v;
}

// Overlap of [a, b] with [lo, hi], as a fraction of b - a.
double overlap(double a, double b, double lo, double hi) {
  return std::max(0.0, std::min(b, hi) - std::max(a, lo)) / (b - a);
}

}  // namespace

FaceVelocity velocity_of(const Case2D& c, const Grid2D& grid) {
  if (c.velocity.kind != VelocityKind::File) {
    return FaceVelocity::analytic(c.velocity.kind, c.flow.shear_rate, c.velocity.speed, grid);
  }
  const auto& path = c.velocity.file;
  if (path.extension() == ".csv")
    return FaceVelocity::from_cell_values(read_csv_cells(c, grid), {}, grid);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // our messages, not HDF5's stack dump
  io::H5Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (file.get() < 0) bad_file(c, "cannot be opened as HDF5");
  auto u = read_h5_cells(c, grid, file.get(), "/u", true);
  auto v = read_h5_cells(c, grid, file.get(), "/v", false);
  return FaceVelocity::from_cell_values(std::move(u), std::move(v), grid);
}

double initial_cell_value(const Case2D& c, const Grid2D& g, long i, long j) {
  const double x0 = g.xf(i), x1 = g.xf(i + 1), y0 = g.yf(j), y1 = g.yf(j + 1);
  const double h = g.height, l = g.length, c0 = c.initial.c0;
  const auto& p = c.patch;
  switch (c.initial.kind) {
    case config::InitialKind::Mixed:
      return c0;
    case config::InitialKind::RisingTop:
      return overlap(y0, y1, (1.0 - c0) * h, h);
    case config::InitialKind::RisingBottom:
      return overlap(y0, y1, 0.0, c0 * h);
    case config::InitialKind::LateralHalf:
      return overlap(x0, x1, 0.0, c0 * l);
    case config::InitialKind::Patch: {
      const double f = overlap(x0, x1, p.x - 0.5 * p.width, p.x + 0.5 * p.width) *
                       overlap(y0, y1, p.y - 0.5 * p.height, p.y + 0.5 * p.height);
      return f * p.c + (1.0 - f) * c0;
    }
    case config::InitialKind::Profile:
      break;  // rejected by the parser in 2D
  }
  throw std::logic_error("initial.kind not available in 2D");
}

void check_run_size_2d(const Case2D& c, int ranks) {
  // In double: numerics.cells_x * numerics.cells may overflow a long.
  const double cells =
      static_cast<double>(c.numerics_2d.cells_x) * static_cast<double>(c.numerics.cells);
  // This PETSc counts the grid's cells in 32-bit PetscInt (no 64-bit indices).
  const double max_cells = static_cast<double>(std::numeric_limits<PetscInt>::max());
  if (cells > max_cells) {
    throw config::InputError(
        c.source, "numerics.cells_x, numerics.cells",
        fmt::format("the grid {} x {} has {} cells; PETSc's indices (PetscInt) count at most {}",
                    c.numerics_2d.cells_x, c.numerics.cells, config::format_value(cells),
                    config::format_value(max_cells)));
  }
  // Doubles per cell (counted from the code, a lower bound, config/resources.hpp): the initial
  // and the integrator's state, its ghosted local copy and the face velocities (5); CVODE's
  // vectors y, ewt, acor, tempv, ftemp (5) and BDF history zn[0..max_order]; SPGMR's Krylov
  // basis (krylov_dim + 1) and its two work vectors; the preconditioner's 5-point matrix
  // (5 values and 5 column indices a row: 7.5 doubles); on rank 0 the gathered field and the
  // final field (2, not divided among the ranks).
  const auto& s = c.solver;
  const double distributed = 5.0 + 5.0 + (s.max_order + 1.0) + (s.krylov_dim + 1.0) + 2.0 +
                             (s.precondition ? 7.5 : 0.0) +
                             (c.velocity.kind == VelocityKind::File ? 2.0 : 0.0);
  const double rows = static_cast<double>(config::output_times(c));
  const double bytes =
      8.0 * cells * (distributed / std::max(1, ranks) + 2.0) + 24.0 * rows;  // t, yR, mass a row
  config::require_memory(
      c.source,
      24.0 * rows > 8.0 * cells * distributed ? "run.t_end, run.output_interval"
                                              : "numerics.cells_x, numerics.cells",
      bytes,
      fmt::format("a {} x {} grid ({} rank{}) and {} output times", c.numerics_2d.cells_x,
                  c.numerics.cells, ranks, ranks == 1 ? "" : "s", config::format_value(rows)));
}

CvodePetscOptions cvode_options_of(const Case2D& c) {
  return {c.numerics.rtol, c.numerics.atol, c.numerics.max_steps, c.solver};
}

namespace {

struct GlobalMoments {
  double sum_c, sum_yc, min_c, max_c;
};

GlobalMoments global_moments(const DistributedGrid& dg, Vec v) {
  const PetscScalar* a = nullptr;
  petsc_check(VecGetArrayRead(v, &a), "VecGetArrayRead");
  const Moments m = moments(dg.grid(), a, dg.owned());
  petsc_check(VecRestoreArrayRead(v, &a), "VecRestoreArrayRead");
  double sums[2] = {m.sum_c, m.sum_yc}, gs[2];
  MPI_Allreduce(sums, gs, 2, MPI_DOUBLE, MPI_SUM, dg.comm());
  double lo = m.min_c, hi = m.max_c, glo, ghi;
  MPI_Allreduce(&lo, &glo, 1, MPI_DOUBLE, MPI_MIN, dg.comm());
  MPI_Allreduce(&hi, &ghi, 1, MPI_DOUBLE, MPI_MAX, dg.comm());
  return {gs[0], gs[1], glo, ghi};
}

}  // namespace

FieldSummary summarize_field(const Grid2D& grid, std::span<const double> c) {
  FieldSummary f;
  if (c.empty()) return f;
  f.c_min = *std::min_element(c.begin(), c.end());
  f.c_max = *std::max_element(c.begin(), c.end());
  for (long j = 0; j < grid.ny; ++j) {
    const auto row =
        c.subspan(static_cast<std::size_t>(j * grid.nx), static_cast<std::size_t>(grid.nx));
    const auto [lo, hi] = std::minmax_element(row.begin(), row.end());
    f.x_contrast = std::max(f.x_contrast, *hi - *lo);
  }
  return f;
}

Transient2DOutcome run_transient_2d(const Case2D& c, MPI_Comm comm, const FieldObserver2D& observer,
                                    const StopCheck& stop) {
  ensure_petsc();
  int ranks = 1;
  MPI_Comm_size(comm, &ranks);
  check_run_size_2d(c, ranks);
  const Grid2D grid = grid_of(c);
  const FaceVelocity velocity = velocity_of(c, grid);
  DistributedGrid dg(comm, grid, Transport2D::kStencilWidth);
  const Transport2D op(grid, numerics::segregation_field_of(c), velocity, transport_params_of(c),
                       dg.owned());
  PetscVec c0 = dg.create_global();
  dg.fill(c0.get(), [&](long i, long j) { return initial_cell_value(c, grid, i, j); });

  Transient2DOutcome out;
  out.grid = grid;
  out.ranks = dg.size();
  const double cell_area = grid.dx() * grid.dy();
  double mass0 = 0.0;
  auto record = [&](double t, Vec v) {
    const auto m = global_moments(dg, v);
    const double mass = m.sum_c * cell_area;
    if (out.times.empty()) {
      mass0 = mass;
      out.c_min = m.min_c;
      out.c_max = m.max_c;
    }
    out.times.push_back(t);
    out.mass.push_back(mass);
    out.yR.push_back(segregation_index(m.sum_c, m.sum_yc, grid.height));
    if (mass0 > 0.0) out.mass_drift = std::max(out.mass_drift, std::fabs(mass - mass0) / mass0);
    out.c_min = std::min(out.c_min, m.min_c);
    out.c_max = std::max(out.c_max, m.max_c);
    if (observer) {
      const auto field = dg.gather_to_zero(v);
      if (dg.rank() == 0) observer(t, field, out.yR.back(), mass);
    }
  };
  // All ranks stop at the same output time, or the next collective call would hang.
  auto stop_here = [&] {
    if (!stop) return false;
    int mine = stop() ? 1 : 0, any = 0;
    MPI_Allreduce(&mine, &any, 1, MPI_INT, MPI_MAX, comm);
    return out.stopped = any != 0;
  };

  // The integrator first: its KSP reads the PETSc options (-ksp_type bogus is bad input), and
  // a refused option must leave no output file behind, so the t = 0 row is recorded after it.
  MPI_Barrier(comm);
  const double t_start = MPI_Wtime();
  CvodePetsc integrator(op, dg, c0.get(), 0.0, cvode_options_of(c));
  record(0.0, c0.get());
  const double dt = c.run.output_interval, t_end = c.run.t_end;
  const std::int64_t n_out = config::output_times(c) - 1;
  for (std::int64_t k = 1; k <= n_out && !stop_here(); ++k) {
    const double tout = std::min(t_end, static_cast<double>(k) * dt);
    try {
      integrator.advance_to(tout);
    } catch (const numerics::IntegrationFailure& e) {
      out.failure = e.what();
      break;
    }
    record(tout, integrator.state());
  }
  const double wall = MPI_Wtime() - t_start;
  MPI_Allreduce(&wall, &out.wall_time, 1, MPI_DOUBLE, MPI_MAX, comm);
  out.stats = integrator.stats();
  out.c_final = dg.gather_to_zero(integrator.state());

  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  const double rss_mb = static_cast<double>(ru.ru_maxrss) / 1024.0;  // Linux: kB
  MPI_Allreduce(&rss_mb, &out.max_rss_mb, 1, MPI_DOUBLE, MPI_MAX, comm);
  MPI_Allreduce(&rss_mb, &out.sum_rss_mb, 1, MPI_DOUBLE, MPI_SUM, comm);
  return out;
}

}  // namespace segmix::numerics2d
