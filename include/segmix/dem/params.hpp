#pragma once
// DemParams: the [dem] section of a case (what only the DEM needs), and the shear-cell
// geometry resolved from the shared continuum sections. Every field has its unit and default.
//
// Shared keys the DEM reads from the continuum sections (config::Case):
//   mixture.*          species: size (d_S, d_L, rho) or density (d, rho_L, rho_H); phi
//   flow.length/width  periodic box l, w (default 0.035 m each when absent)
//   flow.height        target bed height h (sets the particle count at phi)
//   flow.overburden or flow.overburden_lithostatic   P (must be > 0: top-wall mass P l w / g)
//   flow.shear_rate, flow.gravity
//   initial.kind       mixed | rising_top | rising_bottom (profile is rejected); initial.c0 is
//                      the rising species' volume fraction
//   run.t_end          sheared time after settling; run.output_interval profile interval

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "segmix/config/case.hpp"
#include "segmix/config/case_reader.hpp"
#include "segmix/config/key_table.hpp"
#include "segmix/dem/contact_kernels.hpp"
#include "segmix/dem/forces.hpp"

namespace segmix::dem {

/// Default stabilising gain k_A (dimensionless, docs/model.md section 6). Chosen by measurement
/// (docs/dem.md "Choice of the stabilising gain"): it keeps the time-averaged u_x(y) within 5 %
/// of gdot y over the interior of the standard cell.
inline constexpr double kDefaultStabilisingGain = 2.0;

/// The walls (key dem.wall_roughness, docs/dem.md section 2): flat frictional planes (the
/// manuscript's), or the planes with a layer of grains glued to each.
enum class WallRoughness { flat, grains };
inline constexpr std::string_view kWallRoughnessNames[] = {"flat", "grains"};

struct DemParams {
  std::uint64_t seed = 1;                 // -, RNG seed of the fill (reproducible); default 1
  double polydispersity = -1.0;           // -, half-width of the uniform diameter spread; default
                                          //    0.1 for size, 0.2 for density mixtures (see below)
  double gain = kDefaultStabilisingGain;  // -, stabilising gain k_A >= 0; default above
  int threads = 0;                        // -, worker threads; 0 = all cores; default 0
  PairKernel pair_kernel = PairKernel::automatic;  // pass A's implementation; default auto
  ContactLaw law;                    // collision_time (s), restitution (-), friction (-)
  double timestep_fraction = 40.0;   // -, dt = t_c / timestep_fraction; default 40
  double skin = 0.1;                 // -, Verlet skin in units of d_bar; default 0.1
  double bin_width = 0.0;            // m, profile bin width; 0 = d_bar/2; default 0
  double sample_interval = 0.01;     // s, interval of MSD/yR/profile samples; default 0.01
  double checkpoint_interval = 0.5;  // s of simulated time between checkpoints; default 0.5
  std::string checkpoint;            // path; "" = "<-o>.ckpt" when -o is given, else none
  double snapshot_interval = 0.0;    // s between VTP snapshots; 0 = none; default 0
  std::string snapshot_prefix;       // path prefix of snapshots; default "<-o stem>_snap"
  double fill_fraction = 0.3;        // -, solid fraction of the random insertion; default 0.3
  double settle_tolerance = 1e-6;    // -, settled when KE per particle < tol * m g d_bar
  double settle_max_time = 3.0;      // s, settling longer than this is an error; default 3
  double max_overlap = 0.2;          // -, instability when delta > this * smaller radius
  WallRoughness wall_roughness = WallRoughness::flat;  // the walls; default flat
  double wall_grain_diameter = 0.0;  // m, diameter of the wall grains; 0 = the mixture's
                                     //    largest nominal diameter; default 0
  double wall_grain_coverage = 0.4;  // -, projected area fraction of each wall's grains
                                     //    (random sequential, jams at 0.547); default 0.4
  double fit_start = 0.1;            // s after shear start, D_z fit window; default 0.1
  double fit_end = 3.0;              // s after shear start, D_z fit window; default 3
  double msd_y_lag_strain = 2.0;     // -, lag of the MSD_y windows in strain units gdot t
                                     //    (measurements.hpp); default 2
  std::string type_map;              // -, "TYPE=SPECIES,..." (ranges "1-16=0"): species of
                                     //    another engine's atom types, for reading its
                                     //    dumps back (docs/scale.md); "" = none; default ""

  /// The wall grains' diameter for a mixture (m): wall_grain_diameter, or the largest
  /// nominal diameter (d_L for size, d for density) when that is 0.
  double effective_wall_grain_diameter(const config::MixtureParams& m) const {
    if (wall_grain_diameter > 0.0) return wall_grain_diameter;
    return m.kind == config::MixtureKind::Size ? m.d_L : m.d;
  }
  /// The effective polydispersity for a mixture kind (default 0.1 size, 0.2 density).
  double effective_polydispersity(config::MixtureKind k) const {
    if (polydispersity >= 0.0) return polydispersity;
    return k == config::MixtureKind::Size ? 0.1 : 0.2;
  }
};

/// The [dem] table (docs/cases.md "DEM keys"); defaults from DemParams' initialisers.
const config::KeyTable& dem_keys();

/// Read and validate the [dem] section (keys "dem.*"). Does not call finish().
DemParams parse_dem_params(config::CaseReader& reader);

/// A DEM case read once: the shared sections and [dem] from one reader, validate_for_dem, then
/// finish (a key of neither is an error). `shared.resolved_toml` / `resolved_json` hold the
/// whole resolved case (defaults included); resolved_dem the [dem] part alone.
struct DemCase {
  config::Case shared;
  DemParams dem;
  std::string resolved_dem;  // TOML of the [dem] section (defaults included)
};
/// `text`: the case's TOML, `source`: its name in messages, then the --set overrides.
DemCase load_dem_case(std::string_view text, std::string source,
                      std::span<const std::string> overrides);

/// Check the shared keys the DEM needs (P > 0, initial.kind not "profile", box large enough, a
/// size the machine holds); throws InputError through `reader.fail`.
void validate_for_dem(const config::Case& c, const DemParams& d, config::CaseReader& reader);

/// Memory the engine holds per particle, a lower bound: docs/dem.md measures 1,069 B on the
/// standard cell (particle state 216 B, the half neighbour list with springs and pair forces,
/// the previous list, the rebuild's buffer) and 860 B before the pair forces were stored.
inline constexpr double kBytesPerParticle = 860.0;

/// Particles the fill of this case inserts (their expected count: the bed volume phi l w h over
/// each species' mean particle volume).
double expected_particles(const config::Case& c, const DemParams& d);

/// Refuse (through `reader.fail`) a cell whose particles and time series exceed the machine's
/// memory (config/resources.hpp), or whose neighbour grid an int cannot index.
void check_dem_size(const config::Case& c, const DemParams& d, const config::CaseReader& reader);

/// l and w of the periodic box (flow.length / flow.width, default 0.035 m).
inline constexpr double kDefaultBoxSide = 0.035;
double box_length(const config::Case& c);
double box_width(const config::Case& c);

}  // namespace segmix::dem
