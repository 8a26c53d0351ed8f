#pragma once
// The case of the 2D solver (numerics.dimension = 2): the shared sections (config::Case) plus
// the keys only the 2D solver reads, declared once in keys_2d() (docs/cases.md "2D keys"):
//   numerics.cells_x, numerics.x_boundary, numerics.limiter   the x direction and advection
//   [velocity]                                                the prescribed steady velocity
//   initial.patch_*                                           the "patch" initial condition
//   [solver]                                                  the CVODE/SPGMR switches
// With numerics.dimension = 1 each of these keys is an error naming it (reject_2d_keys).

#include <filesystem>
#include <optional>
#include <span>
#include <string>

#include "segmix/config/case.hpp"
#include "segmix/config/key_table.hpp"
#include "segmix/numerics2d/choices.hpp"
#include "segmix/numerics2d/cvode_petsc.hpp"

namespace segmix::numerics2d {

/// [numerics], 2D part: the streamwise direction and the advection scheme.
struct Numerics2DParams {
  long cells_x = 0;                            // -, streamwise cells, >= 3 (required)
  XBoundary x_boundary = XBoundary::Periodic;  // "periodic" | "walled"; default "periodic"
  Limiter limiter = Limiter::VanLeer;          // "van_leer"|"koren"|"minmod"|"upwind"
};

/// [velocity]: the prescribed steady velocity (velocity_field.hpp has the formulas).
struct VelocityParams {
  VelocityKind kind = VelocityKind::SimpleShear;  // default: u = (gdot y, 0)
  double speed = 0.0;  // m/s, U of "uniform" (u = U) and "cellular" (max |u|); required there
  std::filesystem::path file;  // "file": .h5 (/u, optional /v, [ny, nx]) or .csv (ny rows of nx u)
};

/// initial.patch_*: for initial.kind = "patch", c = c in the rectangle, initial.c0 elsewhere
/// (cell averages, so the discrete mass is exact). "lateral_half" (c = 1 for x < c0 l) has none.
struct PatchParams {
  double x = 0.0;       // m, centre; default l/2
  double y = 0.0;       // m, centre; default h/2
  double width = 0.0;   // m, along x, > 0, inside [0, l] (required)
  double height = 0.0;  // m, along y, > 0, inside [0, h] (required)
  double c = 1.0;       // -, concentration in the patch, [0, 1]; default 1
};

/// A validated 2D case. Derives from the shared case so every shared accessor (overburden(),
/// segregation_field_params(), ...) and every function of a config::Case applies unchanged.
struct Case2D : config::Case {
  Numerics2DParams numerics_2d;
  VelocityParams velocity;
  PatchParams patch;
  SolverSettings solver;  // [solver]; defaults in cvode_petsc.hpp
};

/// The 2D table (docs/cases.md lists it after the shared one).
const config::KeyTable& keys_2d();

/// Read and validate the 2D keys of `reader` on top of `shared` (numerics.dimension = 2).
/// Does not finish(). Throws InputError.
Case2D read_case_2d(config::CaseReader& reader, config::Case shared);

/// For numerics.dimension = 1: fail on the first 2D key present, and on the 2D initial kinds.
void reject_2d_keys(const config::CaseReader& reader, const config::Case& shared);

/// Open, read (shared + 2D; the [dem] section left aside) and finish a 2D case. Fails unless
/// numerics.dimension = 2.
Case2D load_case_2d(const std::optional<std::filesystem::path>& path,
                    std::span<const std::string> overrides);

}  // namespace segmix::numerics2d
