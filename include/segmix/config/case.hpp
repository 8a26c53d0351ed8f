#pragma once
// The case: the shared sections every component reads ([mixture], [flow], [model], [numerics],
// [initial], [run], and the optional [calibration] of a calibrated case; the 1D continuum solver
// reads nothing else), one parameter struct each.
// The member initialisers are the defaults; the key table (shared_keys(), key_table.hpp) takes
// them from there and adds unit, constraint and help, so docs/cases.md and the resolved case
// are generated, never written by hand. The 2D solver (numerics2d/case_2d.hpp) and the DEM
// (dem/params.hpp) declare their own keys and extend this case.
// Derived quantities (d_bar, rho_B, the overburden in Pa, ...) are member functions, computed
// from the stored inputs each time: nothing cached can go stale.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "segmix/config/case_reader.hpp"
#include "segmix/config/key_table.hpp"
#include "segmix/physics/closures.hpp"
#include "segmix/physics/segregation_field.hpp"

namespace segmix::config {

enum class MixtureKind { Size, Density };
using physics::CutoffShape;
using physics::PressureMode;
// Every component validates the kinds it can start from: "profile" is 1D only, "patch" and
// "lateral_half" are 2D only (numerics2d/case_2d.hpp), the DEM takes the first three.
enum class InitialKind { Mixed, RisingTop, RisingBottom, Profile, Patch, LateralHalf };
inline constexpr std::string_view kMixtureKindNames[] = {"size", "density"};
inline constexpr std::string_view kPressureModeNames[] = {"mean", "local"};
inline constexpr std::string_view kCutoffShapeNames[] = {"step", "smooth", "knee"};
inline constexpr std::string_view kInitialKindNames[] = {"mixed",   "rising_top", "rising_bottom",
                                                         "profile", "patch",      "lateral_half"};

std::string_view to_string(MixtureKind k);
std::string_view to_string(PressureMode m);
std::string_view to_string(CutoffShape s);
std::string_view to_string(InitialKind k);

/// The solid fractions a case accepts, [0.4, 0.74]. Above: the densest packing of equal spheres
/// is pi/sqrt(18) = 0.7405 (Kepler's conjecture), 0.74 keeps the message short. Below: random
/// loose packing of spheres is about 0.55 and a sheared bed dilates below it (segmix's DEM
/// measures 0.55 on the standard cell at I = 0.16 and 0.49 in a small wall-bounded cell), but
/// a bed below 0.4 is no longer a dense granular flow, for which the closures were made; at
/// phi -> 0 the bed weighs nothing and S ~ P^(-1/2) diverges (phi = 1e-320 segregated the bed
/// beyond double precision).
inline constexpr double kLoosestShearedBed = 0.4;
inline constexpr double kDensestPacking = 0.74;

/// Largest absolute tolerance on c accepted: c is a volume fraction in [0, 1], and at
/// atol = 1e-3 the default case's yR(t_end) is still within 1e-3 of its converged value
/// (atol = 1 gave 0.217 for 0.367; tests/cli CliToleranceGuard).
inline constexpr double kMaxAbsoluteTolerance = 1e-3;

/// [mixture]: a bidisperse equal-volume mixture (docs/model.md section 1).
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
  double phi = 0.6;    // -, solid fraction, in [0.4, 0.74]; default 0.6 (docs/model.md section 1:
                       //    not in the paper)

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
  double S_size_prefactor = physics::kSizeSegregationPrefactor;        // -, A_s; default 0.26
  double S_density_prefactor = physics::kDensitySegregationPrefactor;  // -, A_d; default 0.081
  double C_D = physics::kDefaultDiffusionPrefactor;  // -, D = C_D gdot d_bar^2; default 0.042
  PressureMode pressure = PressureMode::Mean;        // "mean" | "local"; default "mean"
  std::optional<double> p_crit;                      // Pa; absent = no cutoff
  std::optional<double> p_crit_lithostatic;          // multiples of rho_B g h; absent = no cutoff
  CutoffShape cutoff = CutoffShape::Step;            // "step" | "smooth" | "knee"; default "step"
  std::optional<double> I_c;  // -, S = K P^(-1/2) / (1 + I/I_c); absent = the manuscript's S(P)
  // S = K P^(-1/2) (P / (rho_bar g d_bar))^(1/2 - n) (gdot sqrt(d_bar / g))^(-alpha)
  // (docs/model.md section 7.2); the defaults are the manuscript's S(P)
  double S_pressure_exponent = 0.5;  // -, n, 0 <= n < 2; default 0.5
  double S_shear_exponent = 0.0;     // -, alpha; default 0
  // the shear exponent growing with the shear rate (docs/model.md section 7.2): the factor
  // gdot*^(-alpha) exp(-beta gdot*), gdot* = gdot sqrt(d_bar / g), whose local exponent
  // -d ln S / d ln gdot is alpha + beta gdot*; 0 = the pure power law
  double S_shear_exponent_growth = 0.0;  // -, beta; default 0
  // the pressure exponent growing with the shear rate (docs/model.md section 7.2):
  // n(gdot) = n + c ln(gdot sqrt(d_bar / g)); 0 = one n for every shear rate
  double S_pressure_exponent_slope = 0.0;  // -, c; default 0
  // the walls' damping of D (docs/model.md section 7.3): D(y) = D f(y), f = 1 - (1 - r)
  // [exp(-y/l) + exp(-(h - y)/l)]; the defaults are the manuscript's uniform D
  double D_wall_ratio = 1.0;   // -, r = D at a wall / D in the bulk, in (0, 10]; default 1
  double D_wall_length = 0.0;  // m, l; 0 = d_bar; default 0
};

/// [numerics]: discretisation and tolerances.
struct NumericsParams {
  long cells = 200;         // -, cells over the height, >= 3; default 200
  double rtol = 1e-6;       // -, CVODE relative tolerance, in (0, 0.1); default 1e-6
  double atol = 1e-9;       // -, CVODE absolute tolerance on c, in (0, 1e-3]; default 1e-9
  long dimension = 1;       // -, 1 (depth-wise) or 2 (x-y); default 1
  long max_steps = 100000;  // -, CVODE internal steps allowed between two outputs; default 1e5
};

/// [initial]: initial condition of transient runs.
struct InitialParams {
  InitialKind kind = InitialKind::Mixed;  // "mixed"|"rising_top"|"rising_bottom"|"profile"
  double c0 = 0.5;                        // -, mean concentration of the rising species, [0, 1]
  std::filesystem::path file;             // CSV "y,c" profile for kind = "profile" (1D)
};

/// [run]: transient run control.
struct RunParams {
  double t_end = 50.0;           // s, > 0; default 50
  double output_interval = 0.5;  // s, in (0, t_end]; default 0.5
};

/// [calibration]: where a calibrated case's [model] was fitted, written by `segmix calibrate -o`
/// from the DEM runs it fitted; the continuum commands note a case outside these ranges
/// (config/calibration_envelope.hpp). Every key is optional; a range has both ends or neither.
struct CalibrationRange {
  double min = 0.0;  // the smallest of the runs' values, <= max
  double max = 0.0;  // the largest
};
struct CalibrationParams {
  std::optional<long> runs;                                // -, DEM runs (conditions) fitted, >= 1
  std::optional<CalibrationRange> shear_rate;              // 1/s, the runs' flow.shear_rate
  std::optional<CalibrationRange> overburden_lithostatic;  // multiples of rho_B g h
  std::optional<CalibrationRange> height;                  // m, the runs' flow.height
  std::optional<double> held_out_yR_f_error;  // -, mean |relative error| of yR_f, held out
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
  std::optional<CalibrationParams> calibration;  // absent: the case has no [calibration] keys
  std::string resolved_toml;  // the fully resolved case (every component's keys, defaults
  std::string resolved_json;  // included), stored with every output; set by finish_case()

  double rho_B() const { return mixture.rho_B(); }
  double lithostatic() const;                 // Pa, rho_B g h
  double overburden() const;                  // Pa, P at the top wall
  double overburden_lithostatic() const;      // -, P / (rho_B g h), as given or converted
  std::optional<double> p_crit() const;       // Pa, or nullopt when no cutoff
  double diffusivity() const;                 // m^2/s, D = C_D gdot d_bar^2 (the bulk's)
  physics::WallDamping wall_damping() const;  // D(y) / D of the bed (model.D_wall_*)
  double segregation_prefactor() const;       // m Pa^(1/2): K of S = K / sqrt(P), by mixture kind
  /// S(y) of this case (pressure mode and cutoff included).
  physics::SegregationFieldParams segregation_field_params() const;
  /// -, the power law's pressure exponent at this case's shear rate: n + c ln(gdot sqrt(d_bar/g))
  /// (docs/model.md section 7.2); the manuscript's 1/2 at the defaults.
  double pressure_exponent() const;
  /// -, gdot sqrt(d_bar / g): the shear rate in units of a grain falling its own diameter, as
  /// the power law's shear terms take it.
  double reduced_shear_rate() const;
};

/// The table of the shared keys (docs/cases.md lists it first).
const KeyTable& shared_keys();

/// Read and validate the shared sections; does not finish(), so that a component can read its
/// own keys from the same reader next. Throws InputError.
Case read_case(CaseReader& reader);

/// Reject unread keys (finish()) and store the resolved case in `c` (resolved_toml / _json).
void finish_case(const CaseReader& reader, Case& c);

/// The 1D continuum case: read_case, the [dem] section left aside (ignore_section: a DEM case
/// file runs in the continuum too), finish_case. Throws InputError.
Case parse_case(CaseReader& reader);

/// The built-in default case: the size mixture d = 2/4 mm at P = rho_B g h; only the required
/// keys, every other key takes its table default.
std::string_view default_case_toml();
inline constexpr std::string_view kDefaultCaseName = "<built-in default case>";

/// A reader over `path` (or the built-in case when empty) with the overrides applied.
CaseReader open_case(const std::optional<std::filesystem::path>& path,
                     std::span<const std::string> overrides);

/// Load `path` (or the built-in case when empty) with overrides, parse_case and validate.
Case load_case(const std::optional<std::filesystem::path>& path,
               std::span<const std::string> overrides);

}  // namespace segmix::config
