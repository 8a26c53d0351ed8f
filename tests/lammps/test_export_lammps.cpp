// The LAMMPS export (docs/scale.md) against segmix's own DEM, with LAMMPS itself as the client.
//
//  - Atom types: k_n = [(pi/t_c)^2 + gamma_n^2] m_bar per type pair; a pair of effective mass
//    m_eff collides with t_c' = pi / sqrt(k_n/m_eff - gamma_n^2), e' = exp(-gamma_n t_c'). Over
//    every particle pair and particle-wall contact of a polydisperse fill the deviation stays
//    within the bound the export reports, and the bound within the requested one.
//  - Head-on collision of two spheres (S-S, S-L, L-L) with the deck's own pair_coeff line in
//    LAMMPS and with segmix's engine: rebound / approach speed = e and contact time = t_c, to
//    2 % each (the first-order time-step error at dt = t_c/40; the crossings are interpolated
//    between steps), and the two engines within 0.5 % of each other.
//  - The data file holds segmix's fill as LAMMPS reads it (positions to 1e-15 relative).
//  - A short exported shear-cell run (219 particles, one rank) against segmix's run of the same
//    case: the mean top-wall pressure of each is P within the wall's momentum balance plus the
//    sampling error (bounds below), and the time-averaged velocity profiles agree bin by bin.
//  - A run stopped between two restart files continues through resume.sh: the outputs come
//    back as one run (every frame and series row once, in step order, the rows before the
//    restart's step untouched), the state at the restart's step is the stopped run's (wall
//    height to 1e-10), and the resumed span's mean wall pressure is the stopped run's within
//    the sampling and momentum bounds of the shear test below.
//  - The command line: the deck is written once, never over an existing one (exit 2).
//  - A bed that does not settle within dem.settle_max_time stops the deck with status 3.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <regex>
#include <sstream>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include "segmix/config/case_reader.hpp"
#include "segmix/config/input_error.hpp"
#include "segmix/dem/engine.hpp"
#include "segmix/dem/export_lammps.hpp"
#include "segmix/dem/shear_cell.hpp"
#include "segmix/io/dump_reader.hpp"
#include "small_cell.hpp"

using namespace segmix;
namespace fs = std::filesystem;

namespace {

const std::string kLmp = SEGMIX_LMP;

using test_support::kSmallCell;

struct Loaded {
  config::Case c;
  dem::DemParams d;
};

Loaded load(const std::string& toml, std::vector<std::string> overrides = {}) {
  auto r1 = config::CaseReader::from_string(toml, "test", overrides);
  Loaded out{config::parse_case(r1), {}};
  auto r2 = config::CaseReader::from_string(toml, "test", overrides);
  out.d = dem::parse_dem_params(r2);
  return out;
}

fs::path fresh_dir(const std::string& name) {
  // the process id keeps concurrent runs of the suite (several checkouts) apart
  const fs::path d =
      fs::temp_directory_path() / ("segmix_lammps_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Run lmp on `input` inside `dir`; returns its exit status.
int run_lmp(const fs::path& dir, const std::string& input) {
  const std::string cmd = "cd '" + dir.string() + "' && OMP_NUM_THREADS=1 '" + kLmp + "' -in " +
                          input + " -log log.lammps > lmp.out 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

#define REQUIRE_LMP()                                                                 \
  if (kLmp.empty())                                                                   \
  GTEST_SKIP() << "lmp (Debian package lammps) is not installed: the LAMMPS runs of " \
                  "this test cannot be made"

/// Contact duration and rebound ratio from a sampled head-on collision: the zero crossings
/// of the overlap, interpolated linearly between samples.
struct Collision {
  double duration = -1.0;
  double rebound = 0.0;  // relative speed after / before
};
Collision analyse(const std::vector<double>& t, const std::vector<double>& delta,
                  const std::vector<double>& v_rel) {
  Collision c;
  double t_in = -1.0, t_out = -1.0;
  for (std::size_t k = 1; k < t.size(); ++k) {
    const double a = delta[k - 1], b = delta[k];
    if (t_in < 0.0 && a <= 0.0 && b > 0.0) t_in = t[k - 1] + (t[k] - t[k - 1]) * (-a) / (b - a);
    if (t_in >= 0.0 && t_out < 0.0 && a > 0.0 && b <= 0.0)
      t_out = t[k - 1] + (t[k] - t[k - 1]) * a / (a - b);
  }
  if (t_in >= 0.0 && t_out >= 0.0) c.duration = t_out - t_in;
  c.rebound = -v_rel.back() / v_rel.front();
  return c;
}

/// The deck's pair_coeff arguments for types (a, b).
std::string pair_coeff_of(const std::string& input, int a, int b) {
  const std::regex re("pair_coeff +" + std::to_string(a) + " +" + std::to_string(b) + " +(.*)");
  std::smatch m;
  std::istringstream in(input);
  for (std::string line; std::getline(in, line);)
    if (std::regex_match(line, m, re)) return m[1];
  return {};
}

/// The type map of the deck, as a user passes it (TYPE=SPECIES,...).
io::TypeMap type_map_of(const dem::LammpsDeck& deck) {
  io::TypeMap m;
  for (const auto& t : deck.types.bins) m.set(t.type, t.species);
  return m;
}

}  // namespace

TEST(LammpsExport, TypeBinsKeepEveryPairsCollisionTimeWithinTheStatedBound) {
  // The standard cell's polydispersity (0.1 of a 2:1 size mixture): every pair of actual
  // particles, and every particle on a wall, under its types' stiffness.
  auto [c, d] = load(kSmallCell, {"dem.collision_time=1.25e-4"});
  double fill_height = 0.0;
  const dem::Particles p = dem::fill_box(c, d, fill_height);
  for (const double tol : {0.01, 0.003}) {
    dem::LammpsExportOptions o;
    o.max_collision_time_error = tol;
    const dem::TypeMapping m = dem::map_types(p, d.law, o);
    double worst_tc = 0.0, worst_e = 0.0, wall_tc = 0.0, wall_e = 0.0;
    auto check = [&](double m_bar, double m_eff, double& tc_err, double& e_err) {
      const auto kn = dem::granular_coefficients(d.law, m_bar).kn;
      const auto out = dem::collision_with_stiffness(d.law, kn, m_eff);
      tc_err = std::max(tc_err, std::fabs(out.collision_time / d.law.collision_time - 1.0));
      e_err = std::max(e_err, std::fabs(out.restitution / d.law.restitution - 1.0));
    };
    auto wall_group_of = [&](int type) {
      for (const auto& g : m.wall_groups)
        if (type >= g.first_type && type <= g.last_type) return g;
      ADD_FAILURE() << "type " << type << " has no wall group";
      return dem::WallGroup{};
    };
    EXPECT_LE(m.wall_groups.size(), 2 * dem::kMaxWallGroupsPerSpecies);
    for (std::size_t i = 0; i < p.size(); ++i) {
      const auto& ti = m.bins[static_cast<std::size_t>(m.particle_type[i] - 1)];
      EXPECT_EQ(ti.species, p.species[i]);
      EXPECT_GE(2.0 * p.radius[i], ti.d_lo * (1 - 1e-12));
      EXPECT_LE(2.0 * p.radius[i], ti.d_hi * (1 + 1e-12));
      const dem::WallGroup wg = wall_group_of(m.particle_type[i]);
      EXPECT_EQ(wg.species, p.species[i]);
      check(wg.mass_mean, p.mass[i], wall_tc, wall_e);  // wall contact, m_eff = m_i
      for (std::size_t j = i + 1; j < p.size(); ++j) {
        const auto& tj = m.bins[static_cast<std::size_t>(m.particle_type[j] - 1)];
        check(dem::effective_mass(ti.mass_mean, tj.mass_mean),
              dem::effective_mass(p.mass[i], p.mass[j]), worst_tc, worst_e);
      }
    }
    EXPECT_LE(worst_tc, m.collision_time_error * (1 + 1e-9));
    EXPECT_LE(worst_e, m.restitution_error * (1 + 1e-9));
    EXPECT_LE(wall_tc, m.wall_collision_time_error * (1 + 1e-9));
    EXPECT_LE(wall_e, m.wall_restitution_error * (1 + 1e-9));
    // at most 14 wall groups per species over a 20 % diameter spread, a group up to two bins
    // wide (about 2.2 % in diameter): masses within about +-3.5 % of the group's mean, t_c
    // within about 2 %
    EXPECT_LT(m.wall_collision_time_error, 0.02);
    EXPECT_LE(m.collision_time_error, tol);
    // e' = exp(-gamma t_c'): its relative error is about gamma t_c = -ln e = 0.22 of t_c's
    EXPECT_NEAR(m.restitution_error / m.collision_time_error, -std::log(d.law.restitution), 0.03);
    // tighter bounds need more types
    if (tol < 0.01) {
      EXPECT_GT(m.bins.size(), 4u);
    }
  }
}

TEST(LammpsExport, HeadOnCollisionsInLammpsAndSegmixGiveTheLawsRestitutionAndContactTime) {
  REQUIRE_LMP();
  // Monodisperse species (one type each), so the deck's coefficients are exact for them.
  auto [c, d] = load(kSmallCell, {"dem.polydispersity=0.0", "dem.collision_time=1.25e-4"});
  const dem::LammpsDeck deck = dem::build_lammps_deck(c, d, "test", {});
  ASSERT_EQ(deck.types.bins.size(), 2u);
  const double t_c = d.law.collision_time, e = d.law.restitution;
  const double dt = t_c / d.timestep_fraction, v0 = 0.1;
  for (const auto& [a, b] : {std::pair{1, 1}, {1, 2}, {2, 2}}) {
    const auto& ta = deck.types.bins[static_cast<std::size_t>(a - 1)];
    const auto& tb = deck.types.bins[static_cast<std::size_t>(b - 1)];
    const double ra = 0.5 * ta.d_lo, rb = 0.5 * tb.d_lo, rho = c.mixture.rho;
    const double x1 = 0.02, x2 = x1 + ra + rb + 2.0 * v0 * 5.0 * dt;  // contact after ~5 steps
    const std::string coeff = pair_coeff_of(deck.input, a, b);
    ASSERT_FALSE(coeff.empty()) << "no pair_coeff " << a << " " << b << " in the deck";

    // LAMMPS, with the deck's own pair_coeff line
    const fs::path dir = fresh_dir("collision");
    fs::create_directories(dir);
    {
      std::ofstream in(dir / "in.collision");
      in.precision(17);
      in << "units si\natom_style sphere\natom_modify map array\nboundary p p p\n"
         << "region box block 0 0.05 0 0.05 0 0.05\ncreate_box 2 box\n"
         << "create_atoms " << a << " single " << x1 << " 0.025 0.025 units box\n"
         << "create_atoms " << b << " single " << x2 << " 0.025 0.025 units box\n"
         << "set atom 1 diameter " << 2 * ra << " density " << rho << "\n"
         << "set atom 2 diameter " << 2 * rb << " density " << rho << "\n"
         << "set atom 1 vx " << v0 << "\nset atom 2 vx " << -v0 << "\n"
         << "pair_style granular\npair_coeff * * " << coeff << "\n"
         << "comm_modify vel yes\nfix integrate all nve/sphere\ntimestep " << dt << "\n"
         << "fix out all print 1 \"$(time:%.17g) $(x[2]-x[1]:%.17g) $(vx[2]-vx[1]:%.17g)\" "
         << "file trajectory.txt screen no\n"
         << "run " << static_cast<int>(4 * t_c / dt) << "\n";
    }
    ASSERT_EQ(run_lmp(dir, "in.collision"), 0) << slurp(dir / "lmp.out");
    std::vector<double> t, delta, vrel{-2.0 * v0};
    {
      std::ifstream in(dir / "trajectory.txt");
      std::string title;
      std::getline(in, title);  // "# Fix print output for fix out"
      for (double tt, dx, dv; in >> tt >> dx >> dv;) {
        t.push_back(tt);
        delta.push_back(ra + rb - dx);
        vrel.push_back(dv);
      }
    }
    const Collision lmp = analyse(t, delta, vrel);

    // segmix's engine, same particles, same dt
    dem::EngineParams ep;
    ep.law = d.law;
    ep.dt = dt;
    ep.gravity = 0.0;
    ep.length = ep.width = 0.05;
    ep.bottom_wall = ep.top_wall = false;
    ep.check_interval = 0;
    dem::Particles p;
    p.add(x1, 0.025, 0.025, ra, rho, 0, 0);
    p.add(x2, 0.025, 0.025, rb, rho, 1, 1);
    p.vx[0] = v0;
    p.vx[1] = -v0;
    dem::Engine eng(ep, std::move(p));
    std::vector<double> ts, ds, vs{-2.0 * v0};
    for (std::size_t s = 0; s < t.size(); ++s) {
      eng.step();
      const auto& q = eng.particles();
      const std::size_t i1 = q.id[0] == 0 ? 0 : 1, i2 = 1 - i1;
      ts.push_back(eng.time());
      ds.push_back(q.radius[i1] + q.radius[i2] - (q.x[i2] - q.x[i1]));
      vs.push_back(q.vx[i2] - q.vx[i1]);
    }
    const Collision seg = analyse(ts, ds, vs);

    SCOPED_TRACE("types " + std::to_string(a) + "-" + std::to_string(b));
    std::printf("types %d-%d: t_c'/t_c LAMMPS %.5f segmix %.5f; e'/e LAMMPS %.5f segmix %.5f\n", a,
                b, lmp.duration / t_c, seg.duration / t_c, lmp.rebound / e, seg.rebound / e);
    ASSERT_GT(lmp.duration, 0.0);
    ASSERT_GT(seg.duration, 0.0);
    // against the law: 2 %, the first-order error of dt = t_c/40 (e comes out ~1 % high in
    // both engines); engine against engine: 0.5 %, both integrate the same linear contact
    EXPECT_NEAR(lmp.duration / t_c, 1.0, 0.02);
    EXPECT_NEAR(seg.duration / t_c, 1.0, 0.02);
    EXPECT_NEAR(lmp.rebound / e, 1.0, 0.02);
    EXPECT_NEAR(seg.rebound / e, 1.0, 0.02);
    EXPECT_NEAR(lmp.duration / seg.duration, 1.0, 0.005);
    EXPECT_NEAR(lmp.rebound / seg.rebound, 1.0, 0.005);
  }
}

TEST(LammpsExport, DataFileHoldsSegmixsFillAsLammpsReadsIt) {
  REQUIRE_LMP();
  auto [c, d] = load(kSmallCell);
  const fs::path dir = fresh_dir("datafile");
  dem::write_lammps_deck(dem::build_lammps_deck(c, d, "test", {}), dir);
  {
    std::ofstream in(dir / "in.read");
    in << "units si\natom_style sphere\natom_modify map array\nboundary p f p\n"
       << "read_data data.shear\n"
       << "write_dump all custom initial.dump id type radius x y z vx vy vz ix iy iz "
          "modify sort id format float %.17g\n";
  }
  ASSERT_EQ(run_lmp(dir, "in.read"), 0) << slurp(dir / "lmp.out");
  const auto meta = slurp(dir / "segmix_export.json");
  const std::smatch m = [&] {
    std::smatch mm;
    std::regex_search(meta, mm, std::regex("\"type_map\": \"([^\"]*)\""));
    return mm;
  }();
  ASSERT_FALSE(m.empty());
  io::TypeMap types = io::TypeMap::parse(m[1].str(), "segmix_export.json");
  const int carrier_type =
      static_cast<int>(dem::build_lammps_deck(c, d, "test", {}).types.bins.size()) + 1;
  types.set(carrier_type, 0);  // the top wall's carrier atom
  io::DumpReader reader(dir / "initial.dump", types);
  io::DemFrame f;
  ASSERT_TRUE(reader.next(f));
  double fill_height = 0.0;
  const dem::Particles p = dem::fill_box(c, d, fill_height);
  ASSERT_EQ(f.size(), p.size() + 1);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto k = static_cast<std::size_t>(p.id[i]);  // dump sorted by id = segmix id + 1
    ASSERT_EQ(f.id[k], p.id[i] + 1);
    EXPECT_EQ(f.species[k], p.species[i]);
    EXPECT_NEAR(f.x[k], p.x[i], 1e-15 * 0.015);
    EXPECT_NEAR(f.y[k], p.y[i], 1e-15 * 0.015);
    EXPECT_NEAR(f.z[k], p.z[i], 1e-15 * 0.015);
    EXPECT_NEAR(f.radius[k], p.radius[i], 1e-15 * p.radius[i]);
  }
  EXPECT_FALSE(reader.next(f));
}

TEST(LammpsExport, ShearCellRunAgreesWithSegmixInWallPressureAndVelocityProfile) {
  REQUIRE_LMP();
  auto [c, d] = load(kSmallCell);
  const fs::path dir = fresh_dir("shear");
  const dem::LammpsDeck deck = dem::build_lammps_deck(c, d, "test", {});
  dem::write_lammps_deck(deck, dir);
  ASSERT_EQ(run_lmp(dir, dem::kLammpsInputName), 0) << slurp(dir / "lmp.out");

  // segmix's run of the same case
  dem::ShearCell cell(c, d);
  while (!cell.done()) cell.advance(1 << 20);
  const auto& sm = cell.measurements();

  const double P = c.overburden(), gdot = c.flow.shear_rate;
  const io::DemSeries series = io::read_series(dir / dem::kLammpsSeriesName);
  const auto* p_top = series.find("wall_pressure");
  const auto* wall_y = series.find("wall_y");
  ASSERT_NE(p_top, nullptr);
  ASSERT_NE(wall_y, nullptr);
  auto mean_and_error = [](const std::vector<double>& v) {
    double m = 0.0, s2 = 0.0;
    for (double x : v) m += x;
    m /= static_cast<double>(v.size());
    for (double x : v) s2 += (x - m) * (x - m);
    // samples 0.01 s apart, many wall oscillation periods: treated as independent
    return std::pair{
        m, std::sqrt(s2 / (static_cast<double>(v.size()) - 1.0) / static_cast<double>(v.size()))};
  };
  const auto [lp, lp_err] = mean_and_error(*p_top);
  const auto [sp, sp_err] = mean_and_error(sm.wall_pressure);
  // Wall momentum: mean(F) - M g = M (v_end - v_start) / T; with |dv| below 5 mm/s over
  // T = 0.2 s that is < 2.5e-2 m/s^2 * M, i.e. 0.3 % of P; plus 4 standard errors of sampling.
  std::printf("top-wall pressure / P: LAMMPS %.4f +- %.4f, segmix %.4f +- %.4f\n", lp / P,
              lp_err / P, sp / P, sp_err / P);
  EXPECT_NEAR(lp / P, 1.0, 0.003 + 4.0 * lp_err / P);
  EXPECT_NEAR(sp / P, 1.0, 0.003 + 4.0 * sp_err / P);
  EXPECT_NEAR(lp, sp, 4.0 * std::hypot(lp_err, sp_err) + 0.006 * P);
  // The bed's height at shear start: the two engines settle the same fill into different
  // packings (other integrator, other sliding rule: the deck's notes), and a bed of 219 grains
  // settles a few tenths of a millimetre higher or lower from one realisation to the next.
  // Measured on this cell (docs/scale.md, "Settled height of the test cell"): segmix minus LAMMPS
  // over the fills of seeds 1-5 is -0.01, -0.06, +0.15, -0.25, +0.21 mm (mean +0.01, standard
  // deviation 0.18 mm); segmix's scalar kernel on seed 3 is 0.08 mm above its AVX-512 kernel.
  // Bound: three of those standard deviations, 0.55 mm (0.27 d_S); a systematic offset of the
  // settled packing beyond it (a 4 % denser or looser bed) fails.
  EXPECT_NEAR(wall_y->front(), sm.wall_y.front(), 0.55e-3);

  // Velocity profiles: the average over the run's intervals in each interior bin (at least
  // d_bar from either wall). Each engine's interval means scatter by the flow's fluctuations;
  // the bound is 4 combined standard errors of the interval means plus 2 % of gdot h for the
  // engines' different settled packings.
  const io::DemProfiles lprof = io::read_chunk_profiles(dir / dem::kLammpsProfileName);
  const std::size_t nb = static_cast<std::size_t>(sm.ux.size() / sm.profile_t.size());
  ASSERT_EQ(lprof.bin_y.size(), nb);
  ASSERT_EQ(lprof.step.size(), sm.profile_t.size());
  const double h = sm.wall_y.front(), U = gdot * h, d_bar = c.mixture.d_bar();
  int compared = 0;
  for (std::size_t b = 0; b < nb; ++b) {
    const double y = lprof.bin_y[b];
    if (y < d_bar || y > h - d_bar) continue;
    std::vector<double> lu, su;
    for (std::size_t k = 0; k < lprof.step.size(); ++k) {
      lu.push_back(lprof.ux[k * nb + b]);
      su.push_back(sm.ux[k * nb + b]);
    }
    const auto [lm, le] = mean_and_error(lu);
    const auto [smn, se] = mean_and_error(su);
    SCOPED_TRACE("bin at y = " + std::to_string(y));
    std::printf(
        "bin y = %.2f mm: u/(gdot h) LAMMPS %.4f +- %.4f, segmix %.4f +- %.4f, gdot y %.4f\n",
        y * 1e3, lm / U, le / U, smn / U, se / U, gdot * y / U);
    EXPECT_NEAR(lm, smn, 4.0 * std::hypot(le, se) + 0.02 * U);
    EXPECT_NEAR(lm, gdot * y, 0.1 * U);
    ++compared;
  }
  EXPECT_EQ(compared, 4);  // bins centred at 3.75 to 8.25 mm in a 12.3 mm bed

  // the dump reader reads LAMMPS's frames of the run: one per output interval and the start
  io::DumpSource src({dir / dem::kLammpsDumpName}, type_map_of(deck), dir / dem::kLammpsSeriesName,
                     dir / dem::kLammpsProfileName, d.law.collision_time / d.timestep_fraction);
  io::DemFrame f;
  int frames = 0;
  std::size_t rising = 0;
  double fill_height = 0.0;
  const dem::Particles fill = dem::fill_box(c, d, fill_height);
  for (auto s : fill.species) rising += static_cast<std::size_t>(s);
  while (src.next(f)) {
    ASSERT_EQ(f.size(), fill.size());
    ASSERT_TRUE(f.has_images());
    std::size_t r = 0;
    for (auto s : f.species) r += static_cast<std::size_t>(s);
    EXPECT_EQ(r, rising);
    EXPECT_NEAR(f.time, 0.05 * frames, 1e-9);
    ++frames;
  }
  EXPECT_EQ(frames, 5);
  EXPECT_EQ(src.series().find("step")->size(), 21u);  // every 0.01 s of 0.2 s, and t = 0
}

TEST(LammpsExport, RunStoppedBetweenRestartFilesResumesAsOneRun) {
  REQUIRE_LMP();
  // restart files every 0.05 s of shear = 4000 steps (dt = 1.25e-5 s): at 4000 ... 16000
  auto [c, d] = load(kSmallCell, {"dem.checkpoint_interval=0.05"});
  const fs::path dir = fresh_dir("resume");
  const dem::LammpsDeck deck = dem::build_lammps_deck(c, d, "test", {});
  dem::write_lammps_deck(deck, dir);
  ASSERT_EQ(run_lmp(dir, dem::kLammpsInputName), 0) << slurp(dir / "lmp.out");
  for (const char* step : {"4000", "8000", "12000", "16000"})
    ASSERT_TRUE(fs::exists(dir / (std::string(dem::kLammpsRestartPrefix) + step))) << step;
  const io::DemSeries full = io::read_series(dir / dem::kLammpsSeriesName);
  const std::string full_text = slurp(dir / dem::kLammpsSeriesName);

  // A stop between the restarts at 8000 and 12000, after the outputs reached 16000: the
  // outputs run past the newest restart file, as they do after a wall-time limit.
  fs::remove(dir / (std::string(dem::kLammpsRestartPrefix) + "12000"));
  fs::remove(dir / (std::string(dem::kLammpsRestartPrefix) + "16000"));
  const std::string cmd = "cd '" + dir.string() + "' && OMP_NUM_THREADS=1 LMP='" + kLmp + "' sh " +
                          dem::kLammpsResumeScriptName + " > resume.out 2>&1";
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 0) << slurp(dir / "resume.out");
  EXPECT_TRUE(fs::exists(dir / (std::string(dem::kLammpsRestartPrefix) + "16000")));

  // one run: the reader (which refuses frames or rows out of order) takes every frame once
  io::DumpSource src({dir / dem::kLammpsDumpName}, type_map_of(deck), dir / dem::kLammpsSeriesName,
                     dir / dem::kLammpsProfileName, d.law.collision_time / d.timestep_fraction);
  io::DemFrame f;
  int frames = 0;
  while (src.next(f)) {
    EXPECT_NEAR(f.time, 0.05 * frames, 1e-9);
    ++frames;
  }
  EXPECT_EQ(frames, 5);
  const io::DemSeries resumed = io::read_series(dir / dem::kLammpsSeriesName);
  const auto& step = *resumed.find("step");
  ASSERT_EQ(step.size(), 21u);
  for (std::size_t k = 0; k < step.size(); ++k) EXPECT_EQ(step[k], 800.0 * static_cast<double>(k));
  // rows before the restart's step untouched (the text up to the row of step 8000)
  const std::string resumed_text = slurp(dir / dem::kLammpsSeriesName);
  const std::size_t cut = full_text.find("\n8000 ");
  ASSERT_NE(cut, std::string::npos);
  EXPECT_EQ(resumed_text.substr(0, cut), full_text.substr(0, cut));
  // the profiles: the stopped run's file keeps its blocks before 8000, the resumed run's own
  // file holds the rest
  EXPECT_EQ(io::read_chunk_profiles(dir / dem::kLammpsProfileName).step,
            std::vector<std::int64_t>({4000}));
  EXPECT_EQ(io::read_chunk_profiles(dir / (std::string(dem::kLammpsProfileName) + ".8000")).step,
            std::vector<std::int64_t>({12000, 16000}));

  // the state at the restart's step is the stopped run's
  const auto& wy_full = *full.find("wall_y");
  const auto& wy = *resumed.find("wall_y");
  EXPECT_NEAR(wy[10], wy_full[10], 1e-10 * wy_full[10]);
  // the resumed span (steps 8800 ... 16000) against the same span of the stopped run: both
  // sample the same flow; 4 combined standard errors plus twice the shear test's momentum
  // bound (0.006 P over 0.1 s)
  auto span_mean = [](const std::vector<double>& v) {
    double m = 0.0, s2 = 0.0;
    const double n = 10.0;
    for (std::size_t k = 11; k <= 20; ++k) m += v[k];
    m /= n;
    for (std::size_t k = 11; k <= 20; ++k) s2 += (v[k] - m) * (v[k] - m);
    return std::pair{m, std::sqrt(s2 / (n - 1.0) / n)};
  };
  const double P = c.overburden();
  const auto [pa, ea] = span_mean(*full.find("wall_pressure"));
  const auto [pb, eb] = span_mean(*resumed.find("wall_pressure"));
  std::printf(
      "wall pressure / P over the resumed span: stopped run %.4f +- %.4f, resumed %.4f "
      "+- %.4f\n",
      pa / P, ea / P, pb / P, eb / P);
  EXPECT_NEAR(pb, pa, 4.0 * std::hypot(ea, eb) + 0.012 * P);
}

TEST(LammpsExport, CommandLineWritesTheDeckOnceAndRefusesToOverwrite) {
  const fs::path dir = fresh_dir("cli");
  const fs::path case_file = dir.string() + "_case.toml";
  { std::ofstream(case_file) << kSmallCell; }
  const std::string exe = SEGMIX_EXE;
  auto run = [&](const std::string& args, std::string& err) {
    const fs::path err_file = dir.string() + ".err";
    const int rc = std::system(
        ("'" + exe + "' dem export " + args + " > /dev/null 2> '" + err_file.string() + "'")
            .c_str());
    err = slurp(err_file);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  };
  std::string err;
  ASSERT_EQ(run("--engine lammps " + case_file.string() + " " + dir.string(), err), 0) << err;
  const std::string input = slurp(dir / dem::kLammpsInputName);
  EXPECT_NE(input.find("pair_style      granular"), std::string::npos);
  // the deck carries its resolved case, which reads back as the same case
  {
    const std::string toml = slurp(dir / "segmix_case.toml");
    const Loaded a = load(kSmallCell), b = load(toml);
    EXPECT_EQ(b.c.overburden(), a.c.overburden());
    EXPECT_EQ(b.d.seed, a.d.seed);
    EXPECT_EQ(b.d.law.collision_time, a.d.law.collision_time);
    EXPECT_EQ(b.c.run.t_end, a.c.run.t_end);
  }
  EXPECT_EQ(run("--engine lammps " + case_file.string() + " " + dir.string(), err), 2);
  EXPECT_EQ(err, "segmix: error: " + dir.string() +
                     ": already holds data.shear; choose an empty directory (an export never "
                     "overwrites)\n");
  EXPECT_EQ(slurp(dir / dem::kLammpsInputName), input);  // untouched
  EXPECT_EQ(run("--engine gromacs " + case_file.string() + " " + dir.string() + "_2", err), 2);
  EXPECT_EQ(err, "segmix: error: --engine: unknown engine \"gromacs\" (known: lammps)\n");
  EXPECT_FALSE(fs::exists(dir.string() + "_2"));
  // a gain the explicit drag cannot take
  EXPECT_EQ(
      run("--engine lammps " + case_file.string() + " " + dir.string() + "_3 --set dem.gain=400",
          err),
      2);
  EXPECT_NE(err.find("dem.gain: the stabilising drag would have A dt / m ="), std::string::npos)
      << err;
  EXPECT_FALSE(fs::exists(dir.string() + "_3"));
  // rough walls: the deck has flat walls only
  EXPECT_EQ(run("--engine lammps " + case_file.string() + " " + dir.string() +
                    "_5 --set dem.wall_roughness=grains",
                err),
            2);
  EXPECT_EQ(err, "segmix: error: " + case_file.string() +
                     ": dem.wall_roughness: is \"grains\": the LAMMPS deck has flat walls only "
                     "(the glued wall grains are not exported); use \"flat\"\n");
  EXPECT_FALSE(fs::exists(dir.string() + "_5"));
  // An export into the same folder at the same time: its deck files are locked (here: held by
  // this process, as the first export would), and the second one stops without writing.
  const fs::path busy = dir.string() + "_4";
  fs::create_directory(busy);
  const fs::path lock = busy / (std::string(dem::kLammpsDataName) + ".lock");
  const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  const std::string pid = std::to_string(::getpid());
  ASSERT_EQ(::write(fd, pid.data(), pid.size()), static_cast<ssize_t>(pid.size()));
  ASSERT_EQ(::flock(fd, LOCK_EX), 0);
  EXPECT_EQ(run("--engine lammps " + case_file.string() + " " + busy.string(), err), 2);
  const std::string data = (busy / dem::kLammpsDataName).string();
  EXPECT_EQ(err, "segmix: error: " + busy.string() + ": " + data + ": output " + data +
                     " is in use by process " + pid + "\n");
  ::close(fd);
  EXPECT_FALSE(fs::exists(busy / dem::kLammpsInputName));
  EXPECT_FALSE(fs::exists(busy / dem::kLammpsDataName));
}

TEST(LammpsExport, DeckStopsWithStatus3WhenTheBedDoesNotSettleInTime) {
  REQUIRE_LMP();
  // 0.06 s: past stage 1's minimum of 0.05 s, far too short for the bed to come to rest
  auto [c, d] = load(kSmallCell, {"dem.settle_max_time=0.06"});
  const fs::path dir = fresh_dir("unsettled");
  dem::write_lammps_deck(dem::build_lammps_deck(c, d, "test", {}), dir);
  EXPECT_EQ(run_lmp(dir, dem::kLammpsInputName), 3);
  EXPECT_NE(slurp(dir / "lmp.out")
                .find("segmix deck: the bed did not settle within dem.settle_max_time = 0.06 s"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir / dem::kLammpsDumpName));  // no sheared output
}
