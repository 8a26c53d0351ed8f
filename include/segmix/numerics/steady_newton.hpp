#pragma once
// Direct steady-state solve of the 1D finite-volume system, without time stepping.
//
// At steady state with zero-flux walls every interior face flux vanishes, so the steady system
//   rhs(c) = 0,  dy sum_i c_i = c0 h
// is solved in its equivalent cumulative form (rows of rhs summed from the bottom wall, which
// removes the conservation null space):
//   G_i(c) = F_{i+1/2}(c_i, c_{i+1}) = 0   (i = 0 .. N-2),   G_{N-1} = dy sum c - c0 h = 0.
// Newton's method on G: the Jacobian is upper-bidiagonal plus one dense row, solved in O(N) by
// elimination anchored at the interface cell (no growth of round-off). Steps are damped so that
// c stays in [0, 1] and the residual decreases.

#include <span>
#include <vector>

#include "segmix/numerics/segregation_diffusion_1d.hpp"

namespace segmix::numerics {

struct NewtonOptions {
  double step_tol = 1e-13;   // -, converged when max |dc| of a full step is below this
  int max_iterations = 200;  // -
};

struct SteadyResult {
  std::vector<double> c;     // steady cell values
  int iterations = 0;        // Newton iterations taken
  double residual = 0.0;     // max |G_i| at the solution (m/s for faces, m for the mass row)
  bool converged = false;
};

/// Solve for the steady profile with mean concentration c0 in (0, 1). Does not throw on
/// non-convergence: check `converged`.
SteadyResult solve_steady(const SegregationDiffusion1D& op, double c0,
                          const NewtonOptions& options = {});

}  // namespace segmix::numerics
