#include "segmix/numerics/steady_newton.hpp"

#include <algorithm>
#include <cmath>

namespace segmix::numerics {

namespace {

struct Residual {
  std::vector<double> G;  // N entries: N-1 face fluxes, then the mass row
  double norm = 0.0;      // max |G_i| with the mass row scaled by 1/dy to the same units as c
};

void residual(const SegregationDiffusion1D& op, std::span<const double> c, double target_amount,
              Residual& r) {
  const auto faces = op.faces();
  const std::size_t n = c.size();
  const double dy = op.grid().dy();
  double norm = 0.0;
  double sum = 0.0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    r.G[i] = face_flux(faces[i], c[i], c[i + 1]);
    // Scale fluxes by dy/D-like face conductance so all rows compare as concentrations.
    norm = std::max(norm, std::fabs(r.G[i]) / (faces[i].a + faces[i].b));
  }
  for (double v : c) sum += v;
  r.G[n - 1] = dy * sum - target_amount;
  r.norm = std::max(norm, std::fabs(r.G[n - 1]) / op.grid().height);
}

// Solve J d = -G where rows 0..N-2 are bidiagonal (J_ii d_i + J_i,i+1 d_i+1 = -G_i) and row N-1
// is dy * sum(d) = -G_{N-1}. d = p + theta q with d_k = theta at the anchor k; recurse up and
// down from k, then fix theta with the mass row.
void newton_direction(const SegregationDiffusion1D& op, std::span<const double> c,
                      std::span<const double> G, std::span<double> p, std::span<double> q,
                      std::span<double> d) {
  const auto faces = op.faces();
  const std::size_t n = c.size();
  std::size_t k = 0;
  double best = -1.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double w = c[i] * (1.0 - c[i]);
    if (w > best) best = w, k = i;
  }
  p[k] = 0.0;
  q[k] = 1.0;
  for (std::size_t i = k; i + 1 < n; ++i) {  // upward: d_{i+1} from row i
    const double Jl = face_flux_dcL(faces[i], c[i + 1]);
    const double Jr = face_flux_dcR(faces[i], c[i]);
    p[i + 1] = (-G[i] - Jl * p[i]) / Jr;
    q[i + 1] = -Jl * q[i] / Jr;
  }
  for (std::size_t i = k; i-- > 0;) {  // downward: d_i from row i
    const double Jl = face_flux_dcL(faces[i], c[i + 1]);
    const double Jr = face_flux_dcR(faces[i], c[i]);
    p[i] = (-G[i] - Jr * p[i + 1]) / Jl;
    q[i] = -Jr * q[i + 1] / Jl;
  }
  const double dy = op.grid().dy();
  double sp = 0.0, sq = 0.0;
  for (std::size_t i = 0; i < n; ++i) sp += p[i], sq += q[i];
  const double theta = (-G[n - 1] / dy - sp) / sq;
  for (std::size_t i = 0; i < n; ++i) d[i] = p[i] + theta * q[i];
}

}  // namespace

SteadyResult solve_steady(const SegregationDiffusion1D& op, double c0,
                          const NewtonOptions& options) {
  const std::size_t n = op.size();
  const double target = c0 * op.grid().height;
  SteadyResult out;
  out.c.assign(n, c0);  // start from the mixed state: the solve owes nothing to the answer
  std::vector<double> p(n), q(n), d(n), trial(n);
  Residual r{std::vector<double>(n), 0.0}, rt{std::vector<double>(n), 0.0};
  residual(op, out.c, target, r);

  for (int it = 1; it <= options.max_iterations; ++it) {
    newton_direction(op, out.c, r.G, p, q, d);
    double full_step = 0.0;
    for (double v : d) full_step = std::max(full_step, std::fabs(v));
    if (full_step < options.step_tol) {  // converged: take the last (tiny) full step
      for (std::size_t i = 0; i < n; ++i) out.c[i] += d[i];
      residual(op, out.c, target, r);
      out.iterations = it;
      out.converged = true;
      break;
    }
    // Fraction to the boundary: never step onto or past c = 0 or c = 1.
    double s = 1.0;
    for (std::size_t i = 0; i < n; ++i) {
      if (d[i] < 0.0) s = std::min(s, 0.99 * out.c[i] / -d[i]);
      if (d[i] > 0.0) s = std::min(s, 0.99 * (1.0 - out.c[i]) / d[i]);
    }
    // Backtrack until the residual decreases (a full step always tried first).
    for (int back = 0; back < 40; ++back) {
      for (std::size_t i = 0; i < n; ++i) trial[i] = out.c[i] + s * d[i];
      residual(op, trial, target, rt);
      if (rt.norm < r.norm || rt.norm == 0.0) break;
      s *= 0.5;
    }
    double step = 0.0;
    for (std::size_t i = 0; i < n; ++i) step = std::max(step, std::fabs(trial[i] - out.c[i]));
    std::swap(out.c, trial);
    std::swap(r, rt);
    out.iterations = it;
    if (step == 0.0) break;  // no progress possible: report non-convergence
  }
  out.residual = r.norm;
  return out;
}

}  // namespace segmix::numerics
