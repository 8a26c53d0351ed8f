#include "segmix/dem/params.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "segmix/config/resources.hpp"
#include "segmix/io/dump_reader.hpp"

namespace segmix::dem {

namespace {

using config::KeySpec;
using enum config::KeyType;
using enum config::Presence;

// Defaults come from DemParams' initialisers (params.hpp, contact_kernels.hpp).
const DemParams kDem{};

const KeySpec kDemKeys[] = {
    {.name = "dem.seed",
     .type = Integer,
     .int_default = static_cast<long>(kDem.seed),
     .bounds = config::kNonNegative,
     .help = "RNG seed of the fill (the same seed gives the same run)"},
    {.name = "dem.polydispersity",
     .presence = Optional,
     .bounds = config::interval(0.0, true, 0.5, false),
     .default_note = "0.1 size, 0.2 density",
     .help = "half-width of the uniform diameter spread, as a fraction of the diameter"},
    {.name = "dem.gain",
     .real_default = kDem.gain,
     .bounds = config::kNonNegative,
     .help = "stabilising gain `k_A` (docs/dem.md)"},
    {.name = "dem.threads",
     .type = Integer,
     .int_default = kDem.threads,
     .bounds = config::interval(0, true, 1024, true),
     .bounds_note = "(0 = all cores)",
     .help = "worker threads of the time step (`--threads` overrides)"},
    {.name = "dem.pair_kernel",
     .type = Choice,
     .text_default = kPairKernelNames[static_cast<int>(kDem.pair_kernel)],
     .choices = kPairKernelNames,
     .help = "pair-force kernel: `auto` (AVX-512 where the CPU has it), `scalar` or `avx512`; "
             "the same physics, not the same bits (docs/dem.md section 7)"},
    {.name = "dem.collision_time",
     .unit = "s",
     .real_default = kDem.law.collision_time,
     .bounds = config::kPositive,
     .help = "binary collision time `t_c`"},
    {.name = "dem.restitution",
     .real_default = kDem.law.restitution,
     .bounds = config::interval(0.0, false, 1.0, true),
     .help = "normal restitution coefficient `e`"},
    {.name = "dem.friction",
     .real_default = kDem.law.friction,
     .bounds = config::kNonNegative,
     .help = "Coulomb friction coefficient `mu`"},
    {.name = "dem.timestep_fraction",
     .real_default = kDem.timestep_fraction,
     .bounds = config::at_least(10.0),
     .bounds_note = "(dt = t_c / timestep_fraction)",
     .help = "time step `dt = t_c / timestep_fraction`"},
    {.name = "dem.skin",
     .real_default = kDem.skin,
     .bounds = config::interval(0.0, false, 1.0, true),
     .bounds_note = "(units of d_bar)",
     .help = "Verlet skin in units of `d_bar`"},
    {.name = "dem.bin_width",
     .unit = "m",
     .real_default = kDem.bin_width,
     .bounds = config::kNonNegative,
     .help = "profile bin width; 0 = `d_bar/2`"},
    {.name = "dem.sample_interval",
     .unit = "s",
     .real_default = kDem.sample_interval,
     .bounds = config::kPositive,
     .help = "interval of the MSD, yR and profile samples"},
    {.name = "dem.checkpoint_interval",
     .unit = "s",
     .real_default = kDem.checkpoint_interval,
     .bounds = config::kPositive,
     .help = "simulated time between checkpoints"},
    {.name = "dem.checkpoint",
     .type = String,
     .text_default = kDem.checkpoint,
     .help = "checkpoint file (`--checkpoint` overrides); \"\" = `FILE.h5.ckpt` beside `-o`, else "
             "none"},
    {.name = "dem.snapshot_interval",
     .unit = "s",
     .real_default = kDem.snapshot_interval,
     .bounds = config::kNonNegative,
     .help = "time between VTP particle snapshots; 0 = none"},
    {.name = "dem.snapshot_prefix",
     .type = String,
     .text_default = kDem.snapshot_prefix,
     .help = "path prefix of the snapshots; \"\" = `<-o stem>_snap`"},
    {.name = "dem.fill_fraction",
     .real_default = kDem.fill_fraction,
     .bounds = config::interval(0.0, false, 0.45, true),
     .bounds_note = "(random insertion jams above)",
     .help = "solid fraction of the random insertion"},
    {.name = "dem.settle_tolerance",
     .real_default = kDem.settle_tolerance,
     .bounds = config::kPositive,
     .help = "settled when the kinetic energy per particle < tol m g d_bar"},
    {.name = "dem.settle_max_time",
     .unit = "s",
     .real_default = kDem.settle_max_time,
     .bounds = config::kPositive,
     .help = "settling longer than this is an error"},
    {.name = "dem.max_overlap",
     .real_default = kDem.max_overlap,
     .bounds = config::interval(0.0, false, 1.0, false),
     .bounds_note = "(fraction of the radius)",
     .help = "instability when an overlap exceeds this fraction of the smaller radius"},
    {.name = "dem.wall_roughness",
     .type = Choice,
     .text_default = kWallRoughnessNames[static_cast<int>(kDem.wall_roughness)],
     .choices = kWallRoughnessNames,
     .help = "the walls: `flat` frictional planes (the manuscript's), or `grains`: each plane "
             "with a layer of grains glued to it, centres on the plane (docs/dem.md section 2)"},
    {.name = "dem.wall_grain_diameter",
     .unit = "m",
     .real_default = kDem.wall_grain_diameter,
     .bounds = config::kNonNegative,
     .bounds_note = "(0 = the largest nominal diameter)",
     .help = "diameter of the wall grains (`dem.wall_roughness = \"grains\"` only)"},
    {.name = "dem.wall_grain_coverage",
     .real_default = kDem.wall_grain_coverage,
     .bounds = config::interval(0.0, false, 0.5, true),
     .bounds_note = "(random sequential placement jams at 0.547)",
     .help = "projected area fraction of each wall covered by its grains "
             "(`dem.wall_roughness = \"grains\"` only)"},
    {.name = "dem.fit_start",
     .unit = "s",
     .real_default = kDem.fit_start,
     .bounds = config::kNonNegative,
     .help = "start of the `D_z` and `D_y` fit window, after the shear starts"},
    {.name = "dem.fit_end",
     .unit = "s",
     .real_default = kDem.fit_end,
     .bounds = config::kPositive,
     .rule = "> `dem.fit_start`",
     .help = "end of the `D_z` and `D_y` fit window, after the shear starts"},
    {.name = "dem.msd_y_lag_strain",
     .real_default = kDem.msd_y_lag_strain,
     .bounds = config::kPositive,
     .bounds_note = "(strain units gdot t)",
     .help = "lag of the `MSD_y` windows that measure `D_y`: a window is two lags long"},
    {.name = "dem.type_map",
     .type = String,
     .text_default = kDem.type_map,
     .rule = "\"TYPE=SPECIES,...\", ranges \"1-16=0\"",
     .help = "species (0 sinking, 1 rising) of another engine's atom types, for reading its "
             "dumps back (`segmix compare --dem`); \"\" = none"},
};

const config::KeyTable kDemTable{
    "dem", "DEM keys",
    "Read by `segmix dem` only (docs/dem.md), together with the shared keys: the species from "
    "[mixture], the box from `flow.length`, `flow.width`, `flow.height`, the top wall from the "
    "overburden (> 0), the fill from `initial.kind` (mixed, rising_top, rising_bottom) and "
    "`initial.c0`, the sheared time from `run.t_end`.",
    kDemKeys};

}  // namespace

const config::KeyTable& dem_keys() { return kDemTable; }

DemParams parse_dem_params(config::CaseReader& r) {
  const auto& t = kDemTable;
  DemParams d;
  d.seed = static_cast<std::uint64_t>(config::read_int(r, t["dem.seed"]));
  if (auto p = config::read_optional_real(r, t["dem.polydispersity"])) d.polydispersity = *p;
  d.gain = config::read_real(r, t["dem.gain"]);
  d.threads = static_cast<int>(config::read_int(r, t["dem.threads"]));
  d.pair_kernel = config::read_enum<PairKernel>(r, t["dem.pair_kernel"]);
  if (d.pair_kernel == PairKernel::avx512 && !avx512_available())
    r.fail("dem.pair_kernel",
           "is \"avx512\", but this CPU has no AVX-512 (use \"auto\" or "
           "\"scalar\")");
  d.law.collision_time = config::read_real(r, t["dem.collision_time"]);
  d.law.restitution = config::read_real(r, t["dem.restitution"]);
  d.law.friction = config::read_real(r, t["dem.friction"]);
  d.timestep_fraction = config::read_real(r, t["dem.timestep_fraction"]);
  d.skin = config::read_real(r, t["dem.skin"]);
  d.bin_width = config::read_real(r, t["dem.bin_width"]);
  d.sample_interval = config::read_real(r, t["dem.sample_interval"]);
  d.checkpoint_interval = config::read_real(r, t["dem.checkpoint_interval"]);
  d.checkpoint = config::read_string(r, t["dem.checkpoint"]);
  d.snapshot_interval = config::read_real(r, t["dem.snapshot_interval"]);
  d.snapshot_prefix = config::read_string(r, t["dem.snapshot_prefix"]);
  d.fill_fraction = config::read_real(r, t["dem.fill_fraction"]);
  d.settle_tolerance = config::read_real(r, t["dem.settle_tolerance"]);
  d.settle_max_time = config::read_real(r, t["dem.settle_max_time"]);
  d.max_overlap = config::read_real(r, t["dem.max_overlap"]);
  d.wall_roughness = config::read_enum<WallRoughness>(r, t["dem.wall_roughness"]);
  d.wall_grain_diameter = config::read_real(r, t["dem.wall_grain_diameter"]);
  d.wall_grain_coverage = config::read_real(r, t["dem.wall_grain_coverage"]);
  d.fit_start = config::read_real(r, t["dem.fit_start"]);
  d.fit_end = config::read_real(r, t["dem.fit_end"]);
  if (!(d.fit_end > d.fit_start)) r.fail("dem.fit_end", "must exceed dem.fit_start");
  d.msd_y_lag_strain = config::read_real(r, t["dem.msd_y_lag_strain"]);
  d.type_map = config::read_string(r, t["dem.type_map"]);
  if (!d.type_map.empty()) {
    try {
      (void)io::TypeMap::parse(d.type_map, "dem.type_map");
    } catch (const config::InputError& e) {
      r.fail("dem.type_map", e.reason());
    }
  }
  return d;
}

DemCase load_dem_case(std::string_view text, std::string source,
                      std::span<const std::string> overrides) {
  auto reader = config::CaseReader::from_string(text, std::move(source), overrides);
  DemCase out;
  out.shared = config::read_case(reader);
  out.dem = parse_dem_params(reader);
  validate_for_dem(out.shared, out.dem, reader);
  config::finish_case(reader, out.shared);
  out.resolved_dem = reader.resolved_section_toml("dem");
  return out;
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
  const double d_free = (m.kind == config::MixtureKind::Size ? m.d_L : m.d) * (1.0 + poly);
  // the wall grains share the neighbour grid: its cells hold the largest of all
  const double d_max = d.wall_roughness == WallRoughness::grains
                           ? std::max(d_free, d.effective_wall_grain_diameter(m))
                           : d_free;
  const double cell = d_max + d.skin * m.d_bar();
  const char* which = d_max > d_free ? " (d_max: the wall grains' diameter)" : "";
  if (box_length(c) < 3.0 * cell)
    r.fail("flow.length", fmt::format("must be at least 3 (d_max + skin) = {} m for the DEM{}",
                                      config::format_value(3.0 * cell), which));
  if (box_width(c) < 3.0 * cell)
    r.fail("flow.width", fmt::format("must be at least 3 (d_max + skin) = {} m for the DEM{}",
                                     config::format_value(3.0 * cell), which));
  if (c.flow.height < 2.0 * d_free)
    r.fail("flow.height", "must be at least two largest diameters for the DEM");
  check_dem_size(c, d, r);
}

double expected_particles(const config::Case& c, const DemParams& d) {
  // fill_box draws diameters d (1 + p u), u uniform in [-1, 1], until each species' volume is
  // reached: the mean volume is (pi/6) d^3 (1 + p^2), exactly.
  const auto& m = c.mixture;
  const double poly = d.effective_polydispersity(m.kind);
  const bool size_mix = m.kind == config::MixtureKind::Size;
  const double d_sink = size_mix ? m.d_S : m.d, d_rise = size_mix ? m.d_L : m.d;
  auto mean_volume = [&](double dia) {
    return std::numbers::pi / 6.0 * dia * dia * dia * (1.0 + poly * poly);
  };
  const double v_total = m.phi * box_length(c) * box_width(c) * c.flow.height;
  return (1.0 - c.initial.c0) * v_total / mean_volume(d_sink) +
         c.initial.c0 * v_total / mean_volume(d_rise);
}

void check_dem_size(const config::Case& c, const DemParams& d, const config::CaseReader& r) {
  const double n = expected_particles(c, d);
  // The neighbour search and the fill index their cells (side >= d_max) in an int.
  const auto& m = c.mixture;
  const double d_max = (m.kind == config::MixtureKind::Size ? m.d_L : m.d) *
                       (1.0 + d.effective_polydispersity(m.kind));
  const double fill_height = c.flow.height * m.phi / d.fill_fraction;
  const double grid_cells =
      (box_length(c) / d_max) * (box_width(c) / d_max) * (fill_height / d_max);
  if (!(grid_cells < static_cast<double>(std::numeric_limits<int>::max()))) {
    r.fail("flow.length",
           fmt::format("the box l x w x h = {} x {} x {} m holds {} cells of the largest diameter; "
                       "the neighbour search counts at most 2^31 - 1",
                       config::format_value(box_length(c)), config::format_value(box_width(c)),
                       config::format_value(c.flow.height), fmt::format("{:.3g}", grid_cells)));
  }
  // The step counters are 64-bit integers, and a step index beyond 2^53 no longer names a
  // distinct time t = k dt in double precision.
  const double dt = d.law.collision_time / d.timestep_fraction;
  const double steps = (c.run.t_end + d.settle_max_time) / dt;
  if (!(steps <= 9007199254740992.0)) {
    r.fail("run.t_end",
           fmt::format("with dt = dem.collision_time / dem.timestep_fraction = {} s, settling "
                       "and shearing would take {:.3g} time steps; at most 2^53 can be told apart",
                       config::format_value(dt), steps));
  }
  // The time series: 8 numbers per sample, 4 per profile bin per output window (measurements).
  const double samples = c.run.t_end / d.sample_interval + 1.0;
  const double bin = d.bin_width > 0.0 ? d.bin_width : 0.5 * m.d_bar();
  const double bins = std::ceil(1.15 * c.flow.height / bin);
  const double windows = c.run.t_end / std::max(c.run.output_interval, d.sample_interval) + 1.0;
  const double series = 8.0 * (8.0 * samples + 4.0 * bins * windows);
  const double bytes = kBytesPerParticle * n + series;
  config::require_memory(
      r.source(),
      series > kBytesPerParticle * n ? "run.t_end, dem.sample_interval" : "flow.length, flow.width",
      bytes,
      fmt::format("{:.3g} particles and {} samples of the shear cell", n,
                  config::format_value(std::ceil(samples))));
}

}  // namespace segmix::dem
