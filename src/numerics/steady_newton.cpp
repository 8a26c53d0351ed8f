#include "segmix/numerics/steady_newton.hpp"

#include <algorithm>
#include <cmath>

#include "segmix/physics/closures.hpp"

namespace segmix::numerics {

namespace {

struct State {
  std::vector<double> u, c;
  std::vector<double> E;  // N-1 face rows
  double mass = 0.0;      // mass row: dy sum c - c0 h, divided by h (a concentration)
  double norm = 0.0;      // max(|E_i|, |mass| / c0)
};

void evaluate(std::span<const double> peclet, double dy, double h, double c0, State& s) {
  const std::size_t n = s.u.size();
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) sum += (s.c[i] = physics::logistic(s.u[i]));
  double norm = 0.0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    s.E[i] = peclet[i] + s.u[i] - s.u[i + 1];
    norm = std::max(norm, std::fabs(s.E[i]));
  }
  s.mass = (dy * sum - c0 * h) / h;
  s.norm = std::max(norm, std::fabs(s.mass) / c0);
}

}  // namespace

SteadyResult solve_steady(const SegregationDiffusion1D& op, double c0,
                          const NewtonOptions& options) {
  const std::size_t n = op.size();
  const double dy = op.grid().dy(), h = op.grid().height;
  const auto peclet = op.face_peclet();
  State s{std::vector<double>(n, std::log(c0 / (1.0 - c0))), std::vector<double>(n),
          std::vector<double>(n - 1), 0.0, 0.0};
  State trial = s;
  evaluate(peclet, dy, h, c0, s);
  std::vector<double> p(n), q(n), d(n);
  SteadyResult out;

  for (int it = 1; it <= options.max_iterations; ++it) {
    out.iterations = it;
    // Rows: d_i - d_{i+1} = -E_i (face i), (dy/h) sum_j c_j (1 - c_j) d_j = -mass.
    // d = p + theta q with d_k = theta at the anchor k (largest c(1-c): the interface).
    std::size_t k = 0;
    double best = -1.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double w = s.c[i] * (1.0 - s.c[i]);
      if (w > best) best = w, k = i;
    }
    p[k] = 0.0;
    q[k] = 1.0;
    for (std::size_t i = k; i + 1 < n; ++i) p[i + 1] = p[i] + s.E[i], q[i + 1] = q[i];
    for (std::size_t i = k; i-- > 0;) p[i] = p[i + 1] - s.E[i], q[i] = q[i + 1];
    double sp = 0.0, sq = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double w = s.c[i] * (1.0 - s.c[i]) * dy / h;
      sp += w * p[i];
      sq += w * q[i];
    }
    const double theta = (-s.mass - sp) / sq;
    // sq = 0 when every cell is at c = 0 or 1 in double precision (a logit span beyond ~700):
    // no Newton step exists. Stop unconverged rather than step to NaN (std::max would hide it).
    if (!std::isfinite(theta)) break;
    double step = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      step = std::max(step, std::fabs(d[i] = p[i] + theta * q[i]));

    if (step < options.tol) {  // the full step is at round-off level: take it and stop
      for (std::size_t i = 0; i < n; ++i) s.u[i] += d[i];
      evaluate(peclet, dy, h, c0, s);
      out.converged = true;
      break;
    }
    // Backtracking: the full Newton step first, halved until the residual decreases.
    double lambda = 1.0;
    for (int back = 0; back < 60; ++back, lambda *= 0.5) {
      for (std::size_t i = 0; i < n; ++i) trial.u[i] = s.u[i] + lambda * d[i];
      evaluate(peclet, dy, h, c0, trial);
      if (trial.norm < s.norm || trial.norm == 0.0) break;
    }
    if (!std::isfinite(trial.norm)) break;  // never accept a non-finite iterate
    std::swap(s, trial);
    if (lambda * step == 0.0) break;  // no representable progress
  }
  // Report the residual in the operator's own (flux) form, scaled to a concentration.
  const auto faces = op.faces();
  for (std::size_t i = 0; i + 1 < n; ++i) {
    out.residual = std::max(out.residual, std::fabs(face_flux(faces[i], s.c[i], s.c[i + 1])) /
                                              (faces[i].a + faces[i].b));
  }
  // A result with a non-finite value is never a solution, whatever the step test said.
  const bool finite =
      std::isfinite(out.residual) &&
      std::all_of(s.c.begin(), s.c.end(), [](double v) { return std::isfinite(v); });
  out.converged = out.converged && finite;
  out.c = std::move(s.c);
  return out;
}

}  // namespace segmix::numerics
