#pragma once
// Direct steady-state solve of the 1D finite-volume system, without time stepping.
//
// At steady state with zero-flux walls every interior face flux vanishes, so
//   rhs(c) = 0,  dy sum_i c_i = c0 h
// is equivalent to (rows of rhs summed from the bottom wall, which removes the conservation
// null space of rhs):
//   F_{i+1/2}(c_i, c_{i+1}) = 0  (i = 0 .. N-2),   dy sum_i c_i - c0 h = 0.
// With F = a c_L (1 - c_R) - b c_R (1 - c_L) and a, b > 0, F = 0 is the same equation as
//   E_i = ln(a c_i (1 - c_{i+1})) - ln(b c_{i+1} (1 - c_i)) = Pe_i + u_i - u_{i+1} = 0
// in the unknowns u = logit(c) (ln(a/b) = Pe exactly). Newton's method on (E, mass row) in u:
// the face rows are linear, the mass row is monotone; u keeps c strictly inside (0, 1) at every
// iterate, which is what makes the solve robust for steep profiles (c ~ e^{-1/lam} at a wall).
// The Jacobian is upper-bidiagonal plus one dense row, solved in O(N) by elimination anchored at
// the interface cell. Steps are backtracked until the residual decreases.

#include <span>
#include <vector>

#include "segmix/numerics/segregation_diffusion_1d.hpp"

namespace segmix::numerics {

struct NewtonOptions {
  double tol = 1e-12;        // -, converged when max |du| and the relative mass error are below
  int max_iterations = 100;  // -
};

struct SteadyResult {
  std::vector<double> c;  // steady cell values
  int iterations = 0;     // Newton iterations taken
  double residual = 0.0;  // max over faces of |F| / (a + b) at the solution (a concentration)
  bool converged = false;
};

/// Solve for the steady profile with mean concentration c0 in (0, 1), starting from the mixed
/// state c = c0. Does not throw on non-convergence: check `converged`.
SteadyResult solve_steady(const SegregationDiffusion1D& op, double c0,
                          const NewtonOptions& options = {});

}  // namespace segmix::numerics
