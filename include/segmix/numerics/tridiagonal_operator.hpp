#pragma once
// The interface integrator adapters see: a semi-discrete system dc/dt = f(c) whose Jacobian is
// tridiagonal. It knows nothing about CVODE; the adapters know nothing about the physics.

#include <span>

namespace segmix::numerics {

class TridiagonalOperator {
 public:
  virtual ~TridiagonalOperator() = default;
  virtual std::size_t size() const = 0;
  /// f(c), written into dcdt (same size as c).
  virtual void rhs(std::span<const double> c, std::span<double> dcdt) const = 0;
  /// df_i/dc_{i-1} -> lower[i] (lower[0] unused), df_i/dc_i -> diag[i],
  /// df_i/dc_{i+1} -> upper[i] (upper[n-1] unused).
  virtual void jacobian(std::span<const double> c, std::span<double> lower, std::span<double> diag,
                        std::span<double> upper) const = 0;
};

}  // namespace segmix::numerics
