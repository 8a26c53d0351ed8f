// The 2D finite-volume operator alone (no time integration):
//   f_ij = -(Fx_{i+1/2} - Fx_{i-1/2})/dx - (Fy_{j+1/2} - Fy_{j-1/2})/dy      (transport_2d.hpp)
// * limiter kernels: phi(1) = 1 (second order), phi(r <= 0) = 0, inside the TVD region;
// * conservation: sum_ij f_ij = 0 to round-off (fluxes cancel in pairs, walls carry none),
//   for periodic shear and for a walled box with a cellular flow;
// * the stream-function face velocities are discretely divergence-free: a uniform c is steady
//   when S = 0 (pure advection-diffusion);
// * the preconditioner's Jacobian equals the finite-difference Jacobian of f when the limiter is
//   off (upwind), for every term (fitted flux, diffusion, advection in x and y).

#include <gtest/gtest.h>

#include <map>
#include <random>

#include "segmix/numerics2d/limiter.hpp"
#include "segmix/numerics2d/transport_2d.hpp"
#include "support_2d.hpp"

using namespace segmix;
using namespace segmix::numerics2d;

namespace {

physics::SegregationField local_field(double h, double K = 2e-4) {
  physics::SegregationFieldParams p;
  p.K = K;  // m Pa^(1/2)
  p.P_top = 200.0;
  p.rho_B = 1500.0;
  p.g = 9.8;
  p.h = h;
  p.mode = physics::PressureMode::Local;
  return physics::SegregationField(p);
}

struct Config {
  Grid2D grid;
  FaceVelocity velocity;
  Transport2DParams params;
};

Config periodic_shear() {
  Grid2D g{12, 9, 0.1, 0.025, XBoundary::Periodic};
  return {g,
          FaceVelocity::analytic(VelocityKind::SimpleShear, 5.0, 0.0, g),
          {5.0, 2e-6, Limiter::VanLeer}};
}
Config walled_cellular(Limiter l = Limiter::VanLeer) {
  Grid2D g{10, 8, 0.1, 0.025, XBoundary::Walled};
  return {g, FaceVelocity::analytic(VelocityKind::Cellular, 5.0, 0.05, g), {5.0, 2e-6, l}};
}

// f for the state given by value(i, j), on one rank.
struct Evaluated {
  std::vector<double> c_ghost, f;
  Box owned, ghosted;
};
Evaluated evaluate(const Config& s, const physics::SegregationField& field,
                   const std::function<double(long, long)>& value) {
  DistributedGrid dg(PETSC_COMM_SELF, s.grid, Transport2D::kStencilWidth);
  Transport2D op(s.grid, field, s.velocity, s.params, dg.owned());
  auto v = dg.create_global();
  dg.fill(v.get(), value);
  Evaluated e{test2d::ghosted_values(dg, v.get()), std::vector<double>(dg.owned().size()),
              dg.owned(), dg.ghosted()};
  op.rhs(e.c_ghost.data(), e.ghosted, e.f.data());
  return e;
}

}  // namespace

TEST(Limiter, SecondOrderOnSmoothDataAndTVD) {
  for (auto l : {Limiter::VanLeer, Limiter::Koren, Limiter::Minmod}) {
    EXPECT_DOUBLE_EQ(limiter_phi(l, 1.0), 1.0) << to_string(l);
    for (double r : {-3.0, -1.0, -1e-9, 0.0}) EXPECT_EQ(limiter_phi(l, r), 0.0) << to_string(l);
    for (double r = 0.0; r < 20.0; r += 0.01) {
      const double phi = limiter_phi(l, r);
      EXPECT_GE(phi, 0.0);
      EXPECT_LE(phi, std::min(2.0 * r, 2.0) + 1e-15) << to_string(l) << " r = " << r;
    }
  }
  EXPECT_EQ(limiter_phi(Limiter::Upwind, 1.0), 0.0);
  // van Leer at r = 3: 2 r / (1 + r) = 1.5; Koren at r = 0.25: min(0.5, 0.5, 2) = 0.5.
  EXPECT_DOUBLE_EQ(limiter_phi(Limiter::VanLeer, 3.0), 1.5);
  EXPECT_DOUBLE_EQ(limiter_phi(Limiter::Koren, 0.25), 0.5);
  // Face value of linear data is exact for every limiter: 0, 1, 2 | 3 -> face at 1.5.
  EXPECT_DOUBLE_EQ(muscl_face_value(Limiter::VanLeer, 1.0, 0.0, 1.0, 2.0, 3.0), 1.5);
  EXPECT_DOUBLE_EQ(muscl_face_value(Limiter::Koren, -1.0, 0.0, 1.0, 2.0, 3.0), 1.5);
  // A flat upwind side (extremum) gives first-order upwind: no overshoot.
  EXPECT_DOUBLE_EQ(muscl_face_value(Limiter::VanLeer, 1.0, 1.0, 1.0, 0.0, 0.0), 1.0);
}

TEST(Limiter, DivisionFreeCorrectionEqualsHalfPhiTimesTheDownwindSlope) {
  // limited_correction<L>(a, b) = (1/2) phi(a/b) b, a = c_U - c_UU, b = c_D - c_U, and 0 when
  // b = 0 (a flat downwind side); the branch-free forms agree with phi to round-off.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  auto check = [](auto tag, double a, double b) {
    constexpr Limiter L = decltype(tag)::value;
    const double got = limited_correction<L>(a, b);
    const double want = b == 0.0 ? 0.0 : 0.5 * limiter_phi(L, a / b) * b;
    EXPECT_NEAR(got, want, 1e-15 * (std::fabs(a) + std::fabs(b)))
        << to_string(L) << " a = " << a << ", b = " << b;
  };
  auto all = [&](double a, double b) {
    check(std::integral_constant<Limiter, Limiter::VanLeer>{}, a, b);
    check(std::integral_constant<Limiter, Limiter::Koren>{}, a, b);
    check(std::integral_constant<Limiter, Limiter::Minmod>{}, a, b);
    check(std::integral_constant<Limiter, Limiter::Upwind>{}, a, b);
  };
  for (int k = 0; k < 10000; ++k) all(U(rng), U(rng));
  for (double a : {-1.0, 0.0, 0.5, 1.0}) {
    for (double b : {-1.0, 0.0, 0.5, 1.0, 1e-300}) all(a, b);
  }
}

TEST(Transport2D, ConservesTheIntegralToRoundOff) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (const auto& s : {periodic_shear(), walled_cellular()}) {
    std::map<std::pair<long, long>, double> c;
    for (long j = 0; j < s.grid.ny; ++j)
      for (long i = 0; i < s.grid.nx; ++i) c[{i, j}] = U(rng);
    const auto e = evaluate(s, local_field(s.grid.height), [&](long i, long j) {
      return c[{i, j}];
    });
    double sum = 0.0, scale = 0.0;
    for (double v : e.f) sum += v, scale += std::fabs(v);
    EXPECT_LT(std::fabs(sum), 1e-14 * scale) << to_string(s.grid.x_boundary);
  }
}

TEST(Transport2D, StreamFunctionVelocitiesAreDiscretelyDivergenceFree) {
  // S = 0: a uniform c is a steady state of advection-diffusion only if div_h u = 0 exactly.
  for (const auto& s : {periodic_shear(), walled_cellular()}) {
    const auto e = evaluate(s, local_field(s.grid.height, 0.0), [](long, long) { return 0.3; });
    for (double v : e.f) EXPECT_LT(std::fabs(v), 1e-15);
  }
}

TEST(Transport2D, JacobianMatchesFiniteDifferencesWithoutLimiter) {
  const Config s = walled_cellular(Limiter::Upwind);
  const auto field = local_field(s.grid.height);
  DistributedGrid dg(PETSC_COMM_SELF, s.grid, Transport2D::kStencilWidth);
  Transport2D op(s.grid, field, s.velocity, s.params, dg.owned());
  auto v = dg.create_global();
  dg.fill(v.get(), [&](long i, long j) {
    return 0.5 + 0.3 * std::sin(0.7 * static_cast<double>(i) + 1.3 * static_cast<double>(j));
  });
  auto cg = test2d::ghosted_values(dg, v.get());
  const Box ob = dg.owned(), gb = dg.ghosted();
  std::vector<double> f0(ob.size()), f1(ob.size());
  op.rhs(cg.data(), gb, f0.data());
  std::map<std::pair<long, long>, std::map<std::pair<long, long>, double>> J;
  op.jacobian(cg.data(), gb, [&](long i, long j, std::span<const StencilEntry> e) {
    for (const auto& x : e) J[{i, j}][{x.i, x.j}] = x.value;
  });
  double worst = 0.0, scale = 0.0;
  for (long jj = 0; jj < s.grid.ny; ++jj) {
    for (long ii = 0; ii < s.grid.nx; ++ii) {
      const double eps = 1e-7;
      auto cp = cg;
      cp[gb.offset(ii, jj)] += eps;
      op.rhs(cp.data(), gb, f1.data());
      for (long j = 0; j < s.grid.ny; ++j) {
        for (long i = 0; i < s.grid.nx; ++i) {
          const double fd = (f1[ob.offset(i, j)] - f0[ob.offset(i, j)]) / eps;
          const auto row = J.find({i, j});
          double an = 0.0;
          if (row != J.end() && row->second.count({ii, jj})) an = row->second.at({ii, jj});
          worst = std::max(worst, std::fabs(fd - an));
          scale = std::max(scale, std::fabs(an));
        }
      }
    }
  }
  EXPECT_LT(worst, 1e-6 * scale) << "scale " << scale;
}
