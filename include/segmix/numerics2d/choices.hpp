#pragma once
// The named choices of the 2D solver, parsed from strings through the 2D key table
// (case_2d.cpp; enums from strings, never integers). Header-only and dependency-free: the
// physics kernels (grid2d.hpp, limiter.hpp) use them without PETSc.

#include <string_view>

namespace segmix::numerics2d {

/// How the streamwise ends x = 0, l behave.
enum class XBoundary {
  Periodic,  // c(x + l, y) = c(x, y): the shear cell of docs/model.md
  Walled,    // zero total normal flux at x = 0 and x = l (a closed box)
};

/// Slope limiter of the MUSCL advection flux (limiter.hpp has the formulas).
enum class Limiter { VanLeer, Koren, Minmod, Upwind };

/// Prescribed velocity field (velocity_field.hpp has the formulas).
enum class VelocityKind { SimpleShear, Uniform, Cellular, None, File };

inline constexpr std::string_view kXBoundaryNames[] = {"periodic", "walled"};
inline constexpr std::string_view kLimiterNames[] = {"van_leer", "koren", "minmod", "upwind"};
inline constexpr std::string_view kVelocityKindNames[] = {"simple_shear", "uniform", "cellular",
                                                          "none", "file"};

inline constexpr std::string_view to_string(XBoundary b) {
  return kXBoundaryNames[static_cast<int>(b)];
}
inline constexpr std::string_view to_string(Limiter l) {
  return kLimiterNames[static_cast<int>(l)];
}
inline constexpr std::string_view to_string(VelocityKind k) {
  return kVelocityKindNames[static_cast<int>(k)];
}

}  // namespace segmix::numerics2d
