#include "segmix/dem/params.hpp"

#include <fmt/format.h>

#include <cmath>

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
    {.name = "dem.fit_start",
     .unit = "s",
     .real_default = kDem.fit_start,
     .bounds = config::kNonNegative,
     .help = "start of the `D_z` fit window, after the shear starts"},
    {.name = "dem.fit_end",
     .unit = "s",
     .real_default = kDem.fit_end,
     .bounds = config::kPositive,
     .rule = "> `dem.fit_start`",
     .help = "end of the `D_z` fit window, after the shear starts"},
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
  d.fit_start = config::read_real(r, t["dem.fit_start"]);
  d.fit_end = config::read_real(r, t["dem.fit_end"]);
  if (!(d.fit_end > d.fit_start)) r.fail("dem.fit_end", "must exceed dem.fit_start");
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
