// The body-forcing interface (include/segmix/dem/forcing.hpp): a term F_c = b_c - A_c v_c per
// component, which pass B takes implicitly,
//
//   v_c(n+1) = [v_c(n) + (F_c,other + b_c) dt/m] / (1 + A_c dt/m),   x(n+1) = x(n) + v(n+1) dt,
//
// evaluated for blocks of kForcingBlock particles, several terms adding up in order.
//
// Checked on particles in free space (no contacts, no walls, no gravity, so F_other = 0):
// (1) the velocity follows that recursion bitwise and tends to the terminal velocity b/A, also
// for A dt/m = 50, where an explicit update would diverge, and a component no term acts on
// keeps its velocity; (2) two terms add their b and A; (3) a b that varies between particles
// reaches every particle of every block, the partial last block included, and the result does
// not depend on the thread count; (4) each term writes and reads its own checkpoint group, and
// a checkpoint without it is refused naming the group, the engine left as it was.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "segmix/config/input_error.hpp"
#include "segmix/dem/engine.hpp"
#include "segmix/dem/forcing.hpp"
#include "segmix/io/hdf5_group.hpp"

namespace segmix::dem {
namespace {

// b_c = b0_c + slope_c y, A_c = A0_c on the components in `mask`.
class LinearTestForce final : public BodyForcing {
 public:
  unsigned mask = 0;
  double b0[3] = {0.0, 0.0, 0.0};     // N
  double slope[3] = {0.0, 0.0, 0.0};  // N/m
  double A0[3] = {0.0, 0.0, 0.0};     // N s/m
  std::string group = "linear_test";  // checkpoint group

  std::unique_ptr<BodyForcing> clone() const override {
    return std::make_unique<LinearTestForce>(*this);
  }
  const char* name() const override { return group.c_str(); }
  unsigned components() const override { return mask; }
  void add(const Particles& p, std::int64_t begin, std::int64_t end,
           LinearForceBlock& out) const override {
    for (std::int64_t i = begin; i < end; ++i)
      for (int c = 0; c < 3; ++c) {
        if ((mask & (1u << c)) == 0) continue;
        const auto k = static_cast<std::size_t>(i - begin);
        out.b[c][k] += b0[c] + slope[c] * p.y[static_cast<std::size_t>(i)];
        out.A[c][k] += A0[c];
      }
  }
  void write_checkpoint(const io::H5Group& g) const override {
    g.write_scalar("b0_x", b0[0], "N");
    g.write_scalar("A0_x", A0[0], "N s/m");
  }
  void read_checkpoint(const io::H5Group& g) override {
    const double b = g.read_scalar_double("b0_x", "N");
    const double A = g.read_scalar_double("A0_x", "N s/m");
    b0[0] = b;
    A0[0] = A;
  }
};

EngineParams free_space() {
  EngineParams p;
  p.gravity = 0.0;
  p.length = 0.05;
  p.width = 0.05;
  p.bottom_wall = false;
  p.top_wall = false;
  p.check_interval = 0;
  return p;
}

Engine one_sphere() {
  Particles p;
  p.add(0.025, 0.025, 0.025, 1.0e-3, 2500.0, 0, 0);
  return Engine(free_space(), std::move(p));
}

TEST(DemForcing, LinearForceIsTakenImplicitlyAndReachesItsTerminalVelocity) {
  Engine e = one_sphere();
  const double m = e.particles().mass[0], dt = e.params().dt, a = dt / m;
  LinearTestForce f;
  f.mask = kForcingX | kForcingY;
  f.b0[0] = 2.0e-6;         // N: terminal u_x = b/A = 0.02 m/s
  f.A0[0] = 1.0e-4;         // A dt/m = 3e-5: slow relaxation
  f.b0[1] = -3.0e-4;        // N
  f.A0[1] = 50.0 * m / dt;  // A dt/m = 50: an explicit update would diverge
  e.forcing().add(f);
  e.particles().vz[0] = 1.0e-3;  // no term acts on z: it keeps its velocity
  double ux = 0.0, uy = 0.0, x = e.particles().x[0];
  for (int n = 0; n < 200; ++n) {
    ux = (ux + (0.0 + f.b0[0]) * a) / (1.0 + f.A0[0] * a);
    uy = (uy + (0.0 + f.b0[1]) * a) / (1.0 + f.A0[1] * a);
    x += ux * dt;
  }
  e.run(200);
  const Particles& p = e.particles();
  EXPECT_EQ(p.vx[0], ux);
  EXPECT_EQ(p.vy[0], uy);
  EXPECT_EQ(p.x[0], x);
  EXPECT_EQ(p.vz[0], 1.0e-3);
  // the stiff component sits at b/A to round-off, monotonically approached (no overshoot)
  EXPECT_NEAR(p.vy[0], f.b0[1] / f.A0[1], 1e-15);
  // the slow one: the implicit recursion's exact solution b/A [1 - (1 + A a)^-n]
  const double terminal = f.b0[0] / f.A0[0];
  EXPECT_NEAR(p.vx[0], terminal * (1.0 - std::pow(1.0 + f.A0[0] * a, -200.0)), 1e-15);
}

TEST(DemForcing, TwoTermsAddTheirCoefficients) {
  Engine one = one_sphere(), two = one_sphere();
  LinearTestForce f1, f2, sum;
  f1.mask = f2.mask = sum.mask = kForcingX;
  f1.b0[0] = 1.0e-6;
  f1.A0[0] = 2.0e-4;
  f2.b0[0] = 3.0e-6;
  f2.A0[0] = 5.0e-4;
  sum.b0[0] = f1.b0[0] + f2.b0[0];
  sum.A0[0] = f1.A0[0] + f2.A0[0];
  two.forcing().add(f1);
  two.forcing().add(f2);
  one.forcing().add(sum);
  one.run(50);
  two.run(50);
  // the engine's b is (0 + b1) + b2 and sum's is b1 + b2, the same rounding (likewise A)
  EXPECT_EQ(one.particles().vx[0], two.particles().vx[0]);
  EXPECT_GT(two.particles().vx[0], 0.0);
}

TEST(DemForcing, EveryParticleOfEveryBlockIsForcedWhateverTheThreads) {
  // two full blocks and a partial one of 19, on a lattice of spacing 2.5 mm (gaps of 1.5 mm,
  // beyond the skin: no contacts)
  const int count = 2 * kForcingBlock + 19;
  Particles p;
  for (std::int32_t id = 0; id < count; ++id) {
    const int i = id % 20, j = (id / 20) % 20, k = id / 400;
    p.add(0.00125 + 0.0025 * i, 0.00125 + 0.0025 * j, 0.00125 + 0.0025 * k, 5.0e-4, 2500.0, 0, id);
  }
  LinearTestForce f;
  f.mask = kForcingX;
  f.slope[0] = 1.0e-3;  // N/m: b_x = 1e-3 y
  EngineParams prm = free_space();
  Engine e1(prm, p);
  prm.threads = 2;
  Engine e2(prm, p);
  e1.forcing().add(f);
  e2.forcing().add(f);
  e1.run(1);
  e2.run(1);
  const Particles& q = e1.particles();
  ASSERT_EQ(q.size(), static_cast<std::size_t>(count));
  for (std::size_t i = 0; i < q.size(); ++i) {
    // one step from rest, A = 0: u_x = (0 + (0 + b) a) / 1, b at the particle's y at step 0
    // (v_y = 0, so y is still the y of step 0)
    const double b = 0.0 + (0.0 + f.slope[0] * q.y[i]);
    const double expected = (0.0 + (0.0 + b) * (dem::inverse_mass(q.mass[i]) * prm.dt)) / 1.0;
    EXPECT_EQ(q.vx[i], expected) << "particle " << q.id[i];
    EXPECT_EQ(q.vx[i], e2.particles().vx[i]) << "particle " << q.id[i];
  }
}

TEST(DemForcing, EachTermWritesAndReadsItsOwnCheckpointGroup) {
  const auto path = std::filesystem::temp_directory_path() / "segmix_dem_forcing_test.ckpt";
  Engine e = one_sphere();
  Stabiliser st;
  st.active = true;
  st.gain = 2.0;
  st.shear_rate = 25.0;
  st.d_bar = 3e-3;
  st.p_top = 512.0;
  st.rho_B_g = 1.4e4;
  st.height = 0.027;
  e.forcing().add(st);
  LinearTestForce f;
  f.b0[0] = 7.0e-6;
  f.A0[0] = 3.0e-4;
  e.forcing().add(f);
  e.run(3);
  {
    io::H5StateFile file = io::H5StateFile::create(path);
    e.write_checkpoint(file.root());
    file.close();
  }
  const io::H5StateFile file = io::H5StateFile::open(path);
  Engine r = one_sphere();
  r.forcing().add(Stabiliser{});
  r.forcing().add(LinearTestForce{});
  r.read_checkpoint(file.root());
  const Stabiliser* rs = r.forcing().find<Stabiliser>();
  ASSERT_NE(rs, nullptr);
  EXPECT_TRUE(rs->active);
  EXPECT_EQ(rs->gain, st.gain);
  EXPECT_EQ(rs->shear_rate, st.shear_rate);
  EXPECT_EQ(rs->d_bar, st.d_bar);
  EXPECT_EQ(rs->p_top, st.p_top);
  EXPECT_EQ(rs->rho_B_g, st.rho_B_g);
  EXPECT_EQ(rs->height, st.height);
  const LinearTestForce* rf = r.forcing().find<LinearTestForce>();
  ASSERT_NE(rf, nullptr);
  EXPECT_EQ(rf->b0[0], f.b0[0]);
  EXPECT_EQ(rf->A0[0], f.A0[0]);
  EXPECT_EQ(r.steps(), 3);

  // an engine holding a term the checkpoint has no group for refuses it and stays as it was
  Engine other = one_sphere();
  LinearTestForce unknown;
  unknown.group = "chute_gravity";
  unknown.b0[0] = 1.0;
  other.forcing().add(unknown);
  try {
    other.read_checkpoint(file.root());
    FAIL() << "a checkpoint without the term's group was accepted";
  } catch (const config::InputError& err) {
    EXPECT_NE(std::string(err.what()).find("chute_gravity"), std::string::npos) << err.what();
    EXPECT_NE(std::string(err.what()).find("no such group"), std::string::npos) << err.what();
  }
  EXPECT_EQ(other.steps(), 0);
  EXPECT_EQ(other.forcing().find<LinearTestForce>()->b0[0], 1.0);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace segmix::dem
