#include "segmix/physics/exact_solutions.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <numbers>
#include <stdexcept>
#include "segmix/physics/closures.hpp"
#include "segmix/physics/segregation_index.hpp"

namespace segmix::exact {

namespace {

// 16-point Gauss-Legendre nodes and weights on [-1, 1], computed once by Newton's method on the
// Legendre recurrence (no table to mistype).
struct GaussRule {
  std::array<double, 16> x{}, w{};
  GaussRule() {
    constexpr int n = 16;
    for (int i = 0; i < n; ++i) {
      double z = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5));
      double dp = 0.0;
      for (int iter = 0; iter < 100; ++iter) {
        double p0 = 1.0, p1 = z;
        for (int k = 2; k <= n; ++k) {
          const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        dp = n * (z * p1 - p0) / (z * z - 1.0);
        const double dz = p1 / dp;
        z -= dz;
        if (std::fabs(dz) < 1e-16) break;
      }
      x[i] = z;
      w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
  }
};

const GaussRule& gauss_rule() {
  static const GaussRule rule;
  return rule;
}

}  // namespace

double gauss_legendre(const std::function<double(double)>& f, double a, double b, int panels) {
  const auto& rule = gauss_rule();
  const double width = (b - a) / panels;
  double total = 0.0;
  for (int p = 0; p < panels; ++p) {
    const double mid = a + (p + 0.5) * width, half = 0.5 * width;
    double s = 0.0;
    for (int i = 0; i < 16; ++i) s += rule.w[i] * f(mid + half * rule.x[i]);
    total += s * half;
  }
  return total;
}

// ---- E1 -------------------------------------------------------------------------------------

SteadyConstantS::SteadyConstantS(double lam, double c0) : lam_(lam) {
  if (!(lam > 0.0) || !(c0 > 0.0 && c0 < 1.0)) {
    throw std::invalid_argument("E1 needs lam > 0 and 0 < c0 < 1");
  }
  // ln A = ln(e^{1/lam} - e^{c0/lam}) - ln(e^{c0/lam} - 1). For lam <= 1 each factored to avoid
  // overflow; for lam > 1 the differences of nearly equal exponentials go through expm1 (the
  // first form gives log1p(-1) - log1p(-1) = NaN once 1/lam is below round-off: lam = 1e300).
  if (lam > 1.0) {
    log_A_ = c0 / lam + std::log(std::expm1((1.0 - c0) / lam)) - std::log(std::expm1(c0 / lam));
  } else {
    log_A_ = (1.0 / lam + std::log1p(-std::exp((c0 - 1.0) / lam))) -
             (c0 / lam + std::log1p(-std::exp(-c0 / lam)));
  }
}

double SteadyConstantS::c(double yt) const { return physics::logistic(yt / lam_ - log_A_); }

double SteadyConstantS::segregation_index() const {
  const double m1 = gauss_legendre([&](double y) { return y * c(y); }, 0.0, 1.0, 256);
  const double m0 = gauss_legendre([&](double y) { return c(y); }, 0.0, 1.0, 256);
  return physics::segregation_index({m0, m1}, 1.0);  // in yt = y/h: h = 1
}

// ---- E2 -------------------------------------------------------------------------------------

SteadyVariableS::SteadyVariableS(const VariableSParams& p) : p_(p) {
  if (!(p.c0 > 0.0 && p.c0 < 1.0)) throw std::invalid_argument("E2 needs 0 < c0 < 1");
  const double P_bar = p.P_top + 0.5 * p.rho_B * p.g * p.h;
  if (p.P_crit) {
    if (p.local) {
      y_cut_ = std::clamp(p.h - (*p.P_crit - p.P_top) / (p.rho_B * p.g), 0.0, p.h);
    } else {
      y_cut_ = P_bar > *p.P_crit ? p.h : 0.0;
    }
  }
  // mass(ln A) decreases monotonically from 1 to 0: bracket, then bisect to round-off.
  double lo = -50.0, hi = phi(p.h) + 50.0;
  while (mass(lo) < p.c0) lo -= 50.0;
  while (mass(hi) > p.c0) hi += 50.0;
  for (int it = 0; it < 200 && hi - lo > 1e-15 * std::max(1.0, std::fabs(lo)); ++it) {
    const double mid = 0.5 * (lo + hi);
    (mass(mid) > p.c0 ? lo : hi) = mid;
  }
  log_A_ = 0.5 * (lo + hi);
}

double SteadyVariableS::phi(double y) const {
  if (y <= y_cut_) return 0.0;
  const double scale = 1.0 / (p_.C_D * p_.d_bar * p_.d_bar);
  const double a = p_.inertial_scale;
  if (!p_.local) {
    const double P_bar = p_.P_top + 0.5 * p_.rho_B * p_.g * p_.h;
    return scale * p_.K / (std::sqrt(P_bar) + a) * (y - y_cut_);
  }
  auto P = [&](double yy) { return p_.P_top + p_.rho_B * p_.g * (p_.h - yy); };
  // integral_{y_cut}^{y} (sqrt(P) + a)^{-1} dy = (2/(rho_B g)) (F(u(y_cut)) - F(u(y))),
  // u = sqrt(P), F(u) = u - a ln(u + a)   (docs/model.md E2; a = 0: the manuscript's law)
  auto F = [a](double u) { return a > 0.0 ? u - a * std::log(u + a) : u; };
  return scale * p_.K * 2.0 / (p_.rho_B * p_.g) * (F(std::sqrt(P(y_cut_))) - F(std::sqrt(P(y))));
}

double SteadyVariableS::c(double y) const { return physics::logistic(phi(y) - log_A_); }

double SteadyVariableS::mass(double log_A) const {
  auto f = [&](double y) { return physics::logistic(phi(y) - log_A); };
  double m = 0.0;
  if (y_cut_ > 0.0) m += gauss_legendre(f, 0.0, y_cut_, 64);  // split at the kink
  if (y_cut_ < p_.h) m += gauss_legendre(f, y_cut_, p_.h, 256);
  return m / p_.h;
}

double SteadyVariableS::segregation_index() const {
  auto m = [&](auto&& g) {
    double s = 0.0;
    if (y_cut_ > 0.0) s += gauss_legendre(g, 0.0, y_cut_, 64);
    if (y_cut_ < p_.h) s += gauss_legendre(g, y_cut_, p_.h, 256);
    return s;
  };
  const double m1 = m([&](double y) { return y * c(y); });
  const double m0 = m([&](double y) { return c(y); });
  return physics::segregation_index({m0, m1}, p_.h);
}

// ---- E3 -------------------------------------------------------------------------------------

TransientConstantS::TransientConstantS(double lam, double c0)
    : lam_(lam), c0_(c0), m_(1.0 / (2.0 * lam)), a_((1.0 - 2.0 * c0) / (2.0 * lam)) {}

double TransientConstantS::c(double yt, double tt) const {
  if (tt <= 0.0) return c0_;
  // Everything is scaled by e^{-m} and rewritten so that no two large terms cancel:
  //  * beta = (e^{-a} - cosh m)/sinh m gives 1 + beta = 2 (e^{-a-m} - e^{-2m}) / (1 - e^{-2m})
  //    and 1 - beta = 2 (1 - e^{-a-m}) / (1 - e^{-2m}), so with e_+ = e^{m(y-1)},
  //    e_- = e^{-m(y+1)}:  Theta e^{-m}   = [e_+ (1 + beta) + e_- (1 - beta)] / 2,
  //                        Theta_y e^{-m} = m [e_+ (1 + beta) - e_- (1 - beta)] / 2;
  //  * cosh m + beta sinh m = e^{-a} turns b_n into
  //    b_n e^{-m} = 2 n pi (e^{-m} - s_n e^{-a-m}) [1/(a^2 + n^2 pi^2) - 1/(m^2 + n^2 pi^2)].
  // (Cancellation in the textbook form costs ~e^{m} in relative accuracy: 1e-5 at lam = 0.02.)
  using ld = long double;
  const ld pi = std::numbers::pi_v<long double>;
  const ld m = m_, a = a_, lam = lam_, y = yt;
  const ld e2m = std::exp(-2 * m), eam = std::exp(-a - m), em1 = std::exp(-m);
  const ld one_plus_beta = 2 * (eam - e2m) / (1 - e2m);
  const ld one_minus_beta = 2 * (1 - eam) / (1 - e2m);
  const ld ep = std::exp(m * (y - 1)), en = std::exp(-m * (y + 1));
  ld theta = 0.5L * (ep * one_plus_beta + en * one_minus_beta);
  ld theta_y = 0.5L * m * (ep * one_plus_beta - en * one_minus_beta);
  // Enough terms that exp(-lam n^2 pi^2 tt) < 1e-22 at the last one.
  const long n_max = std::min<long>(
      200000,
      10 + static_cast<long>(std::sqrt(51.0 / (lam_ * std::numbers::pi * std::numbers::pi * tt))));
  const ld decay0 = std::exp(-tt / (4 * lam));
  for (long n = 1; n <= n_max; ++n) {
    const ld npi = n * pi, s = (n % 2 == 0) ? 1 : -1;
    const ld bn = 2 * npi * (em1 - s * eam) * (1 / (a * a + npi * npi) - 1 / (m * m + npi * npi));
    const ld E = decay0 * std::exp(-lam * npi * npi * tt);
    theta += bn * std::sin(npi * y) * E;
    theta_y += bn * npi * std::cos(npi * y) * E;
  }
  return static_cast<double>(0.5L + lam * theta_y / theta);
}

double diffusion_mode_decay(double D, double h, int n, double t) {
  const double k = n * std::numbers::pi / h;
  return std::exp(-D * k * k * t);
}

}  // namespace segmix::exact
