#include "segmix/dem/params.hpp"

#include <fmt/format.h>

#include <cmath>

#include "segmix/io/dump_reader.hpp"

namespace segmix::dem {

namespace {
double positive(config::CaseReader& r, std::string_view key, double v) {
  if (!(v > 0.0)) r.fail(key, fmt::format("must be positive, got {}", config::format_value(v)));
  return v;
}
double non_negative(config::CaseReader& r, std::string_view key, double v) {
  if (!(v >= 0.0)) r.fail(key, fmt::format("must be >= 0, got {}", config::format_value(v)));
  return v;
}
}  // namespace

DemParams parse_dem_params(config::CaseReader& r) {
  DemParams d;
  const long seed = r.get_int("dem.seed", 1);
  if (seed < 0) r.fail("dem.seed", "must be >= 0");
  d.seed = static_cast<std::uint64_t>(seed);
  if (auto p = r.optional_double("dem.polydispersity")) {
    if (!(*p >= 0.0 && *p < 0.5)) r.fail("dem.polydispersity", "must be in [0, 0.5)");
    d.polydispersity = *p;
  }
  d.gain = non_negative(r, "dem.gain", r.get_double("dem.gain", kDefaultStabilisingGain));
  const long threads = r.get_int("dem.threads", 0);
  if (threads < 0 || threads > 1024) r.fail("dem.threads", "must be in [0, 1024] (0 = all cores)");
  d.threads = static_cast<int>(threads);
  d.law.collision_time =
      positive(r, "dem.collision_time", r.get_double("dem.collision_time", 1.25e-4));
  d.law.restitution = r.get_double("dem.restitution", 0.8);
  if (!(d.law.restitution > 0.0 && d.law.restitution <= 1.0))
    r.fail("dem.restitution", "must be in (0, 1]");
  d.law.friction = non_negative(r, "dem.friction", r.get_double("dem.friction", 0.4));
  d.timestep_fraction = r.get_double("dem.timestep_fraction", 40.0);
  if (!(d.timestep_fraction >= 10.0))
    r.fail("dem.timestep_fraction", "must be >= 10 (dt = t_c / timestep_fraction)");
  d.skin = positive(r, "dem.skin", r.get_double("dem.skin", 0.1));
  if (d.skin > 1.0) r.fail("dem.skin", "must be <= 1 (units of d_bar)");
  d.bin_width = non_negative(r, "dem.bin_width", r.get_double("dem.bin_width", 0.0));
  d.sample_interval = positive(r, "dem.sample_interval", r.get_double("dem.sample_interval", 0.01));
  d.checkpoint_interval =
      positive(r, "dem.checkpoint_interval", r.get_double("dem.checkpoint_interval", 0.5));
  d.checkpoint = r.get_string("dem.checkpoint", "");
  d.snapshot_interval =
      non_negative(r, "dem.snapshot_interval", r.get_double("dem.snapshot_interval", 0.0));
  d.snapshot_prefix = r.get_string("dem.snapshot_prefix", "");
  d.fill_fraction = positive(r, "dem.fill_fraction", r.get_double("dem.fill_fraction", 0.3));
  if (d.fill_fraction > 0.45)
    r.fail("dem.fill_fraction", "must be <= 0.45 (random insertion jams)");
  d.settle_tolerance =
      positive(r, "dem.settle_tolerance", r.get_double("dem.settle_tolerance", 1e-6));
  d.settle_max_time = positive(r, "dem.settle_max_time", r.get_double("dem.settle_max_time", 3.0));
  d.max_overlap = positive(r, "dem.max_overlap", r.get_double("dem.max_overlap", 0.2));
  if (d.max_overlap >= 1.0) r.fail("dem.max_overlap", "must be < 1 (fraction of the radius)");
  d.fit_start = non_negative(r, "dem.fit_start", r.get_double("dem.fit_start", 0.1));
  d.fit_end = positive(r, "dem.fit_end", r.get_double("dem.fit_end", 3.0));
  if (!(d.fit_end > d.fit_start)) r.fail("dem.fit_end", "must exceed dem.fit_start");
  d.type_map = r.get_string("dem.type_map", "");
  if (!d.type_map.empty()) {
    try {
      (void)io::TypeMap::parse(d.type_map, "dem.type_map");
    } catch (const config::InputError& e) {
      r.fail("dem.type_map", e.reason());
    }
  }
  return d;
}

double box_length(const config::Case& c) { return c.flow.length.value_or(kDefaultBoxSide); }
double box_width(const config::Case& c) { return c.flow.width.value_or(kDefaultBoxSide); }

void validate_for_dem(const config::Case& c, const DemParams& d, config::CaseReader& r) {
  if (!(c.overburden() > 0.0))
    r.fail(c.flow.overburden ? "flow.overburden" : "flow.overburden_lithostatic",
           "must be > 0 for the DEM (the top wall's mass is P l w / g)");
  // The DEM fills a bed that is mixed or layered in y; a tabulated profile or a 2D initial
  // state (patch, lateral half) would otherwise be silently replaced by a layered bed.
  const auto kind = c.initial.kind;
  if (kind == config::InitialKind::Profile || kind == config::InitialKind::Patch ||
      kind == config::InitialKind::LateralHalf)
    r.fail("initial.kind", fmt::format("\"{}\" is not available in the DEM (use mixed, "
                                       "rising_top or rising_bottom)",
                                       config::to_string(kind)));
  const auto& m = c.mixture;
  const double poly = d.effective_polydispersity(m.kind);
  const double d_max = (m.kind == config::MixtureKind::Size ? m.d_L : m.d) * (1.0 + poly);
  const double cell = d_max + d.skin * m.d_bar();
  if (box_length(c) < 3.0 * cell)
    r.fail("flow.length", fmt::format("must be at least 3 (d_max + skin) = {} m for the DEM",
                                      config::format_value(3.0 * cell)));
  if (box_width(c) < 3.0 * cell)
    r.fail("flow.width", fmt::format("must be at least 3 (d_max + skin) = {} m for the DEM",
                                     config::format_value(3.0 * cell)));
  if (c.flow.height < 2.0 * d_max)
    r.fail("flow.height", "must be at least two largest diameters for the DEM");
}

}  // namespace segmix::dem
