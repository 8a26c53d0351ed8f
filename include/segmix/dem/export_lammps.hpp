#pragma once
// Export of the planar shear cell as a LAMMPS input deck (docs/scale.md): the particles of
// segmix's own fill (same seed, same positions), the manuscript's contact law as LAMMPS's
// `pair_style granular` (hooke normal, mass_velocity damping, linear_history tangential), flat
// frictional walls, the massive top wall, the stabilising force, settling, and the outputs that
// io/dump_reader.hpp reads back.
//
// Stiffness per atom type. segmix's law sets, for every pair, k_n = [(pi/t_c)^2 + gamma_n^2]
// m_eff (docs/dem.md), so every pair has the same t_c and e. LAMMPS's `hooke` takes one k_n per
// type pair, while `mass_velocity` scales the damping by each pair's own m_eff. The diameters
// of each species are therefore cut into bins of equal width, one atom type per bin, and the
// pair (I, J) gets k_n from the bins' mean masses. A pair whose m_eff differs from the bin mean
// m_bar then collides with
//   omega_0^2 = k_n / m_eff = [(pi/t_c)^2 + gamma_n^2] m_bar / m_eff,  gamma = gamma_n (exact),
//   t_c' = pi / sqrt(omega_0^2 - gamma_n^2),  e' = exp(-gamma_n t_c'),
// and the number of bins is the smallest that keeps |t_c'/t_c - 1| within the requested bound
// over every pair of extreme masses the fill holds. Wall contacts (m_eff = m_i) need one wall
// fix, hence one LAMMPS group, per stiffness; LAMMPS allows 32 groups, so the types of each
// species share at most kMaxWallGroupsPerSpecies wall fixes, and their bound is stated apart.

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "segmix/config/case.hpp"
#include "segmix/dem/contact_kernels.hpp"
#include "segmix/dem/params.hpp"
#include "segmix/dem/particles.hpp"

namespace segmix::dem {

/// The coefficients of one `pair_style granular` / `fix wall/gran granular` entry for a contact
/// of effective mass m_eff (SI units).
struct GranularCoefficients {
  double kn = 0.0;       // N/m, hooke normal stiffness [(pi/t_c)^2 + gamma_n^2] m_eff
  double eta_n0 = 0.0;   // 1/s, mass_velocity damping: eta_n = eta_n0 m_eff, eta_n0 = 2 gamma_n
  double kt = 0.0;       // N/m, linear_history tangential stiffness, 2/7 kn
  double xgammat = 0.0;  // -, tangential damping / normal damping, 2/7
  double mu = 0.0;       // -, Coulomb friction
};

/// Coefficients that give a contact of effective mass m_eff (kg) the law's t_c and e exactly.
GranularCoefficients granular_coefficients(const ContactLaw& law, double m_eff);

/// The collision a contact of effective mass m_eff (kg) undergoes under a hooke stiffness kn
/// (N/m) with mass_velocity damping eta_n0 = 2 gamma_n (formulae in the header comment).
struct CollisionOutcome {
  double collision_time = 0.0;  // s
  double restitution = 0.0;     // -
};
CollisionOutcome collision_with_stiffness(const ContactLaw& law, double kn, double m_eff);

/// One atom type: a diameter bin of one species.
struct TypeBin {
  int type = 0;                           // LAMMPS atom type, 1-based
  int species = 0;                        // 0 sinking, 1 rising (as dem::Particles::species)
  double d_lo = 0.0, d_hi = 0.0;          // m, diameter range of the bin
  double mass_mean = 0.0;                 // kg, mean mass of the bin's particles
  double mass_min = 0.0, mass_max = 0.0;  // kg
  std::size_t count = 0;
};

struct LammpsExportOptions {
  double max_collision_time_error = 0.01;  // -, bound on |t_c'/t_c - 1|; default 0.01
  int max_types_per_species = 64;          // -, the bins stop here (an error beyond); default 64
};

/// Consecutive types of one species sharing one wall fix (one LAMMPS group each).
struct WallGroup {
  int species = 0;
  int first_type = 0, last_type = 0;
  double mass_mean = 0.0;                 // kg, mean mass of the group's particles
  double mass_min = 0.0, mass_max = 0.0;  // kg
};

/// LAMMPS allows 32 groups; the deck needs all, grains and wall besides the wall groups.
inline constexpr std::size_t kMaxWallGroupsPerSpecies = 14;

/// The binning and the bounds it achieves (what the README states).
struct TypeMapping {
  std::vector<TypeBin> bins;               // in type order
  std::vector<int> particle_type;          // per particle of the fill (index as in Particles)
  double collision_time_error = 0.0;       // -, max |t_c'/t_c - 1| over the fill's particle pairs
  double restitution_error = 0.0;          // -, max |e'/e - 1| over them
  std::vector<WallGroup> wall_groups;      // per species, in type order
  double wall_collision_time_error = 0.0;  // -, the same for particle-wall contacts
  double wall_restitution_error = 0.0;     // -
};

/// Bin each species' diameters into the fewest equal-width bins that meet the bound. Throws
/// config::InputError (source "--max-tc-error") when max_types_per_species bins do not suffice.
TypeMapping map_types(const Particles& p, const ContactLaw& law, const LammpsExportOptions& o);

/// The text of every file of the deck (written by write_lammps_deck).
struct LammpsDeck {
  std::string data;           // data.shear: atoms (and the top-wall carrier)
  std::string input;          // in.shear
  std::string resume;         // in.resume: the shear continued from the newest restart file
  std::string resume_script;  // resume.sh: trims the outputs to the restart's step, runs in.resume
  std::string readme;         // README.md
  std::string meta;           // segmix_export.json: type map, units, what the outputs hold
  std::string resolved_case;  // segmix_case.toml: the case as resolved (set by the caller;
                              // not written when empty), so the deck carries its own case
  TypeMapping types;
  std::string type_map;  // TYPE=SPECIES,... of the grain types (io::TypeMap's text form)
  std::size_t particles = 0;
};

/// Build the deck for a validated case from segmix's own fill (fill_box with the case's seed).
/// `case_source` names the case in the README. Throws config::InputError when the case cannot
/// be run faithfully by the deck (the explicit stabilising drag would be unstable).
LammpsDeck build_lammps_deck(const config::Case& c, const DemParams& d,
                             const std::string& case_source, const LammpsExportOptions& o);

/// Write the deck into `dir` (created if absent). Refuses, with config::InputError, to write
/// into a directory that already holds any of the deck's files (nothing a user owns is
/// clobbered); on an I/O failure nothing partial is left under the deck's names.
void write_lammps_deck(const LammpsDeck& deck, const std::filesystem::path& dir);

/// The names of the deck's input and output files, shared by the deck and its readers.
inline constexpr const char* kLammpsInputName = "in.shear";
inline constexpr const char* kLammpsDataName = "data.shear";
inline constexpr const char* kLammpsDumpName = "dump.shear";
inline constexpr const char* kLammpsProfileName = "profiles.txt";
inline constexpr const char* kLammpsSeriesName = "series.txt";
inline constexpr const char* kLammpsResumeName = "in.resume";
inline constexpr const char* kLammpsResumeScriptName = "resume.sh";
/// LAMMPS writes `restart.STEP` every dem.checkpoint_interval of shear (STEP from the start of
/// shear); in.resume reads one back, and shear_start.lmp holds the bed height h_s at the start
/// of shear, which the shear's wall motion and overburden profile need.
inline constexpr const char* kLammpsRestartPrefix = "restart.";
inline constexpr const char* kLammpsShearStartName = "shear_start.lmp";

}  // namespace segmix::dem
