#pragma once
// Neighbour search of the DEM (docs/dem.md section 3): one cell grid, used by the random fill
// and by the Verlet list, and the half Verlet list with its tangential-spring history.
//
//   cell grid  periodic in x (l) and z (w), bounded in y: n_x = floor(l / a) cells of side
//              l / n_x >= a (likewise z), and cells of side a in y from y_0; the slowest axis
//              of the index y, or x for a bed longer than three times its depth (CellOrder).
//              Two spheres closer than a are in the same or adjacent cells (the 27 around
//              one, fewer in y at the ends).
//   Verlet     with a = 2 r_max + skin, particle i lists every j > i with
//              |x_i - x_j| < r_i + r_j + skin (minimum image). No contact is missed while every
//              particle is within skin/2 of where it was at the build.
//   history    at a rebuild the particles are re-sorted by cell, and each pair of the new list
//              takes the spring of the same pair in the old list (looked up by old indices:
//              under the lower old index, with its sign flipped when the new owner is the old
//              neighbour, since n is from j to i); a new pair starts with none. Of the old list
//              only the entries with a nonzero spring are kept for this. Periodic wraps do not
//              touch the springs: the list is keyed by particles, not images.
//   checkpoint the list as it is (offset, neighbour, spring: the entry order fixes the order of
//              every force sum, so a restart must not rebuild it), indices into the
//              particles' arrays in the order the checkpoint stores them (docs/dem.md section 5)

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "segmix/dem/forces.hpp"
#include "segmix/dem/lazy_zero_array.hpp"
#include "segmix/dem/particles.hpp"
#include "segmix/dem/vec3.hpp"

namespace segmix::io {
class H5Group;
}

namespace segmix::dem {

namespace detail {
class Team;
}

/// The order of the cells, and so of the particles sorted by cell: which axis is slowest. The
/// threads' blocks are contiguous runs of particles, so their boundaries are planes normal to
/// the slowest axis: one plane l x w with y slowest (y is bounded), two planes h x w with x
/// slowest (x is periodic: the first and the last layers are neighbours).
enum class CellOrder {
  y_slowest,  // index (i_y n_z + i_z) n_x + i_x
  x_slowest,  // index (i_x n_y + i_y) n_z + i_z
};

/// The cell grid of the box (periodic in x and z, bounded in y), cells of side >= min_side.
struct CellGrid {
  int nx = 1, ny = 1, nz = 1;              // -, cells per direction (each >= 1)
  double csx = 0.0, csy = 0.0, csz = 0.0;  // m, cell sides
  double y0 = 0.0;                         // m, bottom of the first cell layer
  CellOrder order = CellOrder::y_slowest;

  CellGrid() = default;
  /// Cells over [0, l) x [y0, y1] x [0, w).
  CellGrid(double l, double w, double y_lo, double y_hi, double min_side,
           CellOrder order = CellOrder::y_slowest);

  int cells() const noexcept { return nx * ny * nz; }
  /// The index of cell (ix, iy, iz) in the grid's order.
  int compose(int ix, int iy, int iz) const noexcept {
    return order == CellOrder::y_slowest ? (iy * nz + iz) * nx + ix : (ix * ny + iy) * nz + iz;
  }
  /// Cell of a point (coordinates outside the grid are clamped to its edge cells).
  int index(double x, double y, double z) const noexcept {
    const int ix = clamp_index(static_cast<int>(x / csx), nx);
    const int iz = clamp_index(static_cast<int>(z / csz), nz);
    const int iy = clamp_index(static_cast<int>((y - y0) / csy), ny);
    return compose(ix, iy, iz);
  }
  /// Visit the cells adjacent to `cell` (itself included), in the grid's order (slowest axis
  /// outermost); periodic in x and z, clipped in y. With fewer than 3 cells in x or z a cell is
  /// visited more than once.
  template <class F>
  void for_each_adjacent(int cell, F&& visit) const {
    if (order == CellOrder::y_slowest) {
      const int ix = cell % nx, iz = (cell / nx) % nz, iy = cell / (nx * nz);
      for (int jy = std::max(0, iy - 1); jy <= std::min(ny - 1, iy + 1); ++jy)
        for (int oz = -1; oz <= 1; ++oz)
          for (int ox = -1; ox <= 1; ++ox)
            visit(compose((ix + ox + nx) % nx, jy, (iz + oz + nz) % nz));
    } else {
      const int iz = cell % nz, iy = (cell / nz) % ny, ix = cell / (nz * ny);
      for (int ox = -1; ox <= 1; ++ox)
        for (int jy = std::max(0, iy - 1); jy <= std::min(ny - 1, iy + 1); ++jy)
          for (int oz = -1; oz <= 1; ++oz)
            visit(compose((ix + ox + nx) % nx, jy, (iz + oz + nz) % nz));
    }
  }

 private:
  static int clamp_index(int i, int n) noexcept { return i < 0 ? 0 : (i >= n ? n - 1 : i); }
};

/// Half neighbour list (CSR): particle i lists the j > i within r_i + r_j + skin, each entry
/// with its tangential spring (oriented with n from j to i); and the per-particle contact sums
/// of the step in progress (forces.hpp).
struct NeighbourList {
  std::vector<std::int64_t> offset;     // size N+1
  std::vector<std::int32_t> neighbour;  // j of each entry
  std::vector<Vec3> spring;             // m, tangential spring beta of entry (i, j)
  // derived from the above (sized by Neighbours::size_derived_arrays), not state:
  std::vector<PairForce> pair;      // per entry, the pair force of the last step that stored them
  std::vector<std::int32_t> owner;  // per entry, its row i (for passes over flat entries)
  // per particle, the fixed-point sums of the current step's contacts (forces.hpp): 6 each
  // (force, n x F_t), from the rows of its own thread's block (zero between steps) and from
  // lower blocks (cross, valid where flagged in crossed, which is zero between steps; only the
  // particles above a block boundary are ever written, so its pages are mapped on first write)
  std::vector<std::int64_t> sums;
  LazyZeroArray cross;
  std::vector<std::uint8_t> crossed;
};

/// a + b modulo 2^64 (as unsigned integers): the one addition of the fixed-point contact sums,
/// defined even when a blow-up's -2^63 overflows a sum (the stability checks then report it).
inline std::int64_t wrapping_add(std::int64_t a, std::int64_t b) {
  return static_cast<std::int64_t>(static_cast<std::uint64_t>(a) + static_cast<std::uint64_t>(b));
}

/// Where one thread's pass A adds its contacts (forces.hpp): the list's own sums, and from row
/// `cross_from` on (a higher thread's block) the cross sums, flagged per particle; atomically
/// when several lower blocks may add to one particle's (`shared`: more than two threads, and
/// the owner zeroes them as it takes them; with two, only the lower block writes the upper
/// one's cross sums, its first contact of the step storing where the flag is clear, and the
/// scheduler's waits order its pass A against the owner's pass B). Plain pointers, taken once per
/// pass: the accumulation is the pass's innermost loop.
struct ContactSums {
  std::int64_t* own;
  std::int64_t* cross;
  std::uint8_t* crossed;
  std::int64_t cross_from;
  bool shared;
  ContactSums(NeighbourList& l, std::int64_t from, bool shared_cross)
      : own(l.sums.data()),
        cross(l.cross.data()),
        crossed(l.crossed.data()),
        cross_from(from),
        shared(shared_cross) {}
  /// Add one contact's six components in force units (force on i, n x F_t) to the sums of i
  /// (+F, +arm) and j (-F, +arm): the one implementation of the accumulation, for both kernels.
  /// (Added modulo 2^64, as unsigned integers: a sum that a blow-up's -2^63 overflows stays
  /// defined, and wrong, which the stability checks then report.)
  void add(std::int32_t i, std::int32_t j, const std::int64_t (&q)[6]) const {
    auto plus = [](std::int64_t& s, std::int64_t v) { s = wrapping_add(s, v); };
    auto minus = [](std::int64_t& s, std::int64_t v) {
      s = wrapping_add(s, static_cast<std::int64_t>(0 - static_cast<std::uint64_t>(v)));
    };
    std::int64_t* si = own + 6 * static_cast<std::size_t>(i);
    for (int c = 0; c < 6; ++c) plus(si[c], q[c]);
    if (j < cross_from) {
      std::int64_t* sj = own + 6 * static_cast<std::size_t>(j);
      minus(sj[0], q[0]), minus(sj[1], q[1]), minus(sj[2], q[2]);
      plus(sj[3], q[3]), plus(sj[4], q[4]), plus(sj[5], q[5]);
      return;
    }
    std::int64_t* sj = cross + 6 * static_cast<std::size_t>(j);
    if (!shared) {
      // the first contact of the step stores, the others add: the owner only clears the flag,
      // so that these lines, which the owner reads, are not also written back by it (one
      // transfer between the cores per line and step, not two; docs/dem.md section 8)
      if (crossed[j]) {
        minus(sj[0], q[0]), minus(sj[1], q[1]), minus(sj[2], q[2]);
        plus(sj[3], q[3]), plus(sj[4], q[4]), plus(sj[5], q[5]);
        return;
      }
      for (int c = 0; c < 3; ++c)
        sj[c] = static_cast<std::int64_t>(0 - static_cast<std::uint64_t>(q[c]));
      for (int c = 3; c < 6; ++c) sj[c] = q[c];
      crossed[j] = 1;
      return;
    }
    // (the atomic builtins wrap like unsigned arithmetic: no overflow question)
    for (int c = 0; c < 3; ++c) __atomic_fetch_sub(sj + c, q[c], __ATOMIC_RELAXED);
    for (int c = 3; c < 6; ++c) __atomic_fetch_add(sj + c, q[c], __ATOMIC_RELAXED);
    __atomic_store_n(crossed + j, std::uint8_t{1}, __ATOMIC_RELAXED);
  }
};

/// The Verlet list of a particle set and its rebuild (re-sort by cell, candidate search,
/// spring carry-over). Owns the list and the scratch buffers of the rebuild, so the time loop
/// allocates nothing once they have grown.
class Neighbours {
 public:
  explicit Neighbours(double skin) : skin_(skin) {}

  double skin() const noexcept { return skin_; }
  /// The cell order of the last rebuild (y_slowest before the first).
  CellOrder order() const noexcept { return cell_order_; }
  const NeighbourList& list() const noexcept { return list_; }
  NeighbourList& list() noexcept { return list_; }

  /// Re-sort the particles by cell and rebuild the list, carrying the springs over; the
  /// reference positions (x_ref) become the current ones. The candidate search and the spring
  /// transfer run on `team`, member t over the particles [split[t], split[t+1]). The wall
  /// grains keep their rows (the first `grains.bottom`, the last `grains.top`), each group
  /// sorted by cell among itself. `kernel` (scalar or avx512, resolved) is the candidate test's
  /// implementation where the rows are in cell order (no wall grains): the same list either way.
  void rebuild(Particles& p, const PeriodicBox& box, detail::Team& team,
               std::span<const std::int64_t> split, WallGrains grains = {},
               PairKernel kernel = PairKernel::scalar);
  /// Size the derived arrays (the pair forces, the entries' rows, the zeroed contact sums) from
  /// offset/neighbour (after a rebuild or a restore).
  void size_derived_arrays(std::size_t particles);

  std::size_t memory_bytes() const;

  /// Write the list (offset, neighbour, spring) to the checkpoint group `g`.
  void write_checkpoint(const io::H5Group& g) const;
  /// Read the list written by write_checkpoint for `particles` particles, and index it (the
  /// reverse index). A list never built (no offsets) is accepted if `may_be_unbuilt` (a
  /// rebuild is pending). Throws config::InputError, leaving the list as it was, if it is not
  /// a half list of those particles (offsets not rising from 0 to the entry count, a
  /// neighbour j not above its row i, springs of another length).
  void read_checkpoint(const io::H5Group& g, std::size_t particles, bool may_be_unbuilt);

 private:
  double skin_;
  CellOrder cell_order_ = CellOrder::y_slowest;
  NeighbourList list_;
  /// Copy the entries of list_ with a nonzero spring to old_list_ (before a rebuild).
  void keep_touching_entries();
  // The previous list's entries with a spring, for the spring transfer (its old indices).
  struct PreviousList {
    std::vector<std::int64_t> offset;
    std::vector<std::int32_t> neighbour;
    std::vector<Vec3> spring;
  } old_list_;
  // scratch buffers of the rebuild, kept between rebuilds (releasing them and the list's
  // derived arrays at each rebuild did not lower the 100k cell's peak RSS and cost 1-2 % of
  // speed, most likely in page faults: docs/dem.md section 8)
  std::vector<std::int32_t> cell_of_, cell_start_, order_, tmp_count_;
  // with wall grains, whose rows are not in cell order: the rows of each cell, by cell
  std::vector<std::int32_t> search_start_, search_row_;
  std::vector<std::vector<std::int32_t>> candidates_;  // per team member, its rows' candidates
  std::vector<double> scratch_d_;
  std::vector<std::int32_t> scratch_i_;
};

}  // namespace segmix::dem
