#pragma once
// Uniform cell-centred x-y grid of the 2D solver: cell (i, j) covers
// [i dx, (i+1) dx] x [j dy, (j+1) dy], dx = l / nx, dy = h / ny, centre ((i+1/2) dx, (j+1/2) dy).
// x is periodic (length l) or walled; y is walled (0 <= y <= h) as in 1D.
// Arrays over cells are stored row-major [y][x] (x fastest), PETSc's DMDA natural ordering.

#include <cstddef>

#include "segmix/numerics2d/choices.hpp"

namespace segmix::numerics2d {

struct Grid2D {
  long nx = 0;          // -, cells along x, >= 3
  long ny = 0;          // -, cells along y, >= 3
  double length = 0.0;  // m, domain [0, length] in x
  double height = 0.0;  // m, domain [0, height] in y
  XBoundary x_boundary = XBoundary::Periodic;

  double dx() const { return length / static_cast<double>(nx); }
  double dy() const { return height / static_cast<double>(ny); }
  double xc(long i) const { return (static_cast<double>(i) + 0.5) * dx(); }
  double yc(long j) const { return (static_cast<double>(j) + 0.5) * dy(); }
  double xf(long i) const { return static_cast<double>(i) * dx(); }  // face i, i = 0..nx
  double yf(long j) const { return static_cast<double>(j) * dy(); }  // face j, j = 0..ny
  std::size_t cells() const { return static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny); }
};

/// A rectangle of cells [xs, xs + xm) x [ys, ys + ym) in global indices: the cells one process
/// owns, or the same plus its ghost layer (then xs may be negative in a periodic direction).
struct Box {
  long xs = 0, ys = 0;  // first cell
  long xm = 0, ym = 0;  // extent
  /// Offset of cell (i, j) in a row-major array covering this box.
  std::size_t offset(long i, long j) const {
    return static_cast<std::size_t>((j - ys) * xm + (i - xs));
  }
  std::size_t size() const { return static_cast<std::size_t>(xm * ym); }
};

}  // namespace segmix::numerics2d
