#pragma once
// The case: one parameter struct per component, every field with its unit and default.
// parse_case() reads and validates them from a CaseReader (TOML + --set overrides).
// Derived quantities (d_bar, rho_B, the overburden in Pa, ...) are member functions, computed
// from the stored inputs each time: nothing cached can go stale.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "segmix/config/case_reader.hpp"
#include "segmix/numerics2d/choices.hpp"
#include "segmix/physics/segregation_field.hpp"

namespace segmix::config {

enum class MixtureKind { Size, Density };
using physics::PressureMode;
enum class InitialKind {
  Mixed,
  RisingTop,
  RisingBottom,
  Profile,
  Patch,
  LateralHalf
};  // last two: 2D

std::string_view to_string(MixtureKind k);
std::string_view to_string(PressureMode m);
std::string_view to_string(InitialKind k);

/// [mixture]: a bidisperse equal-volume mixture (MODEL.md section 1).
struct MixtureParams {
  MixtureKind kind = MixtureKind::Size;  // "size" | "density" (required)
  // size mixtures
  double d_S = 0.0;  // m, small-particle diameter (required for size)
  double d_L = 0.0;  // m, large-particle diameter, > d_S (required for size)
  double rho = 0.0;  // kg/m^3, particle density (required for size)
  // density mixtures
  double d = 0.0;      // m, particle diameter (required for density)
  double rho_L = 0.0;  // kg/m^3, light-particle density (required for density)
  double rho_H = 0.0;  // kg/m^3, heavy-particle density, > rho_L (required for density)
  double phi = 0.6;    // -, solid fraction, in (0, 1); default 0.6 (MODEL.md: not in the paper)

  double d_bar() const;                             // m: (d_S + d_L)/2 or d
  double rho_bar() const;                           // kg/m^3: rho or (rho_L + rho_H)/2
  double rho_B() const { return phi * rho_bar(); }  // kg/m^3, bulk density
};

/// [flow]: the shear cell.
struct FlowParams {
  double shear_rate = 0.0;  // 1/s, imposed gdot > 0 (required)
  double gravity = 9.8;     // m/s^2, > 0; default 9.8
  double height = 0.0;      // m, bed height h > 0 (required)
  // Exactly one of the two overburden keys (required):
  std::optional<double> overburden;              // Pa, P >= 0
  std::optional<double> overburden_lithostatic;  // multiples of rho_B g h, >= 0
  std::optional<double> length;                  // m, streamwise period l (DEM, 2D)
  std::optional<double> width;                   // m, spanwise period w (DEM)
};

/// [model]: closures of the continuum model.
struct ModelParams {
  double C_D = 0.042;                          // -, D = C_D gdot d_bar^2; default 0.042
  PressureMode pressure = PressureMode::Mean;  // "mean" | "local"; default "mean"
  std::optional<double> p_crit;                // Pa; absent = no cutoff
  std::optional<double> p_crit_lithostatic;    // multiples of rho_B g h; absent = no cutoff
};

/// [numerics]: discretisation and tolerances.
struct NumericsParams {
  long cells = 200;         // -, cells over the height, >= 3; default 200
  double rtol = 1e-6;       // -, CVODE relative tolerance, in (0, 0.1); default 1e-6
  double atol = 1e-9;       // -, CVODE absolute tolerance on c, > 0; default 1e-9
  long dimension = 1;       // -, 1 (depth-wise) or 2 (x-y); default 1
  long cells_x = 0;         // -, streamwise cells for dimension 2 (>= 3 there)
  long max_steps = 100000;  // -, CVODE internal steps allowed between two outputs; default 1e5
  // dimension 2 only (errors otherwise):
  numerics2d::XBoundary x_boundary = numerics2d::XBoundary::Periodic;  // "periodic" | "walled"
  numerics2d::Limiter limiter =
      numerics2d::Limiter::VanLeer;  // "van_leer"|"koren"|"minmod"|"upwind"
};

/// [velocity] (dimension 2 only): the prescribed steady velocity (numerics2d/velocity_field.hpp).
struct VelocityParams {
  numerics2d::VelocityKind kind =
      numerics2d::VelocityKind::SimpleShear;  // default: u = (gdot y, 0)
  double speed = 0.0;  // m/s, U of "uniform" (u = U) and "cellular" (max |u|); required there
  std::filesystem::path file;  // "file": .h5 (/u, optional /v, [ny, nx]) or .csv (ny rows of nx u)
};

/// [initial]: initial condition of transient runs.
struct InitialParams {
  InitialKind kind = InitialKind::Mixed;  // "mixed"|"rising_top"|"rising_bottom"|"profile"
  double c0 = 0.5;                        // -, mean concentration of the rising species, [0, 1]
  std::filesystem::path file;             // CSV "y,c" profile for kind = "profile"
  // 2D kinds. "patch": c = patch_c in the rectangle, c0 elsewhere (cell averages, exact mass);
  // "lateral_half": c = 1 for x < c0 l, 0 beyond (mean c0).
  double patch_x = 0.0;       // m, patch centre; default l/2
  double patch_y = 0.0;       // m, patch centre; default h/2
  double patch_width = 0.0;   // m, along x, > 0, patch inside [0, l] (required for "patch")
  double patch_height = 0.0;  // m, along y, > 0, patch inside [0, h] (required for "patch")
  double patch_c = 1.0;       // -, concentration in the patch, [0, 1]; default 1
};

/// [run]: transient run control.
struct RunParams {
  double t_end = 50.0;           // s, > 0; default 50
  double output_interval = 0.5;  // s, in (0, t_end]; default 0.5
};

/// A validated case. `source` names where it came from (for messages and output attributes).
struct Case {
  std::string source;
  MixtureParams mixture;
  FlowParams flow;
  ModelParams model;
  NumericsParams numerics;
  InitialParams initial;
  RunParams run;
  VelocityParams velocity;    // dimension 2 only
  std::string resolved_toml;  // the fully resolved case, stored with every output
  std::string resolved_json;

  double rho_B() const { return mixture.rho_B(); }
  double lithostatic() const;            // Pa, rho_B g h
  double overburden() const;             // Pa, P at the top wall
  std::optional<double> p_crit() const;  // Pa, or nullopt when no cutoff
  double diffusivity() const;            // m^2/s, D = C_D gdot d_bar^2
  double segregation_prefactor() const;  // m Pa^(1/2): K of S = K / sqrt(P), by mixture kind
  /// S(y) of this case (pressure mode and cutoff included).
  physics::SegregationFieldParams segregation_field_params() const;
};

/// Read every continuum section from `reader`, validate, and finish() (unknown keys are errors).
/// The [dem] section is left to the DEM command (ignore_section). Throws InputError.
Case parse_case(CaseReader& reader);

/// The built-in default case (MODEL.md section 4: size mixture d = 2/4 mm, P = rho_B g h).
std::string_view default_case_toml();
inline constexpr std::string_view kDefaultCaseName = "<built-in default case>";

/// Load `path` (or the built-in case when empty) with overrides, parse and validate.
Case load_case(const std::optional<std::filesystem::path>& path,
               std::span<const std::string> overrides);

}  // namespace segmix::config
