#pragma once
// PETSc plumbing of the 2D solver: lazy PetscInitialize / PetscFinalize at exit, RAII owners of
// PETSc objects, and DistributedGrid, the DMDA that spreads a Grid2D over the processes of a
// communicator (x periodic or not, y never periodic, star stencil).
//
// Only the adapters (this file, cvode_petsc.hpp) and their implementation include PETSc; the
// physics (transport_2d.hpp) sees plain arrays and Boxes.

#include <petscdmda.h>
#include <petscksp.h>

#include <functional>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "segmix/numerics2d/grid2d.hpp"

namespace segmix::numerics2d {

/// Thrown when a PETSc call fails; the message names the call and PETSc's error text.
class PetscFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
/// Throw PetscFailure unless ierr == 0 (the message is PETSc's own, not its traceback).
void petsc_check(PetscErrorCode ierr, const char* call);
/// For calls that read the PETSc options (KSPSetFromOptions, ...): a failure is bad input, an
/// InputError naming the command-line option PETSc rejected (exit status 2).
void petsc_check_options(PetscErrorCode ierr, const char* call);

/// Initialise PETSc (and MPI, if nobody has) once per process, with `options` as if given on the
/// command line after the program name (e.g. {"-ksp_type", "gmres", "-log_view"}); PETSc is
/// finalised at exit (so -log_view prints its report then). If PETSc is already initialised the
/// options are inserted into its database. Collective on MPI_COMM_WORLD. PETSc's printed output
/// (-log_view, -options_left, -help) goes to stderr, stdout is segmix's; PETSc errors are not
/// printed but carried by the exceptions of petsc_check / petsc_check_options.
void ensure_petsc(std::span<const std::string> options = {});

/// Owner of one PETSc object: Destroy(&obj) on scope exit.
template <typename T, PetscErrorCode (*Destroy)(T*)>
class PetscHandle {
 public:
  PetscHandle() = default;
  explicit PetscHandle(T obj) : obj_(obj) {}
  PetscHandle(const PetscHandle&) = delete;
  PetscHandle& operator=(const PetscHandle&) = delete;
  PetscHandle(PetscHandle&& o) noexcept : obj_(o.obj_) { o.obj_ = nullptr; }
  PetscHandle& operator=(PetscHandle&& o) noexcept {
    if (this != &o) {
      reset();
      obj_ = o.obj_;
      o.obj_ = nullptr;
    }
    return *this;
  }
  ~PetscHandle() { reset(); }
  T get() const noexcept { return obj_; }
  /// Address to pass to a PETSc creator (releases the current object first).
  T* out() {
    reset();
    return &obj_;
  }
  void reset() {
    if (obj_) Destroy(&obj_);
    obj_ = nullptr;
  }
  explicit operator bool() const noexcept { return obj_ != nullptr; }

 private:
  T obj_ = nullptr;
};
using PetscVec = PetscHandle<Vec, VecDestroy>;
using PetscMat = PetscHandle<Mat, MatDestroy>;
using PetscDM = PetscHandle<DM, DMDestroy>;
using PetscKSP = PetscHandle<KSP, KSPDestroy>;
using PetscScatter = PetscHandle<VecScatter, VecScatterDestroy>;

/// The DMDA of a Grid2D on `comm`. The layout is PETSc's choice (or -da_processors_x/y).
class DistributedGrid {
 public:
  DistributedGrid(MPI_Comm comm, const Grid2D& grid, long stencil_width);

  const Grid2D& grid() const { return grid_; }
  MPI_Comm comm() const { return comm_; }
  int rank() const { return rank_; }
  int size() const { return size_; }
  /// The DMDA of the state (ghost width `stencil_width`).
  DM dm() const { return dm_.get(); }
  /// Same layout, ghost width 1: the 5-point preconditioner matrix is created from it.
  DM matrix_dm() const { return matrix_dm_.get(); }
  Box owned() const { return owned_; }
  Box ghosted() const { return ghosted_; }

  PetscVec create_global() const;
  PetscVec create_local() const;
  /// Global vector with c(i, j) = value(i, j) on every owned cell (collective).
  void fill(Vec global, const std::function<double(long i, long j)>& value) const;
  /// Scatter the global vector, natural [y][x] order, to rank 0 (collective); other ranks get
  /// an empty vector.
  std::vector<double> gather_to_zero(Vec global) const;
  /// Set a global vector from a natural-order array given on rank 0 (collective; the argument
  /// is ignored on other ranks).
  void scatter_from_zero(std::span<const double> natural, Vec global) const;

 private:
  Grid2D grid_;
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  PetscDM dm_, matrix_dm_;
  Box owned_, ghosted_;
  PetscVec natural_, zero_;  // scratch for gathers
  PetscScatter to_zero_;
};

}  // namespace segmix::numerics2d
