// Convergence of the 2D scheme, with the observed orders asserted (fitted over the refinements).
//
// (1) Pure advection by a uniform velocity, periodic in x:
//       dc/dt + U dc/dx = 0,  c(x, 0) = 1/2 + 2/5 sin(2 pi x / l),  exact after one period T = l/U:
//       c(x, T) = c(x, 0). Error: L1 norm of the cell averages' change, N = 32 ... 256 cells.
//     MUSCL with van Leer and Koren: order > 1.8 (second order; the limiter clips the two
//     extrema, which costs little in L1); upwind (no limiter): order ~ 1 (checked > 0.9, < 1.2).
//    Fitted over N = 64, 128, 256 (N = 32 is pre-asymptotic).
// (2) Manufactured solution with every term (cellular advection in x and y, segregation with
//     S constant (mean pressure) or S(y) = K_p P(y)^(-1/2) (local pressure), isotropic
//     diffusion, zero-flux walls, periodic x):
//       dc/dt + u . grad c + d/dy[S gdot c (1 - c)] = D lap c + g(x, y, t),
//       c_e = 1 / (1 + exp(-q)),  q = Phi(y) - Phi(h)/2 + eps sin(k x - w t) cos(pi y / h),
//       Phi(y) = (1/D) int_0^y S gdot dy' (E2); the walls see q_y = S gdot / D, so
//       S gdot c (1 - c) - D c_y = 0 there exactly.
//     g is evaluated from c_e analytically at cell centres; error at T against c_e at centres,
//     ny = 16, 32, 64 (nx = 2 ny, dx = dy). Order > 1.9 in L1 and > 1.8 in max norm.

#include <gtest/gtest.h>

#include <numbers>

#include "segmix/numerics2d/cvode_petsc.hpp"
#include "segmix/numerics2d/transport_2d.hpp"
#include "support_2d.hpp"

using namespace segmix;
using namespace segmix::numerics2d;

namespace {

constexpr double pi = std::numbers::pi;

physics::SegregationField constant_S(double S, double h) {
  // Mean mode: S = K / sqrt(P_bar) with P_bar = P_top + rho_B g h / 2 = 1 Pa, so S = K.
  physics::SegregationFieldParams p;
  p.K = S;
  p.rho_B = 1.0;
  p.g = 1.0;
  p.h = h;
  p.P_top = 1.0 - 0.5 * h;
  p.mode = physics::PressureMode::Mean;
  return physics::SegregationField(p);
}

CvodePetscOptions tight() {
  CvodePetscOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  o.max_steps = 1000000;
  return o;
}

double advection_error(long n, Limiter limiter) {
  const double l = 1.0, U = 1.0;
  Grid2D g{n, 3, l, 1.0, XBoundary::Periodic};
  DistributedGrid dg(PETSC_COMM_WORLD, g, Transport2D::kStencilWidth);
  const Transport2D op(g, constant_S(0.0, 1.0),
                       FaceVelocity::analytic(VelocityKind::Uniform, 0, U, g), {1.0, 0.0, limiter},
                       dg.owned());
  auto avg = [&](long i, long) {  // exact cell average of 1/2 + 2/5 sin(2 pi x)
    return 0.5 +
           0.4 * (std::cos(2 * pi * g.xf(i)) - std::cos(2 * pi * g.xf(i + 1))) / (2 * pi * g.dx());
  };
  auto c0 = dg.create_global();
  dg.fill(c0.get(), avg);
  CvodePetsc ode(op, dg, c0.get(), 0.0, tight());
  ode.advance_to(l / U);
  const auto c = dg.gather_to_zero(ode.state());
  double e = 0.0;
  for (long j = 0; j < g.ny; ++j)
    for (long i = 0; i < g.nx; ++i) e += std::fabs(c[j * g.nx + i] - avg(i, j)) * g.dx() / 3.0;
  return e;
}

}  // namespace

TEST(Advection2D, OnePeriodOfUniformFlowReturnsTheProfileAtSecondOrder) {
  // N = 32 is pre-asymptotic (local orders 1.6, 1.8, 1.9 from 32 up): fit over 64 ... 256.
  const std::vector<double> n{64, 128, 256};
  for (auto limiter : {Limiter::VanLeer, Limiter::Koren}) {
    std::vector<double> err;
    for (double k : n) err.push_back(advection_error(static_cast<long>(k), limiter));
    const double p = test2d::fitted_order(n, err);
    RecordProperty(std::string(to_string(limiter)) + "_L1", ::testing::PrintToString(err));
    RecordProperty(std::string(to_string(limiter)) + "_order", std::to_string(p));
    EXPECT_GT(p, 1.85) << to_string(limiter) << ::testing::PrintToString(err);
    EXPECT_LT(err.back(), 5e-4) << to_string(limiter);
  }
  std::vector<double> err;
  for (double k : n) err.push_back(advection_error(static_cast<long>(k), Limiter::Upwind));
  const double p = test2d::fitted_order(n, err);
  RecordProperty("upwind_L1", ::testing::PrintToString(err));
  RecordProperty("upwind_order", std::to_string(p));
  EXPECT_GT(p, 0.9) << ::testing::PrintToString(err);
  EXPECT_LT(p, 1.1) << ::testing::PrintToString(err);
}

namespace {

struct Mms {
  bool local = false;       // S = K (mean) or S = K_p P(y)^(-1/2), P = 1 + (h - y) Pa (local)
  double l = 2.0, h = 1.0;  // m
  double D = 0.01;          // m^2/s
  double K = 0.05;          // m/s, S gdot (mean mode; gdot = 1 1/s)
  double K_p = 0.05 * std::sqrt(1.5);  // m Pa^(1/2) / s, local mode: S gdot = 0.05 at mid-height
  double U = 1.0;                      // m/s, cellular amplitude
  double eps = 0.5, w = 2 * pi;
  double k() const { return 2 * pi / l; }
  double P(double y) const { return 1.0 + (h - y); }  // P_top = 1 Pa, rho_B g = 1 Pa/m
  double Sg(double y) const { return local ? K_p / std::sqrt(P(y)) : K; }
  double dSg(double y) const { return local ? 0.5 * K_p * std::pow(P(y), -1.5) : 0.0; }
  // Phi(y) = (1/D) int_0^y S gdot dy' (docs/model.md E2), in closed form.
  double Phi(double y) const {
    return local ? (K_p / D) * 2.0 * (std::sqrt(P(0.0)) - std::sqrt(P(y))) : K * y / D;
  }
  double q(double x, double y, double t) const {
    return Phi(y) - 0.5 * Phi(h) + eps * std::sin(k() * x - w * t) * std::cos(pi * y / h);
  }
  double c(double x, double y, double t) const { return 1.0 / (1.0 + std::exp(-q(x, y, t))); }
  // g = c_t + u c_x + v c_y + d/dy[S gdot c (1 - c)] - D (c_xx + c_yy), with c = sigma(q),
  // d/dy[S gdot c (1 - c)] = (S gdot)' c (1 - c) + S gdot (1 - 2c) c_y.
  double source(double x, double y, double t) const {
    const double cc = c(x, y, t), s1 = cc * (1 - cc);
    const double sn = std::sin(k() * x - w * t), cs = std::cos(k() * x - w * t);
    const double cy = std::cos(pi * y / h), sy = std::sin(pi * y / h);
    const double q_t = -eps * w * cs * cy, q_x = eps * k() * cs * cy;
    const double q_xx = -eps * k() * k() * sn * cy;
    const double q_y = Sg(y) / D - eps * (pi / h) * sn * sy;
    const double q_yy = dSg(y) / D - eps * (pi / h) * (pi / h) * sn * cy;
    const double c_x = s1 * q_x, c_y = s1 * q_y;
    const double c_xx = s1 * (q_xx + (1 - 2 * cc) * q_x * q_x);
    const double c_yy = s1 * (q_yy + (1 - 2 * cc) * q_y * q_y);
    const double u = U * std::sin(k() * x) * std::cos(pi * y / h);
    const double v = -2 * U * (h / l) * std::cos(k() * x) * std::sin(pi * y / h);
    return s1 * q_t + u * c_x + v * c_y + dSg(y) * s1 + Sg(y) * (1 - 2 * cc) * c_y -
           D * (c_xx + c_yy);
  }
  physics::SegregationField field() const {
    if (!local) return constant_S(K, h);
    physics::SegregationFieldParams p;
    p.K = K_p;
    p.P_top = 1.0;
    p.rho_B = 1.0;
    p.g = 1.0;
    p.h = h;
    p.mode = physics::PressureMode::Local;
    return physics::SegregationField(p);
  }
};

std::pair<double, double> mms_error(long ny, Limiter limiter, bool local) {
  Mms m;
  m.local = local;
  Grid2D g{2 * ny, ny, m.l, m.h, XBoundary::Periodic};
  DistributedGrid dg(PETSC_COMM_WORLD, g, Transport2D::kStencilWidth);
  const Transport2D op(g, m.field(), FaceVelocity::analytic(VelocityKind::Cellular, 1.0, m.U, g),
                       {1.0, m.D, limiter}, dg.owned());
  auto c0 = dg.create_global();
  dg.fill(c0.get(), [&](long i, long j) { return m.c(g.xc(i), g.yc(j), 0.0); });
  CvodePetsc ode(op, dg, c0.get(), 0.0, tight());
  ode.set_forcing([&](double t, const Box& b, double* f) {
    for (long j = b.ys; j < b.ys + b.ym; ++j)
      for (long i = b.xs; i < b.xs + b.xm; ++i) f[b.offset(i, j)] += m.source(g.xc(i), g.yc(j), t);
  });
  const double T = 0.5;
  ode.advance_to(T);
  const auto c = dg.gather_to_zero(ode.state());
  double l1 = 0.0, linf = 0.0;
  for (long j = 0; j < g.ny; ++j) {
    for (long i = 0; i < g.nx; ++i) {
      const double e = std::fabs(c[j * g.nx + i] - m.c(g.xc(i), g.yc(j), T));
      l1 += e / static_cast<double>(g.cells());
      linf = std::max(linf, e);
    }
  }
  return {l1, linf};
}

}  // namespace

TEST(Manufactured2D, EveryTermConvergesAtSecondOrderInSpace) {
  // Mean pressure (constant S) and local pressure (S = K_p P(y)^(-1/2), the fitted flux's Pe
  // from the exact integral of S).
  for (bool local : {false, true}) {
    const std::vector<double> n{16, 32, 64};
    std::vector<double> l1, linf;
    for (double k : n) {
      const auto [a, b] = mms_error(static_cast<long>(k), Limiter::VanLeer, local);
      l1.push_back(a);
      linf.push_back(b);
    }
    const std::string tag = local ? "local_" : "mean_";
    RecordProperty(tag + "L1", ::testing::PrintToString(l1));
    RecordProperty(tag + "Linf", ::testing::PrintToString(linf));
    RecordProperty(tag + "order_L1", std::to_string(test2d::fitted_order(n, l1)));
    RecordProperty(tag + "order_Linf", std::to_string(test2d::fitted_order(n, linf)));
    EXPECT_GT(test2d::fitted_order(n, l1), 1.9) << tag << ::testing::PrintToString(l1);
    EXPECT_GT(test2d::fitted_order(n, linf), 1.8) << tag << ::testing::PrintToString(linf);
  }
}
