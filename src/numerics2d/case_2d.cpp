#include "segmix/numerics2d/case_2d.hpp"

#include <fmt/format.h>

#include <cmath>

namespace segmix::numerics2d {

namespace {

using config::format_value;
using config::KeySpec;
using enum config::KeyType;
using enum config::Presence;

// Defaults come from the parameter structs' initialisers (this header, cvode_petsc.hpp).
const Numerics2DParams kNumerics{};
const VelocityParams kVelocity{};
const PatchParams kPatch{};
const SolverSettings kSolver{};

const KeySpec kKeys2D[] = {
    {.name = "numerics.cells_x",
     .type = Integer,
     .presence = Required,
     .bounds = config::at_least(3),
     .help = "cells along x"},
    {.name = "numerics.x_boundary",
     .type = Choice,
     .text_default = kXBoundaryNames[static_cast<int>(kNumerics.x_boundary)],
     .choices = kXBoundaryNames,
     .rule = "`walled` needs a velocity with no flow through x = 0, l",
     .help = "x = 0, l periodic, or closed walls (zero normal flux)"},
    {.name = "numerics.limiter",
     .type = Choice,
     .text_default = kLimiterNames[static_cast<int>(kNumerics.limiter)],
     .choices = kLimiterNames,
     .help = "slope limiter of the MUSCL advection flux (docs/numerics2d.md)"},
    {.name = "velocity.kind",
     .type = Choice,
     .text_default = kVelocityKindNames[static_cast<int>(kVelocity.kind)],
     .choices = kVelocityKindNames,
     .help = "prescribed steady velocity: `u = (gdot y, 0)`, uniform, cellular, none, or a file"},
    {.name = "velocity.speed",
     .unit = "m/s",
     .presence = Required,
     .rule = "finite",
     .when = "`uniform` and `cellular` only",
     .help = "U of `uniform` (`u = U`), max abs(u) of `cellular`"},
    {.name = "velocity.file",
     .type = Path,
     .presence = Required,
     .rule = "`.h5`, `.hdf5` or `.csv`",
     .when = "`file` only",
     .help = "cell values: HDF5 `/u` (optional `/v`) of shape [ny, nx], or CSV of ny rows of nx "
             "u; relative to the case file"},
    {.name = "initial.patch_width",
     .unit = "m",
     .presence = Required,
     .bounds = config::kPositive,
     .when = "`initial.kind = \"patch\"` only",
     .help = "patch extent along x"},
    {.name = "initial.patch_height",
     .unit = "m",
     .presence = Required,
     .bounds = config::kPositive,
     .when = "`initial.kind = \"patch\"` only",
     .help = "patch extent along y"},
    {.name = "initial.patch_x",
     .unit = "m",
     .rule = "the patch lies inside 0 <= x <= l",
     .when = "`initial.kind = \"patch\"` only",
     .default_note = "l/2",
     .help = "patch centre x"},
    {.name = "initial.patch_y",
     .unit = "m",
     .rule = "the patch lies inside 0 <= y <= h",
     .when = "`initial.kind = \"patch\"` only",
     .default_note = "h/2",
     .help = "patch centre y"},
    {.name = "initial.patch_c",
     .real_default = kPatch.c,
     .bounds = config::interval(0.0, true, 1.0, true),
     .when = "`initial.kind = \"patch\"` only",
     .help = "concentration in the patch (initial.c0 elsewhere)"},
    {.name = "solver.precondition",
     .type = Boolean,
     .bool_default = kSolver.precondition,
     .help = "precondition SPGMR with the PETSc KSP/PC (chosen by -ksp_*, -pc_* options)"},
    {.name = "solver.krylov_dim",
     .type = Integer,
     .int_default = kSolver.krylov_dim,
     .bounds = config::at_least(1),
     .help = "SPGMR maximum Krylov dimension"},
    {.name = "solver.eps_lin",
     .real_default = kSolver.eps_lin,
     .bounds = config::kPositive,
     .help = "CVODE's ratio of linear to nonlinear tolerance"},
    {.name = "solver.gram_schmidt",
     .type = Choice,
     .text_default = kGramSchmidtNames[static_cast<int>(kSolver.gram_schmidt)],
     .choices = kGramSchmidtNames,
     .help = "SPGMR orthogonalisation (classical: fused reductions, fewer messages)"},
    {.name = "solver.max_order",
     .type = Integer,
     .int_default = kSolver.max_order,
     .bounds = config::interval(1, true, 5, true),
     .help = "highest BDF order (2: A-stable near the imaginary axis, docs/numerics2d.md)"},
    {.name = "solver.stability_limit_detection",
     .type = Boolean,
     .bool_default = kSolver.stability_limit_detection,
     .help = "CVODE's BDF stability limit detection"},
};

const config::KeyTable kTable2D{
    "2d", "2D keys",
    "Read by `segmix run` with `numerics.dimension = 2` (docs/numerics2d.md); with "
    "`numerics.dimension = 1` each of them is an error. PETSc's own options (`-ksp_type`, "
    "`-pc_type`, `-log_view`, `-options_file F`, ...) follow CASE on the command line.",
    kKeys2D};

void read_numerics_2d(config::CaseReader& r, Case2D& c) {
  const auto& t = kTable2D;
  c.numerics_2d.cells_x = config::read_int(r, t["numerics.cells_x"]);
  c.numerics_2d.x_boundary = config::read_enum<XBoundary>(r, t["numerics.x_boundary"]);
  c.numerics_2d.limiter = config::read_enum<Limiter>(r, t["numerics.limiter"]);
}

void read_velocity(config::CaseReader& r, Case2D& c) {
  const auto& t = kTable2D;
  auto& v = c.velocity;
  v.kind = config::read_enum<VelocityKind>(r, t["velocity.kind"]);
  if (v.kind == VelocityKind::Uniform || v.kind == VelocityKind::Cellular) {
    v.speed = config::read_real(r, t["velocity.speed"]);
    if (!std::isfinite(v.speed)) r.fail("velocity.speed", "must be finite");
  } else if (r.has("velocity.speed")) {
    r.fail("velocity.speed", "is only used with velocity.kind = \"uniform\" or \"cellular\"");
  }
  if (v.kind == VelocityKind::File) {
    v.file = config::read_path(r, t["velocity.file"]);
    const auto ext = v.file.extension();
    if (ext != ".h5" && ext != ".hdf5" && ext != ".csv") {
      r.fail("velocity.file", "must be an HDF5 (.h5, .hdf5) or CSV (.csv) file");
    }
  } else if (r.has("velocity.file")) {
    r.fail("velocity.file", "is only used with velocity.kind = \"file\"");
  }
  if (c.numerics_2d.x_boundary == XBoundary::Walled &&
      (v.kind == VelocityKind::SimpleShear || v.kind == VelocityKind::Uniform)) {
    r.fail("numerics.x_boundary",
           fmt::format("= \"walled\" would block the flow of velocity.kind = "
                       "\"{}\" through x = 0 and x = l; use \"periodic\", or "
                       "velocity.kind = \"none\", \"cellular\" or \"file\"",
                       to_string(v.kind)));
  }
}

void read_patch(config::CaseReader& r, Case2D& c) {
  const auto& t = kTable2D;
  constexpr const char* kPatchKeys[] = {"initial.patch_x", "initial.patch_y", "initial.patch_width",
                                        "initial.patch_height", "initial.patch_c"};
  if (c.initial.kind != config::InitialKind::Patch) {
    for (auto k : kPatchKeys)
      if (r.has(k)) r.fail(k, "is only used with initial.kind = \"patch\"");
    return;
  }
  auto& p = c.patch;
  const double l = *c.flow.length, h = c.flow.height;
  p.width = config::read_real(r, t["initial.patch_width"]);
  p.height = config::read_real(r, t["initial.patch_height"]);
  p.x = config::read_real(r, t["initial.patch_x"], 0.5 * l);
  p.y = config::read_real(r, t["initial.patch_y"], 0.5 * h);
  p.c = config::read_real(r, t["initial.patch_c"]);
  if (!(p.x - 0.5 * p.width >= 0.0 && p.x + 0.5 * p.width <= l)) {
    r.fail("initial.patch_x",
           fmt::format("the patch [{}, {}] must lie inside 0 <= x <= flow.length = {}",
                       format_value(p.x - 0.5 * p.width), format_value(p.x + 0.5 * p.width),
                       format_value(l)));
  }
  if (!(p.y - 0.5 * p.height >= 0.0 && p.y + 0.5 * p.height <= h)) {
    r.fail("initial.patch_y",
           fmt::format("the patch [{}, {}] must lie inside 0 <= y <= flow.height = {}",
                       format_value(p.y - 0.5 * p.height), format_value(p.y + 0.5 * p.height),
                       format_value(h)));
  }
}

void read_solver(config::CaseReader& r, Case2D& c) {
  const auto& t = kTable2D;
  auto& s = c.solver;
  s.precondition = config::read_bool(r, t["solver.precondition"]);
  s.krylov_dim = static_cast<int>(config::read_int(r, t["solver.krylov_dim"]));
  s.eps_lin = config::read_real(r, t["solver.eps_lin"]);
  s.gram_schmidt = config::read_enum<GramSchmidt>(r, t["solver.gram_schmidt"]);
  s.max_order = static_cast<int>(config::read_int(r, t["solver.max_order"]));
  s.stability_limit_detection = config::read_bool(r, t["solver.stability_limit_detection"]);
}

}  // namespace

const config::KeyTable& keys_2d() { return kTable2D; }

Case2D read_case_2d(config::CaseReader& r, config::Case shared) {
  Case2D c;
  static_cast<config::Case&>(c) = std::move(shared);
  if (!r.has("numerics.cells_x"))
    r.fail("numerics.cells_x", "required with numerics.dimension = 2");
  if (!c.flow.length)
    r.fail("flow.length", "required with numerics.dimension = 2 (the x period, m)");
  if (c.initial.kind == config::InitialKind::Profile) {
    r.fail("initial.kind",
           "\"profile\" (a y-profile) is 1D only; in 2D use mixed, rising_top, "
           "rising_bottom, patch or lateral_half");
  }
  if (c.model.D_wall_ratio != 1.0)
    r.fail("model.D_wall_ratio", "the walls' damping of D is 1D only (keep 1 in 2D)");
  read_numerics_2d(r, c);
  read_velocity(r, c);
  read_patch(r, c);
  read_solver(r, c);
  return c;
}

void reject_2d_keys(const config::CaseReader& r, const config::Case& shared) {
  config::reject_keys(r, kTable2D, "is only used with numerics.dimension = 2");
  const auto kind = shared.initial.kind;
  if (kind == config::InitialKind::Patch || kind == config::InitialKind::LateralHalf)
    r.fail("initial.kind", "patch and lateral_half need numerics.dimension = 2");
}

Case2D load_case_2d(const std::optional<std::filesystem::path>& path,
                    std::span<const std::string> overrides) {
  auto reader = config::open_case(path, overrides);
  auto shared = config::read_case(reader);
  if (shared.numerics.dimension != 2)
    reader.fail("numerics.dimension", "must be 2 for the 2D solver");
  Case2D c = read_case_2d(reader, std::move(shared));
  reader.ignore_section("dem");
  config::finish_case(reader, c);
  return c;
}

}  // namespace segmix::numerics2d
