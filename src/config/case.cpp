#include "segmix/config/case.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>

#include "segmix/physics/closures.hpp"

namespace segmix::config {

std::string_view to_string(MixtureKind k) { return kMixtureKindNames[static_cast<int>(k)]; }
std::string_view to_string(PressureMode m) { return kPressureModeNames[static_cast<int>(m)]; }
std::string_view to_string(CutoffShape s) { return kCutoffShapeNames[static_cast<int>(s)]; }
std::string_view to_string(InitialKind k) { return kInitialKindNames[static_cast<int>(k)]; }

double MixtureParams::d_bar() const { return kind == MixtureKind::Size ? 0.5 * (d_S + d_L) : d; }
double MixtureParams::rho_bar() const {
  return kind == MixtureKind::Size ? rho : 0.5 * (rho_L + rho_H);
}

double Case::lithostatic() const {
  return physics::lithostatic_pressure(rho_B(), flow.gravity, flow.height);
}
double Case::overburden() const {
  return flow.overburden ? *flow.overburden : *flow.overburden_lithostatic * lithostatic();
}
double Case::overburden_lithostatic() const {
  // (the multiple as given when it is, so a calibrated range holds it exactly)
  return flow.overburden_lithostatic ? *flow.overburden_lithostatic
                                     : *flow.overburden / lithostatic();
}
std::optional<double> Case::p_crit() const {
  if (model.p_crit) return model.p_crit;
  if (model.p_crit_lithostatic) return *model.p_crit_lithostatic * lithostatic();
  return std::nullopt;
}
double Case::diffusivity() const {
  return physics::diffusion_coefficient(model.C_D, flow.shear_rate, mixture.d_bar());
}

physics::WallDamping Case::wall_damping() const {
  return {model.D_wall_ratio, model.D_wall_length > 0.0 ? model.D_wall_length : mixture.d_bar(),
          flow.height};
}

double Case::segregation_prefactor() const {
  const auto& m = mixture;
  return m.kind == MixtureKind::Size
             ? physics::size_segregation_prefactor(model.S_size_prefactor, m.d_S, m.d_L,
                                                   m.rho_bar(), flow.gravity)
             : physics::density_segregation_prefactor(model.S_density_prefactor, m.d, m.rho_L,
                                                      m.rho_H, flow.gravity);
}

physics::SegregationFieldParams Case::segregation_field_params() const {
  physics::SegregationFieldParams p{
      segregation_prefactor(), overburden(), rho_B(),     flow.gravity, flow.height,
      model.pressure,          p_crit(),     model.cutoff};
  if (model.I_c)
    p.inertial_scale = physics::inertial_weakening_scale(flow.shear_rate, mixture.d_bar(),
                                                         mixture.rho_bar(), *model.I_c);
  // The power law (docs/model.md section 7.2): S = K' P^(-n) with
  // K' = K (rho_bar g d_bar)^(n - 1/2) (gdot sqrt(d_bar/g))^(-alpha); at the defaults K' = K.
  if (model.S_shear_exponent != 0.0) p.K *= std::pow(reduced_shear_rate(), -model.S_shear_exponent);
  // and exp(-beta gdot*): the exponent alpha + beta gdot* growing with the shear rate
  if (model.S_shear_exponent_growth != 0.0)
    p.K *= std::exp(-model.S_shear_exponent_growth * reduced_shear_rate());
  const double n = pressure_exponent();
  if (p.P_crit && model.cutoff == CutoffShape::Knee) {
    // the knee's exponent applies above P_crit, whose scale replaces rho_bar g d_bar's
    p.knee_exponent = n;
  } else if (n != 0.5) {
    p.K *= std::pow(mixture.rho_bar() * flow.gravity * mixture.d_bar(), n - 0.5);
    p.pressure_exponent = n;
  }
  return p;
}

double Case::pressure_exponent() const {
  // (the defaults give n exactly: no logarithm is added)
  if (model.S_pressure_exponent_slope == 0.0) return model.S_pressure_exponent;
  return model.S_pressure_exponent +
         model.S_pressure_exponent_slope * std::log(reduced_shear_rate());
}

double Case::reduced_shear_rate() const {
  return flow.shear_rate * std::sqrt(mixture.d_bar() / flow.gravity);
}

namespace {

// The shared table. Defaults come from the parameter structs' initialisers (case.hpp).
const MixtureParams kMixture{};
const FlowParams kFlow{};
const ModelParams kModel{};
const NumericsParams kNumerics{};
const InitialParams kInitial{};
const RunParams kRun{};

using enum KeyType;
using enum Presence;

const KeySpec kSharedKeys[] = {
    {.name = "mixture.kind",
     .type = Choice,
     .presence = Required,
     .choices = kMixtureKindNames,
     .help = "bidisperse in size (two diameters, one density) or in density (one diameter)"},
    {.name = "mixture.d_S",
     .unit = "m",
     .presence = Required,
     .bounds = kPositive,
     .when = "size mixtures",
     .help = "small-particle diameter"},
    {.name = "mixture.d_L",
     .unit = "m",
     .presence = Required,
     .bounds = kPositive,
     .rule = "> `mixture.d_S`",
     .when = "size mixtures",
     .help = "large-particle diameter"},
    {.name = "mixture.rho",
     .unit = "kg/m^3",
     .presence = Required,
     .bounds = kPositive,
     .when = "size mixtures",
     .help = "particle density"},
    {.name = "mixture.d",
     .unit = "m",
     .presence = Required,
     .bounds = kPositive,
     .when = "density mixtures",
     .help = "particle diameter"},
    {.name = "mixture.rho_L",
     .unit = "kg/m^3",
     .presence = Required,
     .bounds = kPositive,
     .when = "density mixtures",
     .help = "light-particle density"},
    {.name = "mixture.rho_H",
     .unit = "kg/m^3",
     .presence = Required,
     .bounds = kPositive,
     .rule = "> `mixture.rho_L`",
     .when = "density mixtures",
     .help = "heavy-particle density"},
    {.name = "mixture.phi",
     .real_default = kMixture.phi,
     .bounds = interval(kLoosestShearedBed, true, kDensestPacking, true),
     .bounds_note = "(a bed of spheres: below 0.4 it is no longer a dense granular flow, "
                    "above 0.74 it is denser than the densest packing, pi/sqrt(18) = 0.7405)",
     .help = "solid fraction; bulk density `rho_B = phi rho_bar`"},
    {.name = "flow.shear_rate",
     .unit = "1/s",
     .presence = Required,
     .bounds = kPositive,
     .help = "imposed shear rate `gdot`"},
    {.name = "flow.gravity",
     .unit = "m/s^2",
     .real_default = kFlow.gravity,
     .bounds = kPositive,
     .help = "gravitational acceleration `g`"},
    {.name = "flow.height",
     .unit = "m",
     .presence = Required,
     .bounds = kPositive,
     .help = "bed height `h`"},
    {.name = "flow.overburden",
     .unit = "Pa",
     .presence = Optional,
     .bounds = kNonNegative,
     .rule = "exactly one of `flow.overburden`, `flow.overburden_lithostatic`",
     .default_note = "one of the two",
     .help = "overburden `P` at the top wall"},
    {.name = "flow.overburden_lithostatic",
     .unit = "rho_B g h",
     .presence = Optional,
     .bounds = kNonNegative,
     .rule = "exactly one of the two",
     .default_note = "one of the two",
     .help = "the overburden in multiples of `rho_B g h`"},
    {.name = "flow.length",
     .unit = "m",
     .presence = Optional,
     .bounds = kPositive,
     .help = "streamwise period `l` (2D: required; DEM: default 0.035)"},
    {.name = "flow.width",
     .unit = "m",
     .presence = Optional,
     .bounds = kPositive,
     .help = "spanwise period `w` (DEM: default 0.035)"},
    {.name = "model.S_size_prefactor",
     .real_default = kModel.S_size_prefactor,
     .bounds = kPositive,
     .when = "size mixtures",
     .help =
         "`A_s` of `S_size = A_s d_S ln(d_L/d_S) sqrt(rho_bar g d_bar / P)` (manuscript eq. 5)"},
    {.name = "model.S_density_prefactor",
     .real_default = kModel.S_density_prefactor,
     .bounds = kPositive,
     .when = "density mixtures",
     .help = "`A_d` of `S_density = A_d d_bar ln(rho_H/rho_L) sqrt(rho_bar g d_bar / P)` "
             "(manuscript eq. 6)"},
    {.name = "model.C_D",
     .real_default = kModel.C_D,
     .bounds = kPositive,
     .help = "diffusion prefactor, `D = C_D gdot d_bar^2`"},
    {.name = "model.pressure",
     .type = Choice,
     .text_default = kPressureModeNames[static_cast<int>(kModel.pressure)],
     .choices = kPressureModeNames,
     .help = "pressure in S: at the mean `P_bar` or local `P(y)`"},
    {.name = "model.p_crit",
     .unit = "Pa",
     .presence = Optional,
     .bounds = kPositive,
     .rule = "at most one of `model.p_crit`, `model.p_crit_lithostatic`",
     .default_note = "absent (no cutoff)",
     .help = "`S = 0` where the pressure used exceeds it"},
    {.name = "model.p_crit_lithostatic",
     .unit = "rho_B g h",
     .presence = Optional,
     .bounds = kPositive,
     .default_note = "absent (no cutoff)",
     .help = "the same in multiples of `rho_B g h` (manuscript: 20)"},
    {.name = "model.cutoff",
     .type = Choice,
     .text_default = kCutoffShapeNames[static_cast<int>(kModel.cutoff)],
     .choices = kCutoffShapeNames,
     .when = "with a critical pressure",
     .help = "`step`: `S = 0` above `P_crit`; `smooth`: `S` times `exp(-P/P_crit)` (fittable); "
             "`knee`: `S` times `(1 + (P/P_crit)^4)^(-(m - 1/2)/4)`, `m` = "
             "`model.S_pressure_exponent`, mean pressure only (docs/model.md section 7.4)"},
    {.name = "model.I_c",
     .presence = Optional,
     .bounds = kPositive,
     .rule = "not with `model.cutoff = \"smooth\"`",
     .default_note = "absent (the manuscript's `S(P)`)",
     .help =
         "inertial weakening `S = K P^(-1/2) / (1 + I/I_c)`, `I = gdot d_bar / sqrt(P/rho_bar)` "
         "at the pressure used (docs/model.md section 7)"},
    {.name = "model.S_pressure_exponent",
     .real_default = kModel.S_pressure_exponent,
     .bounds = interval(0.0, true, 2.0, false),
     .rule = "other than 0.5: not with `model.cutoff = \"smooth\"` or `model.I_c`; 1 or more: "
             "not in local mode without overburden; with `model.cutoff = \"knee\"`: the "
             "exponent above `P_crit`",
     .help = "`n` of the power law `S = K P^(-1/2) (P / (rho_bar g d_bar))^(1/2 - n) (gdot "
             "sqrt(d_bar/g))^(-alpha)` (docs/model.md section 7.2); 0.5: the manuscript's"},
    {.name = "model.S_shear_exponent",
     .real_default = kModel.S_shear_exponent,
     .bounds = interval(-2.0, true, 2.0, true),
     .help = "`alpha` of the same power law: `S` falls as `gdot^(-alpha)`; 0: the manuscript's"},
    {.name = "model.S_shear_exponent_growth",
     .real_default = kModel.S_shear_exponent_growth,
     .bounds = interval(-20.0, true, 20.0, true),
     .help = "`beta`: the power law's shear-rate factor becomes `gdot*^(-alpha) exp(-beta gdot*)`, "
             "`gdot* = gdot sqrt(d_bar/g)`, an exponent `alpha + beta gdot*` growing with the "
             "shear rate (docs/model.md section 7.2); 0: one `alpha` for every shear rate"},
    {.name = "model.S_pressure_exponent_slope",
     .real_default = kModel.S_pressure_exponent_slope,
     .bounds = interval(-2.0, true, 2.0, true),
     .rule = "other than 0: not with `model.cutoff = \"smooth\"` or `model.I_c`; the exponent it "
             "gives must lie in [0, 2)",
     .help = "`c`: the power law's pressure exponent at the case's shear rate is `n + c ln(gdot "
             "sqrt(d_bar/g))` (docs/model.md section 7.2); 0: one `n` for every shear rate"},
    {.name = "model.D_wall_ratio",
     .real_default = kModel.D_wall_ratio,
     .bounds = interval(0.0, false, 10.0, true),
     .rule = "other than 1: 1D only",
     .help = "`r` of the walls' damping of the diffusivity, `D(y) = D [1 - (1 - r) (exp(-y/l) + "
             "exp(-(h-y)/l))]` (docs/model.md section 7.3); 1: the manuscript's uniform `D`"},
    {.name = "model.D_wall_length",
     .unit = "m",
     .real_default = kModel.D_wall_length,
     .bounds = kNonNegative,
     .bounds_note = "(0 = d_bar)",
     .help = "`l`, the decay length of the same damping"},
    {.name = "numerics.cells",
     .type = Integer,
     .int_default = kNumerics.cells,
     .bounds = at_least(3),
     .help = "cells over the height"},
    {.name = "numerics.rtol",
     .real_default = kNumerics.rtol,
     .bounds = interval(0.0, false, 0.1, false),
     .help = "CVODE relative tolerance"},
    {.name = "numerics.atol",
     .real_default = kNumerics.atol,
     .bounds = interval(0.0, false, kMaxAbsoluteTolerance, true),
     .bounds_note = "(c is a volume fraction in [0, 1])",
     .help = "CVODE absolute tolerance on c"},
    {.name = "numerics.max_steps",
     .type = Integer,
     .int_default = kNumerics.max_steps,
     .bounds = at_least(1),
     .help = "CVODE internal steps allowed between two outputs"},
    {.name = "numerics.dimension",
     .type = Integer,
     .int_default = kNumerics.dimension,
     .rule = "1 or 2",
     .help = "1: depth-wise; 2: x-y on PETSc (the 2D keys below)"},
    {.name = "initial.kind",
     .type = Choice,
     .text_default = kInitialKindNames[static_cast<int>(kInitial.kind)],
     .choices = kInitialKindNames,
     .rule = "`profile` 1D only; `patch`, `lateral_half` 2D only",
     .help = "initial condition of `segmix run` (and the DEM's fill)"},
    {.name = "initial.c0",
     .real_default = kInitial.c0,
     .bounds = interval(0.0, true, 1.0, true),
     .rule = "0, 1, or between `numerics.atol` and 1 - `numerics.atol`",
     .help = "mean concentration of the rising species"},
    {.name = "initial.file",
     .type = Path,
     .presence = Required,
     .when = "`initial.kind = \"profile\"` only",
     .help = "CSV `y,c` (header optional), relative to the case file"},
    {.name = "run.t_end",
     .unit = "s",
     .real_default = kRun.t_end,
     .bounds = kPositive,
     .help = "end time of the run"},
    {.name = "run.output_interval",
     .unit = "s",
     .real_default = kRun.output_interval,
     .bounds = kPositive,
     .rule = "<= `run.t_end`",
     .help = "interval between outputs"},
    {.name = "calibration.runs",
     .type = Integer,
     .presence = Optional,
     .bounds = at_least(1),
     .default_note = "absent",
     .help = "DEM runs (conditions; pooled seeds count once) the calibrated `[model]` was fitted "
             "to (`segmix calibrate -o` writes the section)"},
    {.name = "calibration.shear_rate_min",
     .unit = "1/s",
     .presence = Optional,
     .bounds = kPositive,
     .rule = "<= `calibration.shear_rate_max`; both or neither",
     .default_note = "absent",
     .help = "the smallest `flow.shear_rate` of those runs; `steady`, `run` and `sweep` note a "
             "case outside the range"},
    {.name = "calibration.shear_rate_max",
     .unit = "1/s",
     .presence = Optional,
     .bounds = kPositive,
     .default_note = "absent",
     .help = "the largest"},
    {.name = "calibration.overburden_lithostatic_min",
     .unit = "rho_B g h",
     .presence = Optional,
     .bounds = kNonNegative,
     .rule = "<= `calibration.overburden_lithostatic_max`; both or neither",
     .default_note = "absent",
     .help = "the smallest overburden of those runs, in multiples of each run's `rho_B g h`"},
    {.name = "calibration.overburden_lithostatic_max",
     .unit = "rho_B g h",
     .presence = Optional,
     .bounds = kNonNegative,
     .default_note = "absent",
     .help = "the largest"},
    {.name = "calibration.height_min",
     .unit = "m",
     .presence = Optional,
     .bounds = kPositive,
     .rule = "<= `calibration.height_max`; both or neither",
     .default_note = "absent",
     .help = "the smallest `flow.height` of those runs"},
    {.name = "calibration.height_max",
     .unit = "m",
     .presence = Optional,
     .bounds = kPositive,
     .default_note = "absent",
     .help = "the largest"},
    {.name = "calibration.held_out_yR_f_error",
     .presence = Optional,
     .bounds = kNonNegative,
     .default_note = "absent",
     .help = "mean abs(relative error) of `yR_f` of the runs held out of the fit "
             "(`segmix calibrate --holdout`, `--holdout-runs`)"},
};

const KeyTable kShared{
    "shared", "Shared keys",
    "Read by every component (`segmix steady`, `run`, `sweep` in 1D and 2D, `segmix dem`); the "
    "1D continuum solver reads nothing else. `[calibration]` is what `segmix calibrate -o` "
    "records of its DEM runs; `segmix dem` and `compare` accept it and do not use it.",
    kSharedKeys};

MixtureParams parse_mixture(CaseReader& r) {
  const auto& t = kShared;
  MixtureParams m;
  m.kind = read_enum<MixtureKind>(r, t["mixture.kind"]);
  if (m.kind == MixtureKind::Size) {
    m.d_S = read_real(r, t["mixture.d_S"]);
    m.d_L = read_real(r, t["mixture.d_L"]);
    m.rho = read_real(r, t["mixture.rho"]);
    if (!(m.d_L > m.d_S)) {
      r.fail("mixture.d_L", fmt::format("= {} must exceed mixture.d_S = {}", format_value(m.d_L),
                                        format_value(m.d_S)));
    }
    for (auto k : {"mixture.d", "mixture.rho_L", "mixture.rho_H"}) {
      if (r.has(k)) r.fail(k, "belongs to density mixtures, but mixture.kind = \"size\"");
    }
  } else {
    m.d = read_real(r, t["mixture.d"]);
    m.rho_L = read_real(r, t["mixture.rho_L"]);
    m.rho_H = read_real(r, t["mixture.rho_H"]);
    if (!(m.rho_H > m.rho_L)) {
      r.fail("mixture.rho_H", fmt::format("= {} must exceed mixture.rho_L = {}",
                                          format_value(m.rho_H), format_value(m.rho_L)));
    }
    for (auto k : {"mixture.d_S", "mixture.d_L", "mixture.rho"}) {
      if (r.has(k)) r.fail(k, "belongs to size mixtures, but mixture.kind = \"density\"");
    }
  }
  m.phi = read_real(r, t["mixture.phi"]);
  return m;
}

FlowParams parse_flow(CaseReader& r) {
  const auto& t = kShared;
  FlowParams f;
  f.shear_rate = read_real(r, t["flow.shear_rate"]);
  f.gravity = read_real(r, t["flow.gravity"]);
  f.height = read_real(r, t["flow.height"]);
  f.overburden = r.optional_double("flow.overburden");
  f.overburden_lithostatic = r.optional_double("flow.overburden_lithostatic");
  if (f.overburden && f.overburden_lithostatic) {
    r.fail("flow.overburden",
           "give exactly one of flow.overburden (Pa) and "
           "flow.overburden_lithostatic (multiples of rho_B g h), not both");
  }
  if (!f.overburden && !f.overburden_lithostatic) {
    r.fail("flow.overburden",
           "required: give flow.overburden (Pa) or "
           "flow.overburden_lithostatic (multiples of rho_B g h)");
  }
  if (f.overburden) check_bounds(r, t["flow.overburden"], *f.overburden);
  if (f.overburden_lithostatic)
    check_bounds(r, t["flow.overburden_lithostatic"], *f.overburden_lithostatic);
  f.length = read_optional_real(r, t["flow.length"]);
  f.width = read_optional_real(r, t["flow.width"]);
  return f;
}

ModelParams parse_model(CaseReader& r, MixtureKind kind) {
  const auto& t = kShared;
  ModelParams m;
  // Only the mixture's own prefactor is read (and recorded in the resolved case); the other
  // kind's is an error, as for the [mixture] keys: it would silently do nothing.
  if (kind == MixtureKind::Size) {
    m.S_size_prefactor = read_real(r, t["model.S_size_prefactor"]);
    if (r.has("model.S_density_prefactor"))
      r.fail("model.S_density_prefactor",
             "belongs to density mixtures, but mixture.kind = \"size\"");
  } else {
    m.S_density_prefactor = read_real(r, t["model.S_density_prefactor"]);
    if (r.has("model.S_size_prefactor"))
      r.fail("model.S_size_prefactor", "belongs to size mixtures, but mixture.kind = \"density\"");
  }
  m.C_D = read_real(r, t["model.C_D"]);
  m.pressure = read_enum<PressureMode>(r, t["model.pressure"]);
  m.p_crit = r.optional_double("model.p_crit");
  m.p_crit_lithostatic = r.optional_double("model.p_crit_lithostatic");
  if (m.p_crit && m.p_crit_lithostatic) {
    r.fail("model.p_crit", "give at most one of model.p_crit (Pa) and model.p_crit_lithostatic");
  }
  if (m.p_crit) check_bounds(r, t["model.p_crit"], *m.p_crit);
  if (m.p_crit_lithostatic) check_bounds(r, t["model.p_crit_lithostatic"], *m.p_crit_lithostatic);
  // The shape is read (and recorded in the resolved case) only with a cutoff to shape.
  if (m.p_crit || m.p_crit_lithostatic)
    m.cutoff = read_enum<CutoffShape>(r, t["model.cutoff"]);
  else if (r.has("model.cutoff"))
    r.fail("model.cutoff", "needs a critical pressure: model.p_crit or model.p_crit_lithostatic");
  m.I_c = r.optional_double("model.I_c");
  const bool smooth = (m.p_crit || m.p_crit_lithostatic) && m.cutoff == CutoffShape::Smooth;
  const bool knee = (m.p_crit || m.p_crit_lithostatic) && m.cutoff == CutoffShape::Knee;
  if (m.I_c) {
    check_bounds(r, t["model.I_c"], *m.I_c);
    if (smooth || knee)
      r.fail("model.I_c", std::string("cannot be combined with model.cutoff = \"") +
                              (smooth ? "smooth" : "knee") +
                              "\" (the product has no closed-form integral over a cell); use "
                              "the step cutoff or leave the cutoff out");
  }
  if (knee && m.pressure == PressureMode::Local)
    r.fail("model.cutoff",
           "= \"knee\" is for the mean pressure (no closed-form integral over a cell with the "
           "local one); set model.pressure = \"mean\" or use another cutoff");
  m.S_pressure_exponent = read_real(r, t["model.S_pressure_exponent"]);
  m.S_shear_exponent = read_real(r, t["model.S_shear_exponent"]);
  m.S_shear_exponent_growth = read_real(r, t["model.S_shear_exponent_growth"]);
  m.S_pressure_exponent_slope = read_real(r, t["model.S_pressure_exponent_slope"]);
  m.D_wall_ratio = read_real(r, t["model.D_wall_ratio"]);
  m.D_wall_length = read_real(r, t["model.D_wall_length"]);
  // A power-law key off its default has no closed-form cell integral with either of these.
  auto refuse_beside_smooth_or_I_c = [&](const char* key, double value, const char* keep) {
    if (smooth || m.I_c)
      r.fail(key, std::string("= ") + format_value(value) + " cannot be combined with " +
                      (smooth ? "model.cutoff = \"smooth\"" : "model.I_c") +
                      " (no closed-form integral over a cell); keep " + keep +
                      " or leave the other out");
  };
  // (with the knee, the exponent is the knee's own, above P_crit)
  if (m.S_pressure_exponent != 0.5)
    refuse_beside_smooth_or_I_c("model.S_pressure_exponent", m.S_pressure_exponent, "0.5");
  if (m.S_pressure_exponent_slope != 0.0)
    refuse_beside_smooth_or_I_c("model.S_pressure_exponent_slope", m.S_pressure_exponent_slope,
                                "0");
  return m;
}

NumericsParams parse_numerics(CaseReader& r) {
  const auto& t = kShared;
  NumericsParams n;
  n.cells = read_int(r, t["numerics.cells"]);
  n.rtol = read_real(r, t["numerics.rtol"]);
  n.atol = read_real(r, t["numerics.atol"]);
  n.max_steps = read_int(r, t["numerics.max_steps"]);
  n.dimension = read_int(r, t["numerics.dimension"]);
  if (n.dimension != 1 && n.dimension != 2) {
    r.fail("numerics.dimension", fmt::format("must be 1 or 2, got {}", n.dimension));
  }
  return n;
}

InitialParams parse_initial(CaseReader& r) {
  const auto& t = kShared;
  InitialParams i;
  i.kind = read_enum<InitialKind>(r, t["initial.kind"]);
  i.c0 = read_real(r, t["initial.c0"]);
  if (i.kind == InitialKind::Profile) {
    i.file = read_path(r, t["initial.file"]);
  } else if (r.has("initial.file")) {
    r.fail("initial.file", "is only used with initial.kind = \"profile\"");
  }
  return i;
}

RunParams parse_run(CaseReader& r) {
  const auto& t = kShared;
  RunParams p;
  p.t_end = read_real(r, t["run.t_end"]);
  p.output_interval = read_real(r, t["run.output_interval"]);
  if (p.output_interval > p.t_end) {
    r.fail("run.output_interval",
           fmt::format("= {} exceeds run.t_end = {}", format_value(p.output_interval),
                       format_value(p.t_end)));
  }
  return p;
}

// One range of [calibration]: both ends or neither, min <= max.
std::optional<CalibrationRange> parse_calibration_range(CaseReader& r, std::string_view quantity) {
  const auto& t = kShared;
  const std::string min_key = fmt::format("calibration.{}_min", quantity);
  const std::string max_key = fmt::format("calibration.{}_max", quantity);
  const auto lo = read_optional_real(r, t[min_key]);
  const auto hi = read_optional_real(r, t[max_key]);
  if (!lo && !hi) return std::nullopt;
  if (!lo || !hi)
    r.fail(lo ? min_key : max_key,
           fmt::format("is given without {}: a range needs both ends", lo ? max_key : min_key));
  if (*lo > *hi)
    r.fail(min_key,
           fmt::format("= {} exceeds {} = {}", format_value(*lo), max_key, format_value(*hi)));
  return CalibrationRange{*lo, *hi};
}

// The section is there when any of its keys is (an empty [calibration] says nothing).
std::optional<CalibrationParams> parse_calibration(CaseReader& r) {
  const auto& t = kShared;
  CalibrationParams p;
  p.runs = read_optional_int(r, t["calibration.runs"]);
  p.shear_rate = parse_calibration_range(r, "shear_rate");
  p.overburden_lithostatic = parse_calibration_range(r, "overburden_lithostatic");
  p.height = parse_calibration_range(r, "height");
  p.held_out_yR_f_error = read_optional_real(r, t["calibration.held_out_yR_f_error"]);
  if (!p.runs && !p.shear_rate && !p.overburden_lithostatic && !p.height && !p.held_out_yR_f_error)
    return std::nullopt;
  return p;
}

}  // namespace

const KeyTable& shared_keys() { return kShared; }

Case read_case(CaseReader& reader) {
  Case c;
  c.source = reader.source();
  c.mixture = parse_mixture(reader);
  c.flow = parse_flow(reader);
  c.model = parse_model(reader, c.mixture.kind);
  // With a slope the exponent depends on the shear rate: the checks are on the case's own.
  const bool sloped = c.model.S_pressure_exponent_slope != 0.0;
  const char* exponent_key =
      sloped ? "model.S_pressure_exponent_slope" : "model.S_pressure_exponent";
  const double n = c.pressure_exponent();
  if (sloped && !(n >= 0.0 && n < 2.0))
    reader.fail(exponent_key,
                fmt::format("gives the pressure exponent n + c ln(gdot sqrt(d_bar/g)) = {} at "
                            "flow.shear_rate = {}, outside [0, 2)",
                            format_value(n), format_value(c.flow.shear_rate)));
  if (n >= 1.0 && c.model.pressure == PressureMode::Local && !(c.overburden() > 0.0))
    reader.fail(
        exponent_key,
        fmt::format("{}= {} makes S = K P^(-n) unintegrable at the top wall, where P = 0 "
                    "without overburden in local mode; use n < 1 or an overburden",
                    sloped ? "(the pressure exponent at this shear rate) " : "", format_value(n)));
  c.numerics = parse_numerics(reader);
  c.initial = parse_initial(reader);
  // A species whose mean concentration is below the absolute tolerance on c is not resolved:
  // the integrator accepts any error of that size (c0 = 1e-300 gave yR_f = 1.54). 0 and 1 are
  // a single species, exactly.
  const double c0 = c.initial.c0, atol = c.numerics.atol;
  if ((c0 > 0.0 && c0 < atol) || (c0 < 1.0 && 1.0 - c0 < atol)) {
    reader.fail("initial.c0",
                fmt::format("= {} leaves {} species at a mean concentration below numerics.atol "
                            "= {}, which the solver does not resolve; use {} for a single "
                            "species",
                            format_value(c0), c0 < 0.5 ? "the rising" : "the sinking",
                            format_value(atol), c0 < 0.5 ? "0" : "1"));
  }
  c.run = parse_run(reader);
  c.calibration = parse_calibration(reader);
  return c;
}

void finish_case(const CaseReader& reader, Case& c) {
  reader.finish();
  c.resolved_toml = reader.resolved_toml();
  c.resolved_json = reader.resolved_json();
}

Case parse_case(CaseReader& reader) {
  Case c = read_case(reader);
  reader.ignore_section("dem");
  finish_case(reader, c);
  return c;
}

std::string_view default_case_toml() {
  return R"(# Built-in default case: the manuscript's baseline size mixture at P = rho_B g h.
# Every key not given here takes its default (segmix keys, docs/cases.md).
[mixture]
kind = "size"
d_S = 0.002
d_L = 0.004
rho = 2500.0

[flow]
shear_rate = 5.0
height = 0.025
overburden_lithostatic = 1.0
)";
}

CaseReader open_case(const std::optional<std::filesystem::path>& path,
                     std::span<const std::string> overrides) {
  return path ? CaseReader::from_file(*path, overrides)
              : CaseReader::from_string(default_case_toml(), std::string(kDefaultCaseName),
                                        overrides);
}

Case load_case(const std::optional<std::filesystem::path>& path,
               std::span<const std::string> overrides) {
  CaseReader reader = open_case(path, overrides);
  return parse_case(reader);
}

}  // namespace segmix::config
