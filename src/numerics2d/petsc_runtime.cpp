#include "segmix/numerics2d/petsc_runtime.hpp"

#include <fmt/format.h>

#include <cstdarg>
#include <cstdio>
#include <cstdlib>

#include "segmix/config/input_error.hpp"

namespace segmix::numerics2d {

namespace {

// The command line's PETSc options (for naming the one at fault) and the first message of the
// last PETSc error (our handler keeps it instead of printing PETSc's traceback).
std::vector<std::string>& user_options() {
  static std::vector<std::string> options;
  return options;
}
std::string& last_error_message() {
  static std::string message;
  return message;
}

PetscErrorCode keep_message(MPI_Comm, int, const char*, const char*, PetscErrorCode n,
                            PetscErrorType p, const char* mess, void*) {
  if (p == PETSC_ERROR_INITIAL) last_error_message() = mess ? mess : "";
  return n;
}

// PETSc prints its reports (-log_view, -options_left, -help) through PetscVFPrintf to
// PETSC_STDOUT; stdout belongs to segmix (--json must stay one JSON object), so everything PETSc
// would write there goes to stderr.
PetscErrorCode (*petsc_vfprintf)(FILE*, const char[], va_list) = nullptr;
PetscErrorCode vfprintf_to_stderr(FILE* fd, const char format[], va_list args) {
  return petsc_vfprintf(fd == stdout ? stderr : fd, format, args);
}

std::string error_text(PetscErrorCode ierr) {
  if (!last_error_message().empty()) return last_error_message();
  const char* text = nullptr;
  PetscErrorMessage(ierr, &text, nullptr);
  return text ? text : "?";
}

void finalize_petsc() {
  PetscBool finalized = PETSC_FALSE;
  PetscFinalized(&finalized);
  if (!finalized) PetscFinalize();
}

}  // namespace

void petsc_check(PetscErrorCode ierr, const char* call) {
  if (ierr == 0) return;
  throw PetscFailure(fmt::format("PETSc: {} failed (error {}: {})", call, static_cast<int>(ierr),
                                 error_text(ierr)));
}

void petsc_check_options(PetscErrorCode ierr, const char* call) {
  if (ierr == 0) return;
  const std::string message = error_text(ierr);
  // Name the option whose value PETSc rejected ("-ksp_type bogus": the message quotes
  // "bogus"), else every PETSc option of the command line.
  const auto& opts = user_options();
  std::string culprit;
  for (std::size_t k = 0; k + 1 < opts.size(); ++k) {
    if (opts[k].starts_with('-') && !opts[k + 1].starts_with('-') &&
        message.find(opts[k + 1]) != std::string::npos) {
      culprit = opts[k] + " " + opts[k + 1];
      break;
    }
  }
  if (culprit.empty()) {
    for (const auto& o : opts) culprit += (culprit.empty() ? "" : " ") + o;
  }
  throw config::InputError("command line",
                           culprit.empty() ? fmt::format("PETSc {}", call) : culprit,
                           fmt::format("PETSc: {}", message));
}

void ensure_petsc(std::span<const std::string> options) {
  PetscBool up = PETSC_FALSE;
  petsc_check(PetscInitialized(&up), "PetscInitialized");
  auto& kept = user_options();
  kept.insert(kept.end(), options.begin(), options.end());
  if (up) {
    std::string joined;
    for (const auto& o : options) joined += o + " ";
    if (!joined.empty())
      petsc_check(PetscOptionsInsertString(nullptr, joined.c_str()), "PetscOptionsInsertString");
    return;
  }
  if (!petsc_vfprintf) {
    petsc_vfprintf = PetscVFPrintf;
    PetscVFPrintf = vfprintf_to_stderr;
  }
  // Before PetscInitialize, so that a bad -options_file is one message too.
  petsc_check(PetscPushErrorHandler(keep_message, nullptr), "PetscPushErrorHandler");
  // PetscInitialize keeps argv: it must outlive PETSc, hence static storage.
  static std::vector<std::string> args;
  static std::vector<char*> argv;
  args.assign(1, "segmix");
  args.insert(args.end(), options.begin(), options.end());
  argv.clear();
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  int argc = static_cast<int>(args.size());
  char** p = argv.data();
  petsc_check_options(PetscInitialize(&argc, &p, nullptr, nullptr), "PetscInitialize");
  PETSC_STDOUT = stderr;
  std::atexit(finalize_petsc);
}

DistributedGrid::DistributedGrid(MPI_Comm comm, const Grid2D& grid, long stencil_width)
    : grid_(grid), comm_(comm) {
  MPI_Comm_rank(comm, &rank_);
  MPI_Comm_size(comm, &size_);
  const DMBoundaryType bx =
      grid.x_boundary == XBoundary::Periodic ? DM_BOUNDARY_PERIODIC : DM_BOUNDARY_NONE;
  auto make = [&](PetscDM& dm, PetscInt width, PetscInt m, PetscInt n, const PetscInt* lx,
                  const PetscInt* ly) {
    petsc_check(
        DMDACreate2d(comm, bx, DM_BOUNDARY_NONE, DMDA_STENCIL_STAR, static_cast<PetscInt>(grid.nx),
                     static_cast<PetscInt>(grid.ny), m, n, 1, width, lx, ly, dm.out()),
        "DMDACreate2d");
    if (!lx) petsc_check_options(DMSetFromOptions(dm.get()), "DMSetFromOptions");
    petsc_check(DMSetUp(dm.get()), "DMSetUp");
  };
  make(dm_, static_cast<PetscInt>(stencil_width), PETSC_DECIDE, PETSC_DECIDE, nullptr, nullptr);
  PetscInt M = 0, N = 0, px = 0, py = 0;
  petsc_check(DMDAGetInfo(dm_.get(), nullptr, &M, &N, nullptr, &px, &py, nullptr, nullptr, nullptr,
                          nullptr, nullptr, nullptr, nullptr),
              "DMDAGetInfo");
  if (M != grid.nx || N != grid.ny) {  // e.g. -da_grid_x or -da_refine on the command line
    // Bad input, not a PETSc failure: the grid is the case's (numerics.cells_x, cells).
    throw config::InputError("command line", "PETSc options",
                             fmt::format("resized the grid to {} x {}; the case sets "
                                         "numerics.cells_x = {}, numerics.cells = {}",
                                         M, N, grid.nx, grid.ny));
  }
  const PetscInt *lx = nullptr, *ly = nullptr;
  petsc_check(DMDAGetOwnershipRanges(dm_.get(), &lx, &ly, nullptr), "DMDAGetOwnershipRanges");
  // Copy: the ranges belong to dm_ and the second DMDA must not alias them.
  std::vector<PetscInt> lxv(lx, lx + px), lyv(ly, ly + py);
  make(matrix_dm_, 1, px, py, lxv.data(), lyv.data());

  PetscInt xs, ys, xm, ym, gxs, gys, gxm, gym;
  petsc_check(DMDAGetCorners(dm_.get(), &xs, &ys, nullptr, &xm, &ym, nullptr), "DMDAGetCorners");
  petsc_check(DMDAGetGhostCorners(dm_.get(), &gxs, &gys, nullptr, &gxm, &gym, nullptr),
              "DMDAGetGhostCorners");
  owned_ = {xs, ys, xm, ym};
  ghosted_ = {gxs, gys, gxm, gym};
  petsc_check(DMDACreateNaturalVector(dm_.get(), natural_.out()), "DMDACreateNaturalVector");
  petsc_check(VecScatterCreateToZero(natural_.get(), to_zero_.out(), zero_.out()),
              "VecScatterCreateToZero");
}

PetscVec DistributedGrid::create_global() const {
  PetscVec v;
  petsc_check(DMCreateGlobalVector(dm_.get(), v.out()), "DMCreateGlobalVector");
  return v;
}

PetscVec DistributedGrid::create_local() const {
  PetscVec v;
  petsc_check(DMCreateLocalVector(dm_.get(), v.out()), "DMCreateLocalVector");
  return v;
}

void DistributedGrid::fill(Vec global, const std::function<double(long, long)>& value) const {
  PetscScalar* a = nullptr;
  petsc_check(VecGetArray(global, &a), "VecGetArray");
  for (long j = owned_.ys; j < owned_.ys + owned_.ym; ++j) {
    for (long i = owned_.xs; i < owned_.xs + owned_.xm; ++i) a[owned_.offset(i, j)] = value(i, j);
  }
  petsc_check(VecRestoreArray(global, &a), "VecRestoreArray");
}

std::vector<double> DistributedGrid::gather_to_zero(Vec global) const {
  petsc_check(DMDAGlobalToNaturalBegin(dm_.get(), global, INSERT_VALUES, natural_.get()),
              "DMDAGlobalToNaturalBegin");
  petsc_check(DMDAGlobalToNaturalEnd(dm_.get(), global, INSERT_VALUES, natural_.get()),
              "DMDAGlobalToNaturalEnd");
  petsc_check(
      VecScatterBegin(to_zero_.get(), natural_.get(), zero_.get(), INSERT_VALUES, SCATTER_FORWARD),
      "VecScatterBegin");
  petsc_check(
      VecScatterEnd(to_zero_.get(), natural_.get(), zero_.get(), INSERT_VALUES, SCATTER_FORWARD),
      "VecScatterEnd");
  std::vector<double> out;
  if (rank_ == 0) {
    const PetscScalar* a = nullptr;
    petsc_check(VecGetArrayRead(zero_.get(), &a), "VecGetArrayRead");
    out.assign(a, a + grid_.cells());
    petsc_check(VecRestoreArrayRead(zero_.get(), &a), "VecRestoreArrayRead");
  }
  return out;
}

void DistributedGrid::scatter_from_zero(std::span<const double> natural, Vec global) const {
  if (rank_ == 0) {
    if (natural.size() != grid_.cells()) throw std::invalid_argument("scatter_from_zero: size");
    PetscScalar* a = nullptr;
    petsc_check(VecGetArray(zero_.get(), &a), "VecGetArray");
    std::copy(natural.begin(), natural.end(), a);
    petsc_check(VecRestoreArray(zero_.get(), &a), "VecRestoreArray");
  }
  petsc_check(
      VecScatterBegin(to_zero_.get(), zero_.get(), natural_.get(), INSERT_VALUES, SCATTER_REVERSE),
      "VecScatterBegin");
  petsc_check(
      VecScatterEnd(to_zero_.get(), zero_.get(), natural_.get(), INSERT_VALUES, SCATTER_REVERSE),
      "VecScatterEnd");
  petsc_check(DMDANaturalToGlobalBegin(dm_.get(), natural_.get(), INSERT_VALUES, global),
              "DMDANaturalToGlobalBegin");
  petsc_check(DMDANaturalToGlobalEnd(dm_.get(), natural_.get(), INSERT_VALUES, global),
              "DMDANaturalToGlobalEnd");
}

}  // namespace segmix::numerics2d
