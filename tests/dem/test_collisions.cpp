// Textbook checks of the engine (docs/dem.md section 1) with the manuscript's law
// (t_c = 1.25e-4 s, e = 0.8, mu = 0.4, dt = t_c/40):
//  - head-on collision of two unequal spheres: restitution e and duration t_c (2 %), because
//    k_n uses the pair's m_eff;
//  - sphere-wall collision: the same;
//  - oblique impact in the sliding regime: tangential impulse = mu x normal impulse;
//  - sphere sliding on the wall: rolls at 5/7 of its initial speed (solid sphere, I = 2/5 m r^2);
//  - a contact across the periodic x or z boundary equals the same contact inside the box;
//  - the contacts' relative overlaps delta / min(r_i, r_j), as reported and as checked;
//  - linear momentum is conserved to round-off in a wall-free periodic box;
//  - the trajectory is bitwise independent of the thread count;
//  - the neighbour list is rebuilt one step after the trigger distance (0.4 skin), and a
//    particle beyond 0.5 skin by then stops the run;
//  - time-step study: e and t_c converge at first order as dt = t_c/n is refined.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "../support/convergence.hpp"
#include "segmix/dem/engine.hpp"

using namespace segmix::dem;

namespace {

EngineParams free_space(double box = 0.05) {
  EngineParams p;
  p.gravity = 0.0;
  p.length = box;
  p.width = box;
  p.bottom_wall = false;
  p.top_wall = false;
  p.check_interval = 0;
  return p;
}

double overlap(const Engine& e) {
  const Particles& p = e.particles();
  const double dx = e.wrap_dx(p.x[0] - p.x[1]);
  const double dy = p.y[0] - p.y[1];
  const double dz = e.wrap_dz(p.z[0] - p.z[1]);
  return p.radius[0] + p.radius[1] - std::sqrt(dx * dx + dy * dy + dz * dz);
}

/// Contact duration from the overlap history: the zero crossings of delta(t) are located by
/// linear interpolation between steps (counting steps alone would resolve only t_c/40).
struct ContactClock {
  double t_in = -1.0, t_out = -1.0, prev_delta = 0.0, prev_t = 0.0;
  bool done() const { return t_out >= 0.0; }
  void sample(double t, double delta) {
    if (t_in < 0.0 && delta > 0.0 && prev_t > 0.0)
      t_in = prev_t + (t - prev_t) * (-prev_delta) / (delta - prev_delta);
    else if (t_in >= 0.0 && t_out < 0.0 && delta <= 0.0)
      t_out = prev_t + (t - prev_t) * prev_delta / (prev_delta - delta);
    prev_delta = delta;
    prev_t = t;
  }
  double duration() const { return t_out - t_in; }
};

std::size_t index_of(const Particles& p, int ident) {
  for (std::size_t k = 0; k < p.size(); ++k)
    if (p.id[k] == ident) return k;
  return p.size();
}

}  // namespace

TEST(DemCollision, HeadOnUnequalSpheresGiveRestitutionAndContactTime) {
  // Different sizes AND densities: m_eff differs from either mass, t_c and e must not.
  for (const double v0 : {0.05, 0.5}) {
    Particles p;
    p.add(0.020, 0.020, 0.025, 1.0e-3, 2500.0, 0, 0);
    p.add(0.0232, 0.020, 0.025, 2.0e-3, 7500.0, 1, 1);
    p.vx[0] = v0;
    p.vx[1] = -v0;
    Engine e(free_space(), std::move(p));
    ContactClock clock;
    for (int s = 0; s < 4000 && !clock.done(); ++s) {
      e.step();
      clock.sample(e.time(), overlap(e));
    }
    ASSERT_TRUE(clock.done());
    const Particles& q = e.particles();
    const std::size_t a = index_of(q, 0), b = index_of(q, 1);
    const double restitution = (q.vx[b] - q.vx[a]) / (2.0 * v0);
    EXPECT_NEAR(restitution, 0.8, 0.8 * 0.02) << "v0 = " << v0;
    EXPECT_NEAR(clock.duration(), 1.25e-4, 0.02 * 1.25e-4) << "v0 = " << v0;
  }
}

TEST(DemCollision, SphereWallGivesRestitutionAndContactTime) {
  EngineParams prm = free_space();
  prm.bottom_wall = true;
  Particles p;
  p.add(0.02, 1.05e-3, 0.02, 1.0e-3, 2500.0, 0, 0);
  p.vy[0] = -0.3;
  Engine e(prm, std::move(p));
  ContactClock clock;
  for (int s = 0; s < 4000 && !clock.done(); ++s) {
    e.step();
    clock.sample(e.time(), e.particles().radius[0] - e.particles().y[0]);
  }
  ASSERT_TRUE(clock.done());
  EXPECT_NEAR(e.particles().vy[0] / 0.3, 0.8, 0.8 * 0.02);
  EXPECT_NEAR(clock.duration(), 1.25e-4, 0.02 * 1.25e-4);
}

TEST(DemCollision, ObliqueSlidingImpactImpulseRatioIsMu) {
  // v_t / v_n = 5 is far beyond the sticking limit (7/2) mu (1 + e) = 2.5: sliding throughout.
  EngineParams prm = free_space();
  prm.bottom_wall = true;
  Particles p;
  p.add(0.02, 1.01e-3, 0.02, 1.0e-3, 2500.0, 0, 0);
  const double vn = 0.2, vt = 1.0;
  p.vy[0] = -vn;
  p.vx[0] = vt;
  Engine e(prm, std::move(p));
  bool touched = false;
  for (int s = 0; s < 4000; ++s) {
    e.step();
    const bool in_contact = e.particles().y[0] < e.particles().radius[0];
    if (in_contact)
      touched = true;
    else if (touched)
      break;
  }
  ASSERT_TRUE(touched);
  const double jn = e.particles().vy[0] + vn;  // per unit mass
  const double jt = vt - e.particles().vx[0];
  EXPECT_NEAR(jt / jn, 0.4, 0.4 * 0.02);
  // Angular impulse: I dw = r J_t, so w r = (5/2) J_t / m.
  EXPECT_NEAR(-e.particles().wz[0] * 1.0e-3, 2.5 * jt, 1e-6 * jt);
}

TEST(DemCollision, SlidingSphereEndsRollingAtFiveSeventhsOfItsSpeed) {
  EngineParams prm = free_space();
  prm.gravity = 9.8;
  prm.bottom_wall = true;
  const double r = 1.5e-3, rho = 2500.0, v0 = 0.1;
  const double m = rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double kn = make_coefficients(prm.law).kn_per_mass * m;
  Particles p;
  p.add(0.02, r - m * prm.gravity / kn, 0.02, r, rho, 0, 0);  // resting overlap
  p.vx[0] = v0;
  Engine e(prm, std::move(p));
  // Sliding lasts 2 v0 / (7 mu g) = 7.3 ms; run 40 ms for the spring transient to die out.
  e.run(static_cast<std::int64_t>(0.04 / e.params().dt));
  const Particles& q = e.particles();
  EXPECT_NEAR(q.vx[0], 5.0 / 7.0 * v0, 0.005 * v0);
  EXPECT_NEAR(-q.wz[0] * r, q.vx[0], 0.005 * v0);  // rolling without slip
}

TEST(DemCollision, ContactAcrossPeriodicBoundaryEqualsContactInside) {
  auto run_pair = [](double x0, double z0, double shift_x, double shift_z) {
    EngineParams prm = free_space(0.03);
    Particles p;
    const double l = prm.length;
    auto wrap = [l](double v) { return v < 0 ? v + l : (v >= l ? v - l : v); };
    p.add(wrap(x0 + shift_x), 0.01, wrap(z0 + shift_z), 1.0e-3, 2500.0, 0, 0);
    p.add(wrap(x0 + shift_x + 1.9e-3), 0.0102, wrap(z0 + shift_z + 0.7e-3), 1.2e-3, 2500.0, 1, 1);
    p.vx[0] = 0.1;
    p.wz[1] = 30.0;
    Engine e(prm, std::move(p));
    e.run(20);
    const Particles& q = e.particles();
    const std::size_t a = index_of(q, 0);
    // The contact's effect over 20 steps: change of velocity and spin of particle 0.
    return std::array<double, 4>{q.vx[a] - 0.1, q.vy[a], q.vz[a], q.wz[a]};
  };
  const auto inside = run_pair(0.012, 0.012, 0.0, 0.0);
  const auto across_x = run_pair(0.012, 0.012, 0.03 - 0.012 - 1.0e-3, 0.0);
  const auto across_z = run_pair(0.012, 0.012, 0.0, 0.03 - 0.012 - 0.4e-3);
  ASSERT_GT(std::fabs(inside[0]), 0.0);
  for (int k = 0; k < 4; ++k) {
    const double scale = std::fabs(inside[0]) + std::fabs(inside[1]) + 1e-30;
    EXPECT_NEAR(across_x[k], inside[k], 1e-9 * scale) << k;
    EXPECT_NEAR(across_z[k], inside[k], 1e-9 * scale) << k;
  }
}

TEST(DemCollision, ContactOverlapsAreTheTouchingPairsRelativeOverlaps) {
  // Three pairs placed along x: one overlapping by 0.03 of its smaller radius (1 mm), one by
  // 0.01 across the periodic boundary in x (1.2 mm), one 0.1 mm apart (no contact, but within
  // the skin, so in the list): 2 contacts, mean 0.02, max 0.03.
  EngineParams prm = free_space(0.03);
  Particles p;
  p.add(0.005, 0.01, 0.005, 1.0e-3, 2500.0, 0, 0);
  p.add(0.005 + 3.0e-3 - 0.03e-3, 0.01, 0.005, 2.0e-3, 2500.0, 1, 1);
  p.add(0.0005, 0.01, 0.02, 1.2e-3, 2500.0, 0, 2);
  p.add(0.03 - (2.4e-3 - 0.012e-3 - 0.0005), 0.01, 0.02, 1.2e-3, 2500.0, 1, 3);
  p.add(0.015, 0.01, 0.012, 1.0e-3, 2500.0, 0, 4);
  p.add(0.015 + 2.1e-3, 0.01, 0.012, 1.0e-3, 2500.0, 1, 5);
  Engine e(prm, std::move(p));
  e.rebuild();
  ASSERT_EQ(e.neighbours().neighbour.size(), 3u);  // the separated pair is listed too
  const ContactOverlaps o = e.contact_overlaps();
  EXPECT_EQ(o.contacts, 2u);
  EXPECT_NEAR(o.mean, 0.02, 1e-12);
  EXPECT_NEAR(o.max, 0.03, 1e-12);
  // and the instability check reads the same overlaps: a limit just below the largest trips it
  prm.max_overlap = 0.029;
  Engine strict(prm, e.particles());
  strict.rebuild();
  EXPECT_THROW(strict.check_stability(), InstabilityError);
  prm.max_overlap = 0.031;
  Engine loose(prm, e.particles());
  loose.rebuild();
  EXPECT_NO_THROW(loose.check_stability());
}

namespace {
Particles random_gas(int n, double box, unsigned seed, double length = 0.0) {
  // (a box of box x box in x and z, or length x box)
  if (length <= 0.0) length = box;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Particles p;
  int placed = 0;
  while (placed < n) {
    const double r = 0.8e-3 + 0.4e-3 * u(rng);
    const double x = length * u(rng), y = 0.002 + 0.016 * u(rng), z = box * u(rng);
    bool ok = true;
    for (std::size_t k = 0; k < p.size() && ok; ++k) {
      double dx = std::fabs(x - p.x[k]), dz = std::fabs(z - p.z[k]);
      dx = std::min(dx, length - dx);
      dz = std::min(dz, box - dz);
      const double dy = y - p.y[k];
      ok = dx * dx + dy * dy + dz * dz > std::pow(r + p.radius[k], 2);
    }
    if (!ok) continue;
    p.add(x, y, z, r, placed % 2 ? 2500.0 : 6000.0, placed % 2, placed);
    p.vx[placed] = 0.5 * (u(rng) - 0.5);
    p.vy[placed] = 0.5 * (u(rng) - 0.5);
    p.vz[placed] = 0.5 * (u(rng) - 0.5);
    p.wx[placed] = 100.0 * (u(rng) - 0.5);
    ++placed;
  }
  return p;
}
}  // namespace

TEST(DemCollision, MomentumIsConservedInAClosedPeriodicBox) {
  Engine e(free_space(0.015), random_gas(300, 0.015, 7));
  auto momentum = [&] {
    const Particles& p = e.particles();
    std::array<long double, 3> s{0, 0, 0};
    for (std::size_t k = 0; k < p.size(); ++k) {
      s[0] += p.mass[k] * p.vx[k];
      s[1] += p.mass[k] * p.vy[k];
      s[2] += p.mass[k] * p.vz[k];
    }
    return s;
  };
  auto scale = [&] {
    const Particles& p = e.particles();
    double s = 0;
    for (std::size_t k = 0; k < p.size(); ++k) s += p.mass[k] * std::fabs(p.vx[k]);
    return s;
  }();
  const auto before = momentum();
  e.run(4000);
  const auto after = momentum();
  EXPECT_GT(e.rebuilds(), 1);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(static_cast<double>(after[k]), static_cast<double>(before[k]), 1e-12 * scale);
}

TEST(DemCollision, TrajectoryIsBitwiseIndependentOfThreadCount) {
  // Also with 3 threads on the 2-core machine: the blocks are rebalanced from measured busy
  // times (every 32 steps), so the partition differs from run to run; the results must not.
  // Two boxes: a square one, sorted with y slowest (the blocks meet at a horizontal plane),
  // and one four times longer than the gas is deep, sorted with x slowest (the blocks meet at
  // two vertical planes, one of them across the periodic wrap).
  struct Box {
    double length, width;
    CellOrder order;
  };
  for (const Box box :
       {Box{0.015, 0.015, CellOrder::y_slowest}, Box{0.075, 0.010, CellOrder::x_slowest}}) {
    EngineParams prm = free_space(box.width);
    prm.length = box.length;
    prm.gravity = 9.8;
    prm.bottom_wall = true;
    Engine one(prm, random_gas(300, box.width, 11, box.length));
    one.run(3000);
    ASSERT_EQ(one.cell_order(), box.order) << box.length;
    const Particles& a = one.particles();
    for (int threads : {2, 3}) {
      prm.threads = threads;
      Engine many(prm, random_gas(300, box.width, 11, box.length));
      many.run(3000);
      const Particles& b = many.particles();
      ASSERT_EQ(a.size(), b.size());
      for (std::size_t k = 0; k < a.size(); ++k) {
        EXPECT_EQ(a.id[k], b.id[k]) << threads << " threads, l = " << box.length;
        EXPECT_EQ(a.x[k], b.x[k]) << threads << " threads, l = " << box.length;
        EXPECT_EQ(a.y[k], b.y[k]) << threads << " threads, l = " << box.length;
        EXPECT_EQ(a.vz[k], b.vz[k]) << threads << " threads, l = " << box.length;
        EXPECT_EQ(a.wx[k], b.wx[k]) << threads << " threads, l = " << box.length;
      }
    }
  }
}

TEST(DemCollision, SpringHistorySurvivesRebuildsAndPeriodicWraps) {
  // A column of three spheres on the bottom wall, translating at 0.5 m/s in x across the
  // periodic boundary many times, the top one spinning: the pair springs load and slide.
  // Forcing a neighbour-list rebuild (and cell re-sort) every 7 steps must not change the
  // trajectory beyond round-off: the springs are carried across rebuilds and wraps.
  auto run = [](bool force_rebuilds) {
    EngineParams prm = free_space(0.012);
    prm.gravity = 9.8;
    prm.bottom_wall = true;
    Particles p;
    p.add(0.0100, 1.0e-3, 0.006, 1.0e-3, 2500.0, 0, 0);
    p.add(0.0104, 2.95e-3, 0.006, 1.0e-3, 2500.0, 0, 1);
    p.add(0.0101, 4.9e-3, 0.006, 1.0e-3, 2500.0, 0, 2);
    for (std::size_t k = 0; k < 3; ++k) p.vx[k] = 0.5;
    p.wz[2] = 200.0;
    Engine e(prm, std::move(p));
    double max_spring = 0.0;
    for (int s = 0; s < 30000; ++s) {
      if (force_rebuilds && s % 7 == 0) e.rebuild();
      e.step();
      for (const Vec3& sp : e.neighbours().spring) max_spring = std::max(max_spring, norm(sp));
    }
    const Particles& q = e.particles();
    std::array<double, 9> out{};
    for (int k = 0; k < 3; ++k) {
      const std::size_t i = index_of(q, k);
      out[3 * k] = q.x[i] + q.image_x[i] * 0.012;
      out[3 * k + 1] = q.y[i];
      out[3 * k + 2] = q.wz[i];
    }
    return std::make_pair(out, max_spring);
  };
  const auto [plain, spring_plain] = run(false);
  const auto [rebuilt, spring_rebuilt] = run(true);
  EXPECT_GT(spring_plain, 1e-7);   // the springs did carry load
  EXPECT_GT(plain[0], 0.012 * 3);  // crossed the periodic boundary several times
  for (int k = 0; k < 9; ++k)
    EXPECT_NEAR(rebuilt[k], plain[k], 1e-9 * (std::fabs(plain[k]) + 1e-3)) << k;
  EXPECT_NEAR(spring_rebuilt, spring_plain, 1e-9 * spring_plain);
}

// Rebuild rule of the pipelined time loop (engine.hpp): the list is rebuilt one step after a
// particle has moved more than 0.4 skin since the last build, and a particle beyond 0.5 skin
// at that point stops the run. A lone sphere in free space moves exactly v dt per step.
namespace {
Engine lone_sphere(double skin_per_step) {
  const EngineParams prm = free_space(0.012);
  Particles p;
  p.add(0.006, 0.006, 0.006, 1.0e-3, 2500.0, 0, 0);
  p.vx[0] = skin_per_step * prm.skin / prm.dt;
  return Engine(prm, std::move(p));
}
}  // namespace

TEST(DemCollision, ListIsRebuiltOneStepAfterTheTriggerDistance) {
  // 0.09 skin per step: the trigger (> 0.4 skin) is passed after step 5 (0.45 skin, within
  // the 0.5 skin limit), step 6 still uses the old list, the rebuild comes before step 7.
  Engine e = lone_sphere(0.09);
  e.run(60);
  EXPECT_EQ(e.rebuilds(), 10);  // before steps 1, 7, 13, ..., 55
  EXPECT_TRUE(e.needs_rebuild());
  e.run(4);  // steps 61-64: the build before step 61, then 4 x 0.09 skin, no trigger yet
  EXPECT_EQ(e.rebuilds(), 11);
  EXPECT_FALSE(e.needs_rebuild());
  EXPECT_FALSE(e.rebuild_after_next_step());
  e.run(1);  // step 65 reaches 0.45 skin: rebuild after the next step
  EXPECT_TRUE(e.rebuild_after_next_step());
}

TEST(DemCollision, ParticleOutrunningTheSkinMarginStopsTheRun) {
  // 0.3 skin per step: 0.6 skin at the first trigger (step 2), past the 0.5 skin up to which
  // the list is guaranteed to hold every contact when step 3 uses it.
  Engine e = lone_sphere(0.3);
  try {
    e.run(10);
    FAIL() << "no InstabilityError";
  } catch (const InstabilityError& err) {
    EXPECT_NE(std::string(err.what()).find("more than 0.5 skin"), std::string::npos) << err.what();
  }
  EXPECT_EQ(e.steps(), 3);  // stopped at the end of the step that used the stale list
}

// Time-step study of the binary collision (dt = t_c / n, n = 20, 40, 80, 160). The
// continuous linear spring-dashpot with k_n = [(pi/t_c)^2 + gamma_n^2] m_eff and
// gamma_n = -ln(e)/t_c has exactly the restitution e and the duration t_c, so the errors of
// the measured e and t_c are the integrator's (symplectic Euler): first order in dt.
// The error also depends on where the contact starts within a step: from a start whose first
// contact step has an almost zero overlap the discrete contact lasts n - 1 steps instead of n,
// and e is off by +2.0e-2 at n = 20 instead of -5e-3 (the window of such starts shrinks with
// dt). A granular flow samples every phase, so each level takes 16 starts whose initial gaps
// differ by (k + 1/2)/16 of the approach per step, v_rel dt (the midpoint rule over the
// phase), and uses both the mean and the largest relative error over them. The observed order
// p is the least-squares slope of -log(error) against log(n) over the four levels; p must
// exceed 0.9 for each measure. At n = 40 (the default) every start is within 1 % (e) and
// 0.5 % (t_c) (measured: 0.95 % and 0.31 %).
TEST(DemTimeStepStudy, CollisionRestitutionAndContactTimeConvergeAtFirstOrder) {
  const std::vector<double> levels{20.0, 40.0, 80.0, 160.0};
  const double tc = 1.25e-4, e_exact = 0.8, v0 = 0.5;
  constexpr int kPhases = 16;
  std::vector<double> mean_e, max_e, mean_t, max_t;
  for (const double n : levels) {
    const double dt = tc / n;
    double sum_e = 0.0, sum_t = 0.0, worst_e = 0.0, worst_t = 0.0;
    for (int k = 0; k < kPhases; ++k) {
      EngineParams prm = free_space();
      prm.dt = dt;
      const double gap_shift = (k + 0.5) / kPhases * 2.0 * v0 * dt;
      Particles p;  // a small and a large sphere of the size mixture (d = 2 and 4 mm)
      p.add(0.020, 0.020, 0.025, 1.0e-3, 2500.0, 0, 0);
      p.add(0.0232 + gap_shift, 0.020, 0.025, 2.0e-3, 2500.0, 1, 1);
      p.vx[0] = v0;
      p.vx[1] = -v0;
      Engine e(prm, std::move(p));
      ContactClock clock;
      for (int s = 0; s < 100000 && !clock.done(); ++s) {
        e.step();
        clock.sample(e.time(), overlap(e));
      }
      ASSERT_TRUE(clock.done()) << "n = " << n;
      const Particles& q = e.particles();
      const double restitution = (q.vx[index_of(q, 1)] - q.vx[index_of(q, 0)]) / (2.0 * v0);
      const double err_e = std::fabs(restitution - e_exact) / e_exact;
      const double err_t = std::fabs(clock.duration() - tc) / tc;
      sum_e += err_e;
      sum_t += err_t;
      worst_e = std::max(worst_e, err_e);
      worst_t = std::max(worst_t, err_t);
    }
    std::printf("n = %3.0f: relative error of e mean %.3e max %.3e, of t_c mean %.3e max %.3e\n", n,
                sum_e / kPhases, worst_e, sum_t / kPhases, worst_t);
    if (n == 40.0) {
      EXPECT_LT(worst_e, 0.01);
      EXPECT_LT(worst_t, 0.005);
    }
    mean_e.push_back(sum_e / kPhases);
    max_e.push_back(worst_e);
    mean_t.push_back(sum_t / kPhases);
    max_t.push_back(worst_t);
  }
  using segmix::test_support::fitted_order;
  const double orders[4] = {fitted_order(levels, mean_e), fitted_order(levels, max_e),
                            fitted_order(levels, mean_t), fitted_order(levels, max_t)};
  std::printf("observed order: e mean %.3f max %.3f, t_c mean %.3f max %.3f\n", orders[0],
              orders[1], orders[2], orders[3]);
  for (const double p : orders) EXPECT_GT(p, 0.9);
}
