// The LAMMPS deck of the shear cell (include/segmix/dem/export_lammps.hpp; docs/scale.md).
//
//   contact (every type pair I, J):  hooke k_n = [(pi/t_c)^2 + gamma_n^2] m_bar_IJ,
//     mass_velocity eta_n0 = 2 gamma_n, linear_history k_t = 2/7 k_n, x_gamma_t = 2/7, mu
//   walls: the same law per type with m_eff = m_bar_I; bottom `fix wall/gran` yplane at y = 0;
//     top `fix wall/gran/region` on a plane whose height is the y of a carrier atom of mass
//     M = P l w / g, integrated by `fix nve` under F = F_particles - M g (a drag while settling)
//   stabilising force: F_x = k_A P(y) d_i^2/(gdot d_bar) (gdot y - u_x),
//     P(y) = P + rho_B g (h_s - y), rho_B = (particle mass) / (l w h_s)
//   settling: (1) wall held at the fill height until calm and t >= 0.05 s; (2) wall placed on
//     the highest particle, released with a drag on its vertical motion, until calm 0.02 s
//     after release; then shear from u_x = gdot y, omega_z = -gdot/2 (as segmix's shear cell)
#include "segmix/dem/export_lammps.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <system_error>

#include "segmix/config/input_error.hpp"
#include "segmix/dem/shear_cell.hpp"
#include "segmix/io/dump_reader.hpp"
#include "segmix/io/output_guard.hpp"

namespace segmix::dem {

namespace {

/// 1/s, the drag rate on the top wall while it settles onto the bed: segmix's shear cell uses
/// the same value (docs/dem.md, settling).
constexpr double kSettleWallDrag = 200.0;
/// s, the settling stages' minimum durations in segmix's shear cell.
constexpr double kStage1MinTime = 0.05, kStage2MinTime = 0.02;
/// s, the interval of the settling checks in segmix's shear cell.
constexpr double kSettleCheckInterval = 0.01;
/// -, the largest A dt / m the explicit stabilising drag of `fix addforce` is allowed: an
/// explicit drag decays as (1 - A dt/m) per step, which oscillates beyond 1 and diverges
/// beyond 2 (segmix takes it implicitly and has no such limit).
constexpr double kMaxExplicitDrag = 1.0;

double sphere_volume(double d) { return std::numbers::pi / 6.0 * d * d * d; }

std::int64_t steps_for(double seconds, double dt) {
  return std::max<std::int64_t>(1, std::llround(seconds / dt));
}

/// Number formatting that round-trips every double (the data file must hold segmix's fill).
std::string num(double v) { return fmt::format("{:.17g}", v); }
/// The processor grid of both decks: the ranks split the box in x and z only.
constexpr const char* kNoSplitInY = "processors      * 1 *";
/// Six significant digits, for the README.
std::string readable(double v) { return fmt::format("{:.6g}", v); }

/// |t_c'/t_c - 1| and |e'/e - 1| for a contact of effective mass m under the stiffness of
/// m_bar.
std::pair<double, double> deviation(const ContactLaw& law, double m_bar, double m) {
  const auto out = collision_with_stiffness(law, granular_coefficients(law, m_bar).kn, m);
  return {std::fabs(out.collision_time / law.collision_time - 1.0),
          std::fabs(out.restitution / law.restitution - 1.0)};
}

std::string coefficient_args(const GranularCoefficients& g) {
  return fmt::format("hooke {} {} damping mass_velocity tangential linear_history {} {} {}",
                     num(g.kn), num(g.eta_n0), num(g.kt), num(g.xgammat), num(g.mu));
}

}  // namespace

GranularCoefficients granular_coefficients(const ContactLaw& law, double m_eff) {
  const ContactCoefficients c = make_coefficients(law);
  GranularCoefficients g;
  g.kn = c.kn_per_mass * m_eff;
  g.eta_n0 = c.two_gamma_n;
  g.kt = c.kt_per_mass * m_eff;
  // LAMMPS's tangential damping is x_gamma_t times the normal one: 2 gamma_t / (2 gamma_n)
  g.xgammat = c.two_gamma_t / c.two_gamma_n;
  g.mu = c.mu;
  return g;
}

CollisionOutcome collision_with_stiffness(const ContactLaw& law, double kn, double m_eff) {
  const double gamma = normal_damping_rate(law);
  const double omega_d = std::sqrt(kn / m_eff - gamma * gamma);
  CollisionOutcome o;
  o.collision_time = std::numbers::pi / omega_d;
  o.restitution = std::exp(-gamma * o.collision_time);
  return o;
}

namespace {

/// Wall groups: consecutive types of one species merged into at most kMaxWallGroupsPerSpecies
/// groups (each wall fix needs a LAMMPS group, and LAMMPS allows 32), with the wall bound
/// (m_eff = the particle's mass, stiffness from the group's mean mass).
void add_wall_groups(TypeMapping& m, const ContactLaw& law) {
  for (int s = 0; s < 2; ++s) {
    std::vector<const TypeBin*> of;
    for (const auto& t : m.bins)
      if (t.species == s) of.push_back(&t);
    if (of.empty()) continue;
    const std::size_t groups = std::min<std::size_t>(of.size(), kMaxWallGroupsPerSpecies);
    for (std::size_t g = 0; g < groups; ++g) {
      const std::size_t lo = g * of.size() / groups, hi = (g + 1) * of.size() / groups;
      WallGroup w;
      w.species = s;
      w.first_type = of[lo]->type;
      w.last_type = of[hi - 1]->type;
      w.mass_min = std::numeric_limits<double>::max();
      std::size_t count = 0;
      for (std::size_t k = lo; k < hi; ++k) {
        w.mass_mean += of[k]->mass_mean * static_cast<double>(of[k]->count);
        count += of[k]->count;
        w.mass_min = std::min(w.mass_min, of[k]->mass_min);
        w.mass_max = std::max(w.mass_max, of[k]->mass_max);
      }
      w.mass_mean /= static_cast<double>(count);
      for (const double me : {w.mass_min, w.mass_max}) {
        const auto [dt, de] = deviation(law, w.mass_mean, me);
        m.wall_collision_time_error = std::max(m.wall_collision_time_error, dt);
        m.wall_restitution_error = std::max(m.wall_restitution_error, de);
      }
      m.wall_groups.push_back(w);
    }
  }
}

}  // namespace

TypeMapping map_types(const Particles& p, const ContactLaw& law, const LammpsExportOptions& o) {
  const std::size_t n = p.size();
  std::array<double, 2> d_lo{std::numeric_limits<double>::max(),
                             std::numeric_limits<double>::max()};
  std::array<double, 2> d_hi{0.0, 0.0};
  std::array<bool, 2> present{false, false};
  for (std::size_t i = 0; i < n; ++i) {
    const auto s = static_cast<std::size_t>(p.species[i]);
    d_lo[s] = std::min(d_lo[s], 2.0 * p.radius[i]);
    d_hi[s] = std::max(d_hi[s], 2.0 * p.radius[i]);
    present[s] = true;
  }
  for (int bins = 1; bins <= o.max_types_per_species; ++bins) {
    TypeMapping m;
    m.particle_type.resize(n);
    // bins of each present species, in type order: species 0 first
    std::array<int, 2> first_type{1, 1};
    std::array<int, 2> count{0, 0};
    int next = 1;
    for (int s = 0; s < 2; ++s) {
      if (!present[static_cast<std::size_t>(s)]) continue;
      // one bin when every diameter is equal (no polydispersity)
      count[static_cast<std::size_t>(s)] =
          d_hi[static_cast<std::size_t>(s)] > d_lo[static_cast<std::size_t>(s)] ? bins : 1;
      first_type[static_cast<std::size_t>(s)] = next;
      for (int b = 0; b < count[static_cast<std::size_t>(s)]; ++b) {
        TypeBin t;
        t.type = next++;
        t.species = s;
        const double lo = d_lo[static_cast<std::size_t>(s)],
                     width = (d_hi[static_cast<std::size_t>(s)] - lo) /
                             count[static_cast<std::size_t>(s)];
        t.d_lo = lo + b * width;
        t.d_hi = b + 1 == count[static_cast<std::size_t>(s)] ? d_hi[static_cast<std::size_t>(s)]
                                                             : lo + (b + 1) * width;
        t.mass_min = std::numeric_limits<double>::max();
        m.bins.push_back(t);
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      const auto s = static_cast<std::size_t>(p.species[i]);
      const double width = (d_hi[s] - d_lo[s]) / count[s];
      int b = width > 0.0 ? static_cast<int>((2.0 * p.radius[i] - d_lo[s]) / width) : 0;
      b = std::clamp(b, 0, count[s] - 1);
      const int type_index = first_type[s] - 1 + b;  // 0-based, into m.bins
      TypeBin& t = m.bins[static_cast<std::size_t>(type_index)];
      m.particle_type[i] = t.type;
      t.mass_mean += p.mass[i];
      t.mass_min = std::min(t.mass_min, p.mass[i]);
      t.mass_max = std::max(t.mass_max, p.mass[i]);
      ++t.count;
    }
    // Drop empty bins (a narrow spread can leave some), renumbering the types.
    std::vector<TypeBin> kept;
    std::vector<int> new_type(m.bins.size() + 1, 0);
    for (auto& t : m.bins) {
      if (t.count == 0) continue;
      t.mass_mean /= static_cast<double>(t.count);
      new_type[static_cast<std::size_t>(t.type)] = static_cast<int>(kept.size()) + 1;
      t.type = static_cast<int>(kept.size()) + 1;
      kept.push_back(t);
    }
    m.bins = std::move(kept);
    for (auto& ty : m.particle_type) ty = new_type[static_cast<std::size_t>(ty)];
    // The bound: m_eff is increasing in both masses, so a pair of bins reaches its extremes
    // at (min, min) and (max, max).
    for (const auto& a : m.bins)
      for (const auto& b : m.bins) {
        const double bar = effective_mass(a.mass_mean, b.mass_mean);
        for (const double me :
             {effective_mass(a.mass_min, b.mass_min), effective_mass(a.mass_max, b.mass_max)}) {
          const auto [dt, de] = deviation(law, bar, me);
          m.collision_time_error = std::max(m.collision_time_error, dt);
          m.restitution_error = std::max(m.restitution_error, de);
        }
      }
    if (m.collision_time_error > o.max_collision_time_error) continue;
    add_wall_groups(m, law);
    return m;
  }
  throw config::InputError(
      "--max-tc-error", "",
      fmt::format("{} atom types per species do not bring the collision time within {} of "
                  "dem.collision_time; allow a larger error",
                  o.max_types_per_species, o.max_collision_time_error));
}

LammpsDeck build_lammps_deck(const config::Case& c, const DemParams& d,
                             const std::string& case_source, const LammpsExportOptions& o) {
  if (d.wall_roughness != WallRoughness::flat)
    throw config::InputError(case_source, "dem.wall_roughness",
                             "is \"grains\": the LAMMPS deck has flat walls only (the glued "
                             "wall grains are not exported); use \"flat\"");
  double fill_height = 0.0;
  const Particles p = fill_box(c, d, fill_height);
  const EngineParams ep = engine_params(c, d);
  const double l = ep.length, w = ep.width, g = c.flow.gravity, dt = ep.dt;
  const double area = l * w, gdot = c.flow.shear_rate, d_bar = c.mixture.d_bar();
  const double P = c.overburden();
  const double wall_mass = P * area / g;
  const std::size_t n = p.size();

  LammpsDeck deck;
  deck.particles = n;
  deck.types = map_types(p, d.law, o);
  const TypeMapping& tm = deck.types;
  const int grain_types = static_cast<int>(tm.bins.size());
  const int carrier_type = grain_types + 1;
  const auto carrier_id = static_cast<long long>(n) + 1;

  double mass_total = 0.0, d_max = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    mass_total += p.mass[i];
    d_max = std::max(d_max, 2.0 * p.radius[i]);
  }
  // Explicit drag check at the bottom, where P(y) is largest: P(0) = P + (mass) g / (l w).
  const double p_bottom = P + mass_total * g / area;
  double drag = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double A = stabilising_coefficient(d.gain, p_bottom, 2.0 * p.radius[i], gdot, d_bar);
    drag = std::max(drag, A * dt / p.mass[i]);
  }
  if (drag > kMaxExplicitDrag)
    throw config::InputError(
        case_source, "dem.gain",
        fmt::format("the stabilising drag would have A dt / m = {:.3g} at the bottom of the bed "
                    "(above {} LAMMPS's explicit `fix addforce` oscillates or diverges; segmix "
                    "takes it implicitly); lower dem.gain or raise dem.timestep_fraction",
                    drag, kMaxExplicitDrag));

  // ---- data file ----
  const double y_lo = -d_max, y_hi = fill_height + 2.0 * d_max;
  const double carrier_d = 0.1 * d_bar;
  std::string data = fmt::format(
      "segmix shear cell: case {}, dem.seed = {}, {} particles + 1 top-wall carrier\n\n"
      "{} atoms\n{} atom types\n\n{} {} xlo xhi\n{} {} ylo yhi\n{} {} zlo zhi\n\n"
      "Atoms # sphere\n\n",
      case_source, d.seed, n, n + 1, carrier_type, num(0.0), num(l), num(y_lo), num(y_hi), num(0.0),
      num(w));
  for (std::size_t i = 0; i < n; ++i) {
    const double dia = 2.0 * p.radius[i];
    data += fmt::format("{} {} {} {} {} {} {}\n", p.id[i] + 1, tm.particle_type[i], num(dia),
                        num(p.mass[i] / sphere_volume(dia)), num(p.x[i]), num(p.y[i]), num(p.z[i]));
  }
  data += fmt::format("{} {} {} {} {} {} {}\n", carrier_id, carrier_type, num(carrier_d),
                      num(wall_mass / sphere_volume(carrier_d)), num(0.5 * l), num(fill_height),
                      num(0.5 * w));

  // ---- input deck ----
  const std::int64_t check_every = steps_for(kSettleCheckInterval, dt);
  const std::int64_t settle_max_steps = steps_for(d.settle_max_time, dt);
  const std::int64_t sample_every = steps_for(d.sample_interval, dt);
  const std::int64_t output_every = std::max(sample_every, steps_for(c.run.output_interval, dt));
  const std::int64_t shear_steps = steps_for(c.run.t_end, dt);
  const double bin_width = d.bin_width > 0.0 ? d.bin_width : 0.5 * d_bar;
  const int bin_count = static_cast<int>(std::ceil(1.15 * c.flow.height / bin_width));
  const double ke_tol = d.settle_tolerance * (mass_total / static_cast<double>(n)) * g * d_bar;

  // Two decks: in.shear (fill, settle, shear) and in.resume (the shear continued from a
  // restart file). What both need (settings LAMMPS does not keep in a restart file, the
  // contact law, the walls, the measurements, the shear's forcing and outputs) is written by
  // the same lambdas into both, so the two cannot drift apart.
  std::string in, resume;
  std::string* out = &in;
  auto line = [&out](const std::string& s) {
    *out += s;
    *out += '\n';
  };
  const std::int64_t restart_every =
      std::max(output_every, steps_for(d.checkpoint_interval, dt) / output_every * output_every);

  auto settings = [&] {
    line("comm_modify     vel yes");
    line(fmt::format("timestep        {}", num(dt)));
    line(fmt::format("neighbor        {} bin", num(d.skin * d_bar)));
    line("neigh_modify    delay 0 every 1 check yes exclude group wall all");
  };
  // Contact law, gravity, walls and what is measured on them. Re-specified on resume: LAMMPS
  // restores the pair coefficients and each wall fix's contact history only when the same
  // pair style and the same fix IDs are defined again.
  auto contacts = [&] {
    line("");
    line("# Contact law: k_n from each type pair's mean effective mass (README.md, atom types).");
    line("pair_style      granular");
    line(fmt::format("pair_coeff      * * {}",
                     coefficient_args(granular_coefficients(d.law, tm.bins.front().mass_mean))));
    for (const auto& a : tm.bins)
      for (const auto& b : tm.bins)
        if (a.type <= b.type)
          line(fmt::format("pair_coeff      {} {} {}", a.type, b.type,
                           coefficient_args(granular_coefficients(
                               d.law, effective_mass(a.mass_mean, b.mass_mean)))));
    line("");
    line(fmt::format("fix             gravity grains gravity {} vector 0 -1 0", num(g)));
    line("fix             integrate grains nve/sphere");
    line("");
    line("# Walls: flat frictional planes, one fix per wall group of types (k_n from the group's");
    line("# mean mass; README.md, atom types).");
    line(fmt::format("variable        wall_y equal y[{}]", carrier_id));
    line("variable        wall_x equal 0.0");
    line(
        "region          top_wall plane 0.0 0.0 0.0 0.0 -1.0 0.0 side in move v_wall_x v_wall_y "
        "NULL units box");
    std::string bottom_sum, top_sum;
    for (std::size_t k = 0; k < tm.wall_groups.size(); ++k) {
      const WallGroup& wg = tm.wall_groups[k];
      const std::string args = coefficient_args(granular_coefficients(d.law, wg.mass_mean));
      line(fmt::format("group           w{} type {}:{}", k + 1, wg.first_type, wg.last_type));
      line(
          fmt::format("fix             bottom{} w{} wall/gran granular {} yplane 0.0 NULL contacts",
                      k + 1, k + 1, args));
      line(
          fmt::format("fix             top{} w{} wall/gran/region granular {} region top_wall "
                      "contacts",
                      k + 1, k + 1, args));
      bottom_sum += fmt::format("{}f_bottom{}[3]", bottom_sum.empty() ? "" : " ", k + 1);
      top_sum += fmt::format("{}f_top{}[3]", top_sum.empty() ? "" : " ", k + 1);
    }
    line(fmt::format("compute         bottom_f grains reduce sum {}", bottom_sum));
    line(fmt::format("compute         top_f grains reduce sum {}", top_sum));
    std::string bottom_expr, top_expr;
    for (std::size_t k = 1; k <= tm.wall_groups.size(); ++k) {
      bottom_expr += fmt::format("{}c_bottom_f[{}]", k > 1 ? "+" : "", k);
      top_expr += fmt::format("{}c_top_f[{}]", k > 1 ? "+" : "", k);
    }
    line(
        "# force of the particles on each wall, N (upward on the top wall, downward on the "
        "bottom)");
    line(fmt::format("variable        F_bottom equal {}", bottom_expr));
    line(fmt::format("variable        F_top equal -({})", top_expr));
    line(fmt::format("variable        p_top equal v_F_top/{}", num(area)));
    line(fmt::format("variable        p_bottom equal v_F_bottom/{}", num(area)));
    line("");
    line("# Settling (README.md): calm = kinetic energy per particle below segmix's tolerance.");
    line("compute         ke grains ke");
    line(fmt::format("variable        ke_per_particle equal (c_ke+0.5*{}*vy[{}]^2)/{}",
                     num(wall_mass), carrier_id, n));
    line(fmt::format("variable        calm equal v_ke_per_particle<{}", num(ke_tol)));
    line("compute         radius grains property/atom radius");
    line("variable        top_of_particle atom y+c_radius");
    line("compute         bed_top grains reduce max v_top_of_particle");
    line("thermo_style    custom step time c_ke v_wall_y v_p_top v_p_bottom c_bed_top");
  };
  // The top wall free in y under the particles' force minus its weight, with a drag of rate
  // v_wall_drag on its vertical motion (settling only).
  auto wall_motion = [&] {
    line(fmt::format("variable        F_wall equal v_F_top-{}-v_wall_drag*{}*vy[{}]",
                     num(wall_mass * g), num(wall_mass), carrier_id));
    line("fix             wall_motion wall nve");
    line("fix             wall_force wall addforce 0.0 v_F_wall 0.0");
  };
  // The shear's forcing (h_s defined before) and its outputs; `resumed` appends to the
  // outputs of the interrupted run instead of starting them.
  auto shear = [&](bool resumed) {
    line(fmt::format("variable        wall_x equal {}*v_h_s*step*{}", num(gdot), num(dt)));
    line(fmt::format("variable        rho_B_g equal {}/v_h_s", num(mass_total * g / area)));
    line(fmt::format(
        "variable        F_stabilise atom {}*({}+v_rho_B_g*(v_h_s-y))*(2*c_radius)^2*({}*y-vx)",
        num(d.gain / (gdot * d_bar)), num(P), num(gdot)));
    line("fix             stabilise grains addforce v_F_stabilise 0.0 0.0");
    line("");
    line("# Outputs (README.md): frames, profiles, wall series, restart files.");
    line(fmt::format(
        "dump            frames grains custom {} {} id type radius x y z vx vy vz ix iy iz",
        output_every, kLammpsDumpName));
    line(fmt::format("dump_modify     frames sort id format float %.10g{}",
                     resumed ? " append yes" : ""));
    line(fmt::format(
        "compute         layers grains chunk/atom bin/1d y 0.0 {} bound y 0.0 {} units box",
        num(bin_width), num(bin_width * bin_count)));
    line("variable        volume atom 4.0/3.0*PI*c_radius^3");
    // species 1 (rising) are the types of the rising bins
    std::string rising;
    for (const auto& t : tm.bins)
      if (t.species == 1) rising += fmt::format("{}(type=={})", rising.empty() ? "" : "+", t.type);
    line(fmt::format("variable        volume_rising atom v_volume*({})",
                     rising.empty() ? "0" : rising));
    line("variable        momentum_x atom mass*vx");
    // fix ave/chunk cannot append (this LAMMPS): a resumed run's blocks go to a file of its own.
    const std::string profiles =
        resumed ? fmt::format("{}.$(step)", kLammpsProfileName) : std::string(kLammpsProfileName);
    line(fmt::format(
        "fix             profiles grains ave/chunk {} {} {} layers v_volume_rising v_volume mass "
        "v_momentum_x norm all file {}",
        sample_every, output_every / sample_every, output_every, profiles));
    line(fmt::format("variable        t equal step*{}", num(dt)));
    line(
        fmt::format("fix             series all print {} \"$(step) $(v_t:%.10g) $(v_wall_y:%.12g) "
                    "$(v_p_top:%.10g) $(v_p_bottom:%.10g)\" {} {} screen no title \"# step t "
                    "wall_y wall_pressure bottom_pressure\"",
                    sample_every, resumed ? "append" : "file", kLammpsSeriesName));
    line(fmt::format("restart         {} {}*", restart_every, kLammpsRestartPrefix));
    line(fmt::format("thermo          {}", output_every));
    line(fmt::format("run             {} upto", shear_steps));
  };

  line("# segmix shear cell for LAMMPS, written by `segmix dem export --engine lammps`.");
  line(fmt::format("# Case {}; {} particles; README.md lists every deviation from segmix.",
                   case_source, n));
  line("# Run: mpirun -n N lmp -in in.shear  (continue an interrupted run: sh resume.sh N)");
  line("units           si");
  line("atom_style      sphere");
  line("atom_modify     map array");
  line("dimension       3");
  line("boundary        p f p");
  // The settled bed fills the bottom of a box made tall enough for the loose fill: a split in
  // y (LAMMPS's default grid may choose one) would leave the upper ranks empty.
  line(kNoSplitInY);
  line(fmt::format("read_data       {}", kLammpsDataName));
  line(fmt::format("group           grains type 1:{}", grain_types));
  line(fmt::format("group           wall type {}", carrier_type));
  settings();
  contacts();
  line(fmt::format("thermo          {}", check_every));
  // A settling stage: run until `done` (checked every 0.01 s, as segmix) or the time limit,
  // which stops the deck with exit status 3 as segmix does.
  const std::string not_settled = fmt::format(
      "if \"$(time) >= {}\" then \"print 'segmix deck: the bed did not settle within "
      "dem.settle_max_time = {} s'\" \"quit 3\"",
      num(d.settle_max_time - 0.5 * dt), readable(d.settle_max_time));
  auto settle_until = [&](const std::string& stage, const std::string& done) {
    line(fmt::format("variable        {}_done equal {}", stage, done));
    line(fmt::format("fix             {} all halt {} v_{}_done > 0.5 error continue", stage,
                     check_every, stage));
    line(fmt::format("run             {} upto", settle_max_steps));
    line(fmt::format("unfix           {}", stage));
    line(not_settled);
  };
  settle_until("settle1", fmt::format("(time>={})*v_calm", num(kStage1MinTime)));
  line("# stage 2: the wall at rest on the highest particle, released with a drag");
  line(fmt::format("set             atom {} y $(c_bed_top) vx 0.0 vy 0.0 vz 0.0", carrier_id));
  line(fmt::format("variable        wall_drag equal {}", num(kSettleWallDrag)));
  wall_motion();
  line("variable        release_time equal $(time)");
  settle_until("settle2", fmt::format("(time>=v_release_time+{})*v_calm", num(kStage2MinTime)));
  line(
      fmt::format("print           \"settled: time $(time) s, wall height $(v_wall_y) m, "
                  "bottom-wall pressure $(v_p_bottom) Pa (expected {} Pa)\"",
                  num(p_bottom)));
  line("");
  line("# Shear: the step count restarts at 0, so the outputs' steps are sheared steps.");
  line("variable        wall_drag equal 0.0");
  line("variable        h_s equal $(v_wall_y)");
  line(fmt::format("print           \"variable h_s equal $(v_h_s:%.17g)\" file {} screen no",
                   kLammpsShearStartName));
  line("reset_timestep  0");
  line(fmt::format("variable        u_start atom {}*y", num(gdot)));
  line("velocity        grains set v_u_start 0.0 0.0");
  line(fmt::format("set             group grains omega 0.0 0.0 {}", num(-0.5 * gdot)));
  shear(false);

  out = &resume;
  line("# The shear of in.shear continued from a restart file, written by `segmix dem export");
  line("# --engine lammps`. Run it through resume.sh, which first drops what the interrupted");
  line("# run wrote after the restart's step (this deck writes those steps again).");
  line(fmt::format("variable        restart_file index {}*", kLammpsRestartPrefix));
  line(kNoSplitInY);
  line("read_restart    ${restart_file}");
  settings();
  contacts();
  line(fmt::format("include         {}", kLammpsShearStartName));
  line("variable        wall_drag equal 0.0");
  wall_motion();
  shear(true);

  deck.input = std::move(in);
  deck.resume = std::move(resume);
  // POSIX sh and awk only: what a cluster node has.
  deck.resume_script = fmt::format(
      R"sh(#!/bin/sh
# Continue an interrupted shear from its newest restart file:
#   sh resume.sh        one process (lmp)
#   sh resume.sh N      N MPI ranks (mpirun -n N lmp; MPIRUN=srun or another launcher taking -n)
# LMP names the LAMMPS executable (default lmp). The interrupted run wrote frames, series rows
# and profile blocks past that restart's step; they are dropped first (the resumed run writes
# those steps again), so the outputs stay one run in step order, as segmix compare reads them.
set -eu
cd "$(dirname "$0")"
step=$(ls {prefix}* 2>/dev/null | sed 's/^{prefix}//' | grep -E '^[0-9]+$' | sort -n | tail -n 1)
if [ -z "$step" ]; then
  echo "resume.sh: no {prefix}STEP file in $(pwd): start the run with lmp -in {input}" >&2
  exit 2
fi
echo "resume.sh: continuing from {prefix}$step (sheared step $step)"
trim() {{  # trim FILE AWK-PROGRAM: keep what the program prints, atomically
  [ -f "$1" ] || return 0
  awk -v s="$step" "$2" "$1" > "$1.trim" && mv "$1.trim" "$1"
}}
# dump frames: 'ITEM: TIMESTEP' then the step; a frame is kept when its step is below s
trim {dump} '/^ITEM: TIMESTEP/ {{ getline st; keep = (st + 0 < s + 0); if (keep) print; if (keep) print st; next }} keep'
# series rows: step in column 1; the comment lines above the first row kept (fix print adds
# its title again where a resumed run starts appending: dropped, here and after the run)
series_program='/^#/ {{ if (!rows) print; next }} $1 + 0 < s + 0 {{ rows = 1; print }}'
trim {series} "$series_program"
# profile blocks: a header line 'STEP CHUNKS COUNT' (unindented) then indented chunk rows
for f in {profiles} {profiles}.*; do
  trim "$f" '/^#/ {{ print; next }} /^[0-9]/ {{ keep = ($1 + 0 < s + 0) }} keep'
done
status=0
if [ $# -ge 1 ]; then
  ${{MPIRUN:-mpirun}} -n "$1" "${{LMP:-lmp}}" -in {resume} -var restart_file "{prefix}$step" || status=$?
else
  "${{LMP:-lmp}}" -in {resume} -var restart_file "{prefix}$step" || status=$?
fi
step=999999999999999999
trim {series} "$series_program"
exit $status
)sh",
      fmt::arg("prefix", kLammpsRestartPrefix), fmt::arg("input", kLammpsInputName),
      fmt::arg("dump", kLammpsDumpName), fmt::arg("series", kLammpsSeriesName),
      fmt::arg("profiles", kLammpsProfileName), fmt::arg("resume", kLammpsResumeName));
  deck.data = std::move(data);

  // ---- metadata: what the reader needs to bring the run back ----
  nlohmann::json meta;
  meta["written_by"] = "segmix dem export --engine lammps";
  meta["case"] = case_source;
  meta["seed"] = d.seed;
  meta["particles"] = n;
  meta["dt"] = dt;
  meta["length"] = l;
  meta["width"] = w;
  meta["overburden"] = P;
  meta["top_wall_mass"] = wall_mass;
  meta["carrier_id"] = carrier_id;
  meta["bin_width"] = bin_width;
  meta["collision_time_error"] = tm.collision_time_error;
  meta["restitution_error"] = tm.restitution_error;
  meta["wall_collision_time_error"] = tm.wall_collision_time_error;
  meta["wall_restitution_error"] = tm.wall_restitution_error;
  io::TypeMap type_map;
  for (const auto& t : tm.bins) {
    meta["types"].push_back({{"type", t.type},
                             {"species", t.species},
                             {"d_lo", t.d_lo},
                             {"d_hi", t.d_hi},
                             {"mass_mean", t.mass_mean},
                             {"count", t.count}});
    type_map.set(t.type, t.species);
  }
  meta["type_map"] = type_map.to_string();
  deck.type_map = type_map.to_string();
  meta["outputs"] = {
      {"dump", kLammpsDumpName}, {"profiles", kLammpsProfileName}, {"series", kLammpsSeriesName}};
  deck.meta = meta.dump(2) + "\n";

  // ---- README ----
  const std::string mix = c.mixture.kind == config::MixtureKind::Size ? "size" : "density";
  std::string types_table;
  for (const auto& t : tm.bins)
    types_table += fmt::format("| {} | {} | {:.4f}-{:.4f} | {:.4e} | {} |\n", t.type,
                               t.species == 1 ? "rising" : "sinking", t.d_lo * 1e3, t.d_hi * 1e3,
                               t.mass_mean, t.count);
  deck.readme = fmt::format(
      R"(# segmix shear cell for LAMMPS

Written by `segmix dem export --engine lammps` from case `{case}` (dem.seed = {seed}, {mix}
mixture): {n} particles, box l = {l} m, w = {w} m, overburden P = {P} Pa, shear rate {gdot} 1/s,
{t_end} s of shear after settling, dt = {dt} s.

## Run

    mpirun -n N lmp -in {input}

(one rank: `lmp -in {input}`). LAMMPS needs the GRANULAR package (`lmp -h` lists it). The run
exits with status 3 and the message "segmix deck: the bed did not settle" when settling takes
longer than dem.settle_max_time = {settle_max} s, as segmix does.

### Restarts

During the shear LAMMPS writes a restart file `{prefix}STEP` every {restart_every} steps
(dem.checkpoint_interval = {ckpt} s of shear; STEP counts sheared steps), and at the start of
shear `{shear_start}` with the bed height h_s the shear needs. A run stopped by a wall-time
limit or a crash continues with

    sh resume.sh N            # N ranks (one process without N); MPIRUN=srun sh resume.sh N

which takes the newest `{prefix}STEP`, drops the frames, series rows and profile blocks the
stopped run wrote from STEP on, and runs `{resume}` (the same contact law, walls, forcing
and outputs, appending to `{dump}` and `{series}`; the profiles of a resumed segment go to
`{profiles}.STEP`). If the newest restart file was cut short by the stop, LAMMPS refuses it:
delete it and run resume.sh again. A resumed run is not bitwise the interrupted one (LAMMPS's
granular pair styles restart with full-step velocities), but statistically the same.

## Files

- `{data}`: segmix's own fill (same seed, same positions, diameters and densities), atom IDs
  = segmix's particle ids + 1; atom {carrier} is the top wall's carrier (below).
- `{input}`: the deck; `{resume}` and `resume.sh`: its continuation from a restart file.
- `segmix_case.toml`: the case as segmix resolved it (every key, defaults included, and
  dem.type_map the types below), which `segmix compare CASE --dem {dump}` reads the run with.
- `segmix_export.json`: the type-to-species map (`type_map`, TYPE=SPECIES, 0 sinking, 1 rising;
  here `{type_map}`, which segmix takes as `dem.type_map` when it reads the dumps back), the
  bins, dt, the box, the top-wall mass.
- Outputs of a run, all with steps counted from the start of shear (t = step dt):
  - `{dump}`: `dump custom` frames every {out_every} steps: id type radius x y z vx vy vz ix iy iz.
  - `{profiles}`: `fix ave/chunk` in y bins of width {bw} m from y = 0 ({bins} bins), each block
    the average over the samples of one output interval (every {sample_every} steps) of the
    per-particle volume of the rising species, volume, mass and x-momentum: c = column 4 /
    column 5 and u_x = column 7 / column 6 (ratios of sums, as segmix's profiles).
  - `{series}`: every {sample_every} steps: step, sheared time (s), top-wall height (m),
    top-wall pressure (force of the particles on it / (l w), Pa), bottom-wall pressure (Pa).

## Atom types

The manuscript's law gives every pair the same collision time t_c = {tc} s and restitution
e = {e} by setting k_n = [(pi/t_c)^2 + gamma_n^2] m_eff per pair. LAMMPS's `hooke` model takes
one k_n per type pair, so each species' diameters are cut into equal-width bins, one atom type
per bin, and each type pair's k_n (and k_t = 2/7 k_n) is set from the bins' mean masses; the
damping (`mass_velocity`, eta_n0 = 2 gamma_n) scales with each pair's own m_eff and is exact.
With these {types} types the worst pair of extreme masses in this fill collides with t_c within
{tce:.3g} % and e within {ee:.3g} % of the law's (bound requested: --max-tc-error =
{tol:.3g} %). Each wall fix needs a LAMMPS group (at most 32 in all), so the types of a
species share at most {maxwall} wall fixes ({walls} here), with k_n from the group's mean
mass: wall contacts hold t_c within {wtce:.3g} % and e within {wee:.3g} %.

| type | species | diameter (mm) | mean mass (kg) | particles |
|---|---|---|---|---|
{table}
## Deviations from segmix's own model

1. Atom types: per-pair stiffness from bin means (and per-wall-group stiffness for the walls),
   so t_c and e hold to the bounds above, not exactly.
2. Integrator: LAMMPS's velocity Verlet (`fix nve/sphere`), segmix's symplectic Euler; same dt.
3. Sliding: when |F_t| reaches mu |F_n| LAMMPS resets the tangential spring so that spring plus
   damping equal the Coulomb limit; segmix caps the force and truncates the spring alone to
   k_t |beta| <= mu |F_n|. The two agree while sticking.
4. Top wall: a flat `fix wall/gran/region` plane whose height is the y of a carrier atom of
   mass M = P l w / g = {M} kg (excluded from every pair interaction), integrated by `fix nve`
   under the particles' force on the wall minus M g; it moves in x at gdot h_s through the
   region's displacement. segmix integrates the same wall with symplectic Euler.
5. Stabilising force: `fix addforce` with an atom-style variable, explicit in u_x; segmix takes
   it implicitly. The export refuses cases where A dt/m exceeds {maxdrag} (here {drag:.3g}).
6. Settling: as segmix (stage 1 with the wall held at the fill height until calm and at least
   {s1} s; stage 2 with the wall placed on the highest particle, released with a drag of rate
   {drag_rate} 1/s on its vertical motion, until calm {s2} s later), with LAMMPS's `fix halt`
   checking every {check} steps; the trajectories differ from segmix's (different integrator
   and operation order), so compare statistics, not particles.
7. Profiles: LAMMPS's `fix ave/chunk` averages the samples at the ends of each interval; segmix
   also counts the sample at the start of shear in its first interval.
8. Measurements segmix derives from its own state (MSD, yR, stress profile) are not written
   by the deck; they follow from the dump frames.
)",
      fmt::arg("case", case_source), fmt::arg("seed", d.seed), fmt::arg("mix", mix),
      fmt::arg("n", n), fmt::arg("l", readable(l)), fmt::arg("w", readable(w)),
      fmt::arg("P", readable(P)), fmt::arg("gdot", readable(gdot)),
      fmt::arg("t_end", readable(c.run.t_end)), fmt::arg("dt", readable(dt)),
      fmt::arg("input", kLammpsInputName), fmt::arg("settle_max", readable(d.settle_max_time)),
      fmt::arg("prefix", kLammpsRestartPrefix), fmt::arg("restart_every", restart_every),
      fmt::arg("ckpt", readable(d.checkpoint_interval)),
      fmt::arg("shear_start", kLammpsShearStartName), fmt::arg("resume", kLammpsResumeName),
      fmt::arg("data", kLammpsDataName), fmt::arg("carrier", carrier_id),
      fmt::arg("dump", kLammpsDumpName), fmt::arg("out_every", output_every),
      fmt::arg("profiles", kLammpsProfileName), fmt::arg("bw", readable(bin_width)),
      fmt::arg("bins", bin_count), fmt::arg("sample_every", sample_every),
      fmt::arg("series", kLammpsSeriesName), fmt::arg("tc", readable(d.law.collision_time)),
      fmt::arg("e", readable(d.law.restitution)), fmt::arg("types", grain_types),
      fmt::arg("tce", 100.0 * tm.collision_time_error),
      fmt::arg("ee", 100.0 * tm.restitution_error),
      fmt::arg("tol", 100.0 * o.max_collision_time_error),
      fmt::arg("type_map", type_map.to_string()), fmt::arg("maxwall", kMaxWallGroupsPerSpecies),
      fmt::arg("walls", tm.wall_groups.size()),
      fmt::arg("wtce", 100.0 * tm.wall_collision_time_error),
      fmt::arg("wee", 100.0 * tm.wall_restitution_error), fmt::arg("table", types_table),
      fmt::arg("M", readable(wall_mass)), fmt::arg("maxdrag", kMaxExplicitDrag),
      fmt::arg("drag", drag), fmt::arg("s1", kStage1MinTime), fmt::arg("s2", kStage2MinTime),
      fmt::arg("drag_rate", kSettleWallDrag), fmt::arg("check", check_every));
  return deck;
}

void write_lammps_deck(const LammpsDeck& deck, const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  const std::vector<std::pair<std::string, const std::string*>> files = {
      {kLammpsDataName, &deck.data},
      {kLammpsInputName, &deck.input},
      {kLammpsResumeName, &deck.resume},
      {kLammpsResumeScriptName, &deck.resume_script},
      {"README.md", &deck.readme},
      {"segmix_export.json", &deck.meta},
      {"segmix_case.toml", &deck.resolved_case}};
  // Outputs of an earlier run in the directory would be mixed with the new one's.
  for (const char* out :
       {kLammpsDumpName, kLammpsProfileName, kLammpsSeriesName, kLammpsShearStartName})
    if (fs::exists(dir / out))
      throw config::InputError(dir.string(), "",
                               fmt::format("already holds {} of an earlier run; choose an empty "
                                           "directory",
                                           out));
  // ... and so would its restart files, which resume.sh would continue from.
  std::error_code scan_error;
  if (fs::is_directory(dir, scan_error))
    for (const auto& entry : fs::directory_iterator(dir, scan_error))
      if (entry.path().filename().string().starts_with(kLammpsRestartPrefix))
        throw config::InputError(dir.string(), "",
                                 fmt::format("already holds {} of an earlier run; choose an "
                                             "empty directory",
                                             entry.path().filename().string()));
  auto refuse_existing_deck = [&] {
    for (const auto& [name, text] : files)
      if (fs::exists(dir / name))
        throw config::InputError(dir.string(), "",
                                 fmt::format("already holds {}; choose an empty directory (an "
                                             "export never overwrites)",
                                             name));
  };
  refuse_existing_deck();
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw config::InputError(dir.string(), "", "cannot create the directory");
  // Each deck file locked (io/output_guard.hpp) until the deck is written: a second export into
  // DIR at the same time stops here instead of mixing its files with this one's. The checks
  // above run again under the lock, for an export that finished in between.
  io::OutputGuard guard;
  for (const auto& [name, text] : files)
    if (!text->empty()) guard.output(dir / name, dir.string());
  guard.check_and_lock();
  refuse_existing_deck();
  // Each file is written under a temporary name and renamed, so a failed export leaves no
  // half-written deck under the names LAMMPS reads.
  std::vector<fs::path> written;
  for (const auto& [name, text] : files) {
    if (text->empty()) continue;
    const fs::path tmp = dir / (name + ".tmp");
    std::ofstream out(tmp, std::ios::binary);
    out << *text;
    out.close();
    if (!out) {
      fs::remove(tmp, ec);
      for (const auto& w : written) fs::remove(w, ec);
      throw std::runtime_error(fmt::format("cannot write {}", tmp.string()));
    }
    if (name == kLammpsResumeScriptName)
      fs::permissions(tmp, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                      fs::perm_options::add, ec);
    fs::rename(tmp, dir / name);
    written.push_back(dir / name);
  }
}

}  // namespace segmix::dem
