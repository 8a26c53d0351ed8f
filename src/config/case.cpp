#include "segmix/config/case.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>

#include "segmix/physics/closures.hpp"

namespace segmix::config {

std::string_view to_string(MixtureKind k) { return k == MixtureKind::Size ? "size" : "density"; }
std::string_view to_string(PressureMode m) { return m == PressureMode::Mean ? "mean" : "local"; }
std::string_view to_string(InitialKind k) {
  switch (k) {
    case InitialKind::Mixed:
      return "mixed";
    case InitialKind::RisingTop:
      return "rising_top";
    case InitialKind::RisingBottom:
      return "rising_bottom";
    case InitialKind::Profile:
      return "profile";
    case InitialKind::Patch:
      return "patch";
    case InitialKind::LateralHalf:
      return "lateral_half";
  }
  return "?";
}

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
std::optional<double> Case::p_crit() const {
  if (model.p_crit) return model.p_crit;
  if (model.p_crit_lithostatic) return *model.p_crit_lithostatic * lithostatic();
  return std::nullopt;
}
double Case::diffusivity() const {
  return physics::diffusion_coefficient(model.C_D, flow.shear_rate, mixture.d_bar());
}

double Case::segregation_prefactor() const {
  const auto& m = mixture;
  return m.kind == MixtureKind::Size
             ? physics::size_segregation_prefactor(m.d_S, m.d_L, m.rho_bar(), flow.gravity)
             : physics::density_segregation_prefactor(m.d, m.rho_L, m.rho_H, flow.gravity);
}

physics::SegregationFieldParams Case::segregation_field_params() const {
  return {segregation_prefactor(), overburden(), rho_B(), flow.gravity, flow.height,
          model.pressure,          p_crit()};
}

namespace {

// Small validators: each names the key and quotes the rejected value.
double positive(CaseReader& r, std::string_view key, double v) {
  if (!(v > 0.0)) r.fail(key, fmt::format("must be positive, got {}", format_value(v)));
  return v;
}
double non_negative(CaseReader& r, std::string_view key, double v) {
  if (!(v >= 0.0)) r.fail(key, fmt::format("must be >= 0, got {}", format_value(v)));
  return v;
}

constexpr std::array<std::string_view, 2> kMixtureKinds{"size", "density"};
constexpr std::array<std::string_view, 2> kPressureModes{"mean", "local"};
constexpr std::array<std::string_view, 6> kInitialKinds{"mixed",   "rising_top", "rising_bottom",
                                                        "profile", "patch",      "lateral_half"};

MixtureParams parse_mixture(CaseReader& r) {
  MixtureParams m;
  if (!r.has("mixture.kind")) r.fail("mixture.kind", "required key is missing");
  m.kind = static_cast<MixtureKind>(r.get_choice("mixture.kind", kMixtureKinds, "size"));
  if (m.kind == MixtureKind::Size) {
    m.d_S = positive(r, "mixture.d_S", r.require_double("mixture.d_S"));
    m.d_L = positive(r, "mixture.d_L", r.require_double("mixture.d_L"));
    m.rho = positive(r, "mixture.rho", r.require_double("mixture.rho"));
    if (!(m.d_L > m.d_S)) {
      r.fail("mixture.d_L", fmt::format("= {} must exceed mixture.d_S = {}", format_value(m.d_L),
                                        format_value(m.d_S)));
    }
    for (auto k : {"mixture.d", "mixture.rho_L", "mixture.rho_H"}) {
      if (r.has(k)) r.fail(k, "belongs to density mixtures, but mixture.kind = \"size\"");
    }
  } else {
    m.d = positive(r, "mixture.d", r.require_double("mixture.d"));
    m.rho_L = positive(r, "mixture.rho_L", r.require_double("mixture.rho_L"));
    m.rho_H = positive(r, "mixture.rho_H", r.require_double("mixture.rho_H"));
    if (!(m.rho_H > m.rho_L)) {
      r.fail("mixture.rho_H", fmt::format("= {} must exceed mixture.rho_L = {}",
                                          format_value(m.rho_H), format_value(m.rho_L)));
    }
    for (auto k : {"mixture.d_S", "mixture.d_L", "mixture.rho"}) {
      if (r.has(k)) r.fail(k, "belongs to size mixtures, but mixture.kind = \"density\"");
    }
  }
  m.phi = r.get_double("mixture.phi", 0.6);
  if (!(m.phi > 0.0 && m.phi < 1.0)) {
    r.fail("mixture.phi", fmt::format("must lie in (0, 1), got {}", format_value(m.phi)));
  }
  return m;
}

FlowParams parse_flow(CaseReader& r) {
  FlowParams f;
  f.shear_rate = positive(r, "flow.shear_rate", r.require_double("flow.shear_rate"));
  f.gravity = positive(r, "flow.gravity", r.get_double("flow.gravity", 9.8));
  f.height = positive(r, "flow.height", r.require_double("flow.height"));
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
  if (f.overburden) non_negative(r, "flow.overburden", *f.overburden);
  if (f.overburden_lithostatic) {
    non_negative(r, "flow.overburden_lithostatic", *f.overburden_lithostatic);
  }
  if ((f.length = r.optional_double("flow.length"))) positive(r, "flow.length", *f.length);
  if ((f.width = r.optional_double("flow.width"))) positive(r, "flow.width", *f.width);
  return f;
}

ModelParams parse_model(CaseReader& r) {
  ModelParams m;
  m.C_D = positive(r, "model.C_D", r.get_double("model.C_D", physics::kDefaultDiffusionPrefactor));
  m.pressure = static_cast<PressureMode>(r.get_choice("model.pressure", kPressureModes, "mean"));
  m.p_crit = r.optional_double("model.p_crit");
  m.p_crit_lithostatic = r.optional_double("model.p_crit_lithostatic");
  if (m.p_crit && m.p_crit_lithostatic) {
    r.fail("model.p_crit", "give at most one of model.p_crit (Pa) and model.p_crit_lithostatic");
  }
  if (m.p_crit) positive(r, "model.p_crit", *m.p_crit);
  if (m.p_crit_lithostatic) positive(r, "model.p_crit_lithostatic", *m.p_crit_lithostatic);
  return m;
}

NumericsParams parse_numerics(CaseReader& r) {
  NumericsParams n;
  n.cells = r.get_int("numerics.cells", 200);
  if (n.cells < 3) r.fail("numerics.cells", fmt::format("must be at least 3, got {}", n.cells));
  n.rtol = r.get_double("numerics.rtol", 1e-6);
  if (!(n.rtol > 0.0 && n.rtol < 0.1)) {
    r.fail("numerics.rtol", fmt::format("must lie in (0, 0.1), got {}", format_value(n.rtol)));
  }
  n.atol = positive(r, "numerics.atol", r.get_double("numerics.atol", 1e-9));
  n.max_steps = r.get_int("numerics.max_steps", 100000);
  if (n.max_steps < 1) {
    r.fail("numerics.max_steps", fmt::format("must be at least 1, got {}", n.max_steps));
  }
  n.dimension = r.get_int("numerics.dimension", 1);
  if (n.dimension != 1 && n.dimension != 2) {
    r.fail("numerics.dimension", fmt::format("must be 1 or 2, got {}", n.dimension));
  }
  if (auto nx = r.optional_int("numerics.cells_x")) {
    if (*nx < 3) r.fail("numerics.cells_x", fmt::format("must be at least 3, got {}", *nx));
    n.cells_x = *nx;
  }
  return n;
}

InitialParams parse_initial(CaseReader& r) {
  InitialParams i;
  i.kind = static_cast<InitialKind>(r.get_choice("initial.kind", kInitialKinds, "mixed"));
  i.c0 = r.get_double("initial.c0", 0.5);
  if (!(i.c0 >= 0.0 && i.c0 <= 1.0)) {
    r.fail("initial.c0", fmt::format("must lie in [0, 1], got {}", format_value(i.c0)));
  }
  if (i.kind == InitialKind::Profile) {
    const auto file = r.require_string("initial.file");
    i.file = std::filesystem::path(file).is_absolute() ? std::filesystem::path(file)
                                                       : r.base_directory() / file;
  } else if (r.has("initial.file")) {
    r.fail("initial.file", "is only used with initial.kind = \"profile\"");
  }
  return i;
}

RunParams parse_run(CaseReader& r) {
  RunParams p;
  p.t_end = positive(r, "run.t_end", r.get_double("run.t_end", 50.0));
  p.output_interval = positive(r, "run.output_interval", r.get_double("run.output_interval", 0.5));
  if (p.output_interval > p.t_end) {
    r.fail("run.output_interval",
           fmt::format("= {} exceeds run.t_end = {}", format_value(p.output_interval),
                       format_value(p.t_end)));
  }
  return p;
}

// The keys of the 2D solver (numerics.dimension = 2): numerics.x_boundary, numerics.limiter,
// [velocity], the patch / lateral_half initial kinds. With dimension 1 each of them is an error,
// and nothing is read (so the resolved 1D case does not change).
void parse_2d(CaseReader& r, Case& c) {
  namespace n2 = numerics2d;
  const bool two_d = c.numerics.dimension == 2;
  const bool kind_2d =
      c.initial.kind == InitialKind::Patch || c.initial.kind == InitialKind::LateralHalf;
  if (!two_d) {
    for (auto k : {"numerics.x_boundary", "numerics.limiter", "velocity.kind", "velocity.speed",
                   "velocity.file", "initial.patch_x", "initial.patch_y", "initial.patch_width",
                   "initial.patch_height", "initial.patch_c"}) {
      if (r.has(k)) r.fail(k, "is only used with numerics.dimension = 2");
    }
    if (kind_2d) r.fail("initial.kind", "patch and lateral_half need numerics.dimension = 2");
    return;
  }
  if (!r.has("numerics.cells_x"))
    r.fail("numerics.cells_x", "required with numerics.dimension = 2");
  if (!c.flow.length)
    r.fail("flow.length", "required with numerics.dimension = 2 (the x period, m)");
  if (c.initial.kind == InitialKind::Profile) {
    r.fail("initial.kind",
           "\"profile\" (a y-profile) is 1D only; in 2D use mixed, rising_top, "
           "rising_bottom, patch or lateral_half");
  }
  auto& nm = c.numerics;
  nm.x_boundary = static_cast<n2::XBoundary>(
      r.get_choice("numerics.x_boundary", n2::kXBoundaryNames, "periodic"));
  nm.limiter =
      static_cast<n2::Limiter>(r.get_choice("numerics.limiter", n2::kLimiterNames, "van_leer"));

  auto& v = c.velocity;
  v.kind = static_cast<n2::VelocityKind>(
      r.get_choice("velocity.kind", n2::kVelocityKindNames, "simple_shear"));
  const bool has_speed =
      v.kind == n2::VelocityKind::Uniform || v.kind == n2::VelocityKind::Cellular;
  if (has_speed) {
    v.speed = r.require_double("velocity.speed");
    if (!std::isfinite(v.speed)) r.fail("velocity.speed", "must be finite");
  } else if (r.has("velocity.speed")) {
    r.fail("velocity.speed", "is only used with velocity.kind = \"uniform\" or \"cellular\"");
  }
  if (v.kind == n2::VelocityKind::File) {
    const auto file = r.require_string("velocity.file");
    v.file = std::filesystem::path(file).is_absolute() ? std::filesystem::path(file)
                                                       : r.base_directory() / file;
    const auto ext = v.file.extension();
    if (ext != ".h5" && ext != ".hdf5" && ext != ".csv") {
      r.fail("velocity.file", "must be an HDF5 (.h5, .hdf5) or CSV (.csv) file");
    }
  } else if (r.has("velocity.file")) {
    r.fail("velocity.file", "is only used with velocity.kind = \"file\"");
  }
  if (nm.x_boundary == n2::XBoundary::Walled &&
      (v.kind == n2::VelocityKind::SimpleShear || v.kind == n2::VelocityKind::Uniform)) {
    r.fail("numerics.x_boundary",
           fmt::format("= \"walled\" would block the flow of velocity.kind = "
                       "\"{}\" through x = 0 and x = l; use \"periodic\", or "
                       "velocity.kind = \"none\", \"cellular\" or \"file\"",
                       n2::to_string(v.kind)));
  }

  auto& in = c.initial;
  const double l = *c.flow.length, h = c.flow.height;
  if (in.kind == InitialKind::Patch) {
    in.patch_width = positive(r, "initial.patch_width", r.require_double("initial.patch_width"));
    in.patch_height = positive(r, "initial.patch_height", r.require_double("initial.patch_height"));
    in.patch_x = r.get_double("initial.patch_x", 0.5 * l);
    in.patch_y = r.get_double("initial.patch_y", 0.5 * h);
    in.patch_c = r.get_double("initial.patch_c", 1.0);
    if (!(in.patch_c >= 0.0 && in.patch_c <= 1.0)) {
      r.fail("initial.patch_c",
             fmt::format("must lie in [0, 1], got {}", format_value(in.patch_c)));
    }
    if (!(in.patch_x - 0.5 * in.patch_width >= 0.0 && in.patch_x + 0.5 * in.patch_width <= l)) {
      r.fail("initial.patch_x",
             fmt::format("the patch [{}, {}] must lie inside 0 <= x <= flow.length = {}",
                         format_value(in.patch_x - 0.5 * in.patch_width),
                         format_value(in.patch_x + 0.5 * in.patch_width), format_value(l)));
    }
    if (!(in.patch_y - 0.5 * in.patch_height >= 0.0 && in.patch_y + 0.5 * in.patch_height <= h)) {
      r.fail("initial.patch_y",
             fmt::format("the patch [{}, {}] must lie inside 0 <= y <= flow.height = {}",
                         format_value(in.patch_y - 0.5 * in.patch_height),
                         format_value(in.patch_y + 0.5 * in.patch_height), format_value(h)));
    }
  } else {
    for (auto k : {"initial.patch_x", "initial.patch_y", "initial.patch_width",
                   "initial.patch_height", "initial.patch_c"}) {
      if (r.has(k)) r.fail(k, "is only used with initial.kind = \"patch\"");
    }
  }
}

}  // namespace

Case parse_case(CaseReader& reader) {
  Case c;
  c.source = reader.source();
  c.mixture = parse_mixture(reader);
  c.flow = parse_flow(reader);
  c.model = parse_model(reader);
  c.numerics = parse_numerics(reader);
  c.initial = parse_initial(reader);
  c.run = parse_run(reader);
  parse_2d(reader, c);
  reader.ignore_section("dem");
  reader.finish();
  c.resolved_toml = reader.resolved_toml();
  c.resolved_json = reader.resolved_json();
  return c;
}

std::string_view default_case_toml() {
  return R"(# Built-in default case: the manuscript's baseline size mixture at P = rho_B g h.
[mixture]
kind = "size"
d_S = 0.002
d_L = 0.004
rho = 2500.0
phi = 0.6

[flow]
shear_rate = 5.0
gravity = 9.8
height = 0.025
overburden_lithostatic = 1.0

[model]
C_D = 0.042
pressure = "mean"

[numerics]
cells = 200
rtol = 1e-6
atol = 1e-9

[initial]
kind = "mixed"
c0 = 0.5

[run]
t_end = 50.0
output_interval = 0.5
)";
}

Case load_case(const std::optional<std::filesystem::path>& path,
               std::span<const std::string> overrides) {
  CaseReader reader =
      path ? CaseReader::from_file(*path, overrides)
           : CaseReader::from_string(default_case_toml(), std::string(kDefaultCaseName), overrides);
  return parse_case(reader);
}

}  // namespace segmix::config
