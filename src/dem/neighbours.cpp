// Neighbour search (include/segmix/dem/neighbours.hpp): the cell grid, the half Verlet list
// and the spring carry-over at each rebuild.
//
//   candidates of i: every j > i in the cells adjacent to i's cell with
//                    |wrap(x_i - x_j)| < r_i + r_j + skin, in cell-visit order (tested 8 rows
//                    at a time with AVX-512 where the pair kernel is avx512, the same rows)
//   springs:         beta_new(i, j) = beta_old(o_i, o_j) if the old list stored the pair under
//                    o_i, -beta_old(o_j, o_i) if under o_j, 0 otherwise (o = old index)
//
// The order of the entries (cells visited in the grid's order, particles in cell order) fixes
// which particle of each pair owns it, so it must not depend on the threads: each member fills
// the rows of its own block, and the result is the same list whatever the partition.
#include "segmix/dem/neighbours.hpp"

#include <fmt/format.h>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "detail/team.hpp"
#include "segmix/io/hdf5_group.hpp"

namespace segmix::dem {

namespace {
/// Append to `out`, in order, the rows j of [lo, hi) closer to particle i (xi, yi, zi, radius
/// ri) than r_i + r_j + skin: |wrap(x_i - x_j)|^2 < (r_i + r_j + skin)^2, the test of
/// spheres_touch on box.branch. The scalar form is that test row by row; the AVX-512 form
/// tests 8 rows at once with the same IEEE operations in the same order (wrap_dx's subtraction
/// or addition of l where |d| > l/2, the squares summed x, y, z; this file is compiled without
/// contraction), so both give the same rows.
struct RowRun {
  std::int32_t lo, hi;  // rows [lo, hi)
};

void append_within_skin_scalar(const Particles& p, const RowRun* runs, int n_runs, double xi,
                               double yi, double zi, double ri, double skin, const PeriodicBox& box,
                               std::vector<std::int32_t>& out) {
  for (int r = 0; r < n_runs; ++r)
    for (std::int32_t j = runs[r].lo; j < runs[r].hi; ++j)
      if (spheres_touch(box.branch(xi, yi, zi, p.x[j], p.y[j], p.z[j]), ri + p.radius[j] + skin))
        out.push_back(j);
}

#if defined(__x86_64__)
__attribute__((target("avx512f"))) void append_within_skin_avx512(
    const Particles& p, const RowRun* runs, int n_runs, double xi, double yi, double zi, double ri,
    double skin, const PeriodicBox& box, std::vector<std::int32_t>& out) {
  const __m512d vxi = _mm512_set1_pd(xi), vyi = _mm512_set1_pd(yi), vzi = _mm512_set1_pd(zi);
  const __m512d vri = _mm512_set1_pd(ri), vskin = _mm512_set1_pd(skin);
  const __m512d vl = _mm512_set1_pd(box.length), vhl = _mm512_set1_pd(box.half_l);
  const __m512d vw = _mm512_set1_pd(box.width), vhw = _mm512_set1_pd(box.half_w);
  const __m512d vnhl = _mm512_set1_pd(-box.half_l), vnhw = _mm512_set1_pd(-box.half_w);
  for (int r = 0; r < n_runs; ++r) {
    const std::int32_t hi = runs[r].hi;
    for (std::int32_t q0 = runs[r].lo; q0 < hi; q0 += 8) {
      const int m = std::min<std::int32_t>(8, hi - q0);
      const auto live = static_cast<__mmask8>((1u << m) - 1u);  // the rows below hi
      const __m512d xj = _mm512_maskz_loadu_pd(live, p.x.data() + q0);
      const __m512d yj = _mm512_maskz_loadu_pd(live, p.y.data() + q0);
      const __m512d zj = _mm512_maskz_loadu_pd(live, p.z.data() + q0);
      const __m512d rj = _mm512_maskz_loadu_pd(live, p.radius.data() + q0);
      __m512d dx = _mm512_sub_pd(vxi, xj);
      dx = _mm512_mask_sub_pd(dx, _mm512_cmp_pd_mask(dx, vhl, _CMP_GT_OQ), dx, vl);
      dx = _mm512_mask_add_pd(dx, _mm512_cmp_pd_mask(dx, vnhl, _CMP_LT_OQ), dx, vl);
      const __m512d dy = _mm512_sub_pd(vyi, yj);
      __m512d dz = _mm512_sub_pd(vzi, zj);
      dz = _mm512_mask_sub_pd(dz, _mm512_cmp_pd_mask(dz, vhw, _CMP_GT_OQ), dz, vw);
      dz = _mm512_mask_add_pd(dz, _mm512_cmp_pd_mask(dz, vnhw, _CMP_LT_OQ), dz, vw);
      const __m512d d2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                                       _mm512_mul_pd(dz, dz));
      const __m512d rs = _mm512_add_pd(_mm512_add_pd(vri, rj), vskin);
      unsigned near = _mm512_mask_cmp_pd_mask(live, d2, _mm512_mul_pd(rs, rs), _CMP_LT_OQ);
      for (; near != 0; near &= near - 1u) out.push_back(q0 + __builtin_ctz(near));
    }
  }
}
#endif
}  // namespace

CellGrid::CellGrid(double l, double w, double y_lo, double y_hi, double min_side,
                   CellOrder cell_order)
    : nx(std::max(1, static_cast<int>(std::floor(l / min_side)))),
      ny(std::max(1, static_cast<int>(std::floor((y_hi - y_lo) / min_side)) + 1)),
      nz(std::max(1, static_cast<int>(std::floor(w / min_side)))),
      csx(l / nx),
      csy(min_side),
      csz(w / nz),
      y0(y_lo),
      order(cell_order) {}

void Neighbours::size_derived_arrays(std::size_t n) {
  const std::size_t m = list_.neighbour.size();
  // 32-bit entry indices (owner, the AVX-512 kernel's lanes)
  if (m > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
    throw std::length_error(fmt::format(
        "dem: the neighbour list has {} entries, more than the 2^31 - 1 it can index", m));
  list_.pair.resize(m);
  list_.sums.assign(6 * n, 0);
  list_.cross.assign_zeros(6 * n);
  list_.crossed.assign(n, 0);
  list_.owner.resize(m);
  for (std::size_t i = 0; i < n; ++i)
    std::fill(list_.owner.begin() + list_.offset[i], list_.owner.begin() + list_.offset[i + 1],
              static_cast<std::int32_t>(i));
}

void Neighbours::keep_touching_entries() {
  // Only the entries with a spring (pairs touching at some step since they were listed) carry
  // anything to the new list: the others would give it a zero spring, as a pair not found
  // does. Under half of the entries touch (docs/dem.md section 8).
  const NeighbourList& l = list_;
  old_list_.offset.resize(l.offset.size());
  old_list_.neighbour.clear();
  old_list_.spring.clear();
  if (l.offset.empty()) return;
  old_list_.offset[0] = 0;
  for (std::size_t i = 0; i + 1 < l.offset.size(); ++i) {
    for (std::int64_t k = l.offset[i]; k < l.offset[i + 1]; ++k) {
      const Vec3& s = l.spring[static_cast<std::size_t>(k)];
      if (s.x != 0.0 || s.y != 0.0 || s.z != 0.0) {
        old_list_.neighbour.push_back(l.neighbour[static_cast<std::size_t>(k)]);
        old_list_.spring.push_back(s);
      }
    }
    old_list_.offset[i + 1] = static_cast<std::int64_t>(old_list_.neighbour.size());
  }
}

void Neighbours::rebuild(Particles& p, const PeriodicBox& box, detail::Team& tm,
                         std::span<const std::int64_t> split, WallGrains grains,
                         PairKernel kernel) {
  const std::size_t n = p.size();
  if (n == 0) {
    list_.offset.assign(1, 0);
    return;
  }
  const double rmax = *std::max_element(p.radius.begin(), p.radius.end());
  const double skin = skin_;
  const double cs = 2.0 * rmax + skin;
  if (std::floor(box.length / cs) < 3 || std::floor(box.width / cs) < 3) {
    std::ostringstream m;
    m << "dem: the periodic box (" << box.length << " x " << box.width
      << " m) must be at least 3 cells of 2 r_max + skin = " << cs << " m in x and z";
    throw std::invalid_argument(m.str());
  }
  const auto [ymin_it, ymax_it] = std::minmax_element(p.y.begin(), p.y.end());
  // The order of the particles decides where the threads' blocks meet (CellOrder), so it
  // is chosen from the geometry alone, never from the thread count: x slowest where the bed
  // is longer than three times its depth (the manuscript's 280 mm cell, the 100k cell), y
  // slowest otherwise. Measured side by side (docs/dem.md section 8, "Where the threads'
  // blocks meet"): on 2 threads the manuscript cell +19 % and the 100k cell +11 % with x
  // slowest, 1 thread unchanged; on the peer cell (60 x 25 mm) y slowest is the faster.
  const double depth = *ymax_it - *ymin_it + 2.0 * rmax;
  cell_order_ = box.length > 3.0 * depth ? CellOrder::x_slowest : CellOrder::y_slowest;
  const CellGrid grid(box.length, box.width, *ymin_it, *ymax_it, cs, cell_order_);
  const int ncell = grid.cells();
  auto cell_index = [&](std::size_t i) { return grid.index(p.x[i], p.y[i], p.z[i]); };

  // Counting sort of the particles by key: the cell, or with wall grains the cell offset by
  // the group (bottom grains, free particles, top grains), so that each group keeps its rows.
  const bool glued = grains.any();
  const std::size_t top_begin = n - grains.top;
  const int nkey = glued ? 3 * ncell : ncell;
  auto key_of = [&](std::size_t i) {
    const int cell = cell_index(i);
    if (!glued) return cell;
    return cell + (i < grains.bottom ? 0 : (i < top_begin ? ncell : 2 * ncell));
  };
  cell_of_.resize(n);
  cell_start_.assign(static_cast<std::size_t>(nkey) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const int key = key_of(i);
    cell_of_[i] = key;
    ++cell_start_[key + 1];
  }
  for (int c = 0; c < nkey; ++c) cell_start_[c + 1] += cell_start_[c];
  order_.resize(n);
  {
    // stable placement: scratch_i_ used as the running cursor per key
    scratch_i_.assign(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      order_[scratch_i_[cell_of_[i]]++] = static_cast<std::int32_t>(i);
  }
  // Reorder the particles by cell; the old list keeps old indices, order_ maps new -> old.
  p.permute(order_, scratch_d_, scratch_i_);
  for (std::size_t i = 0; i < n; ++i) cell_of_[i] = cell_index(i);
  // The rows of each cell for the candidate search: with wall grains a cell's rows lie in
  // three runs (one per group), merged here in row order; without, they are one run.
  const std::int32_t* cell_start = cell_start_.data();
  const std::int32_t* cell_row = nullptr;  // identity
  if (glued) {
    search_start_.assign(static_cast<std::size_t>(ncell) + 1, 0);
    for (std::size_t i = 0; i < n; ++i) ++search_start_[cell_of_[i] + 1];
    for (int c = 0; c < ncell; ++c) search_start_[c + 1] += search_start_[c];
    search_row_.resize(n);
    scratch_i_.assign(search_start_.begin(), search_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      search_row_[scratch_i_[cell_of_[i]]++] = static_cast<std::int32_t>(i);
    cell_start = search_start_.data();
    cell_row = search_row_.data();
  }
  keep_touching_entries();
  const bool have_old = old_list_.offset.size() == n + 1;

  // Candidate pairs: every j > i in the adjacent cells closer than r_i + r_j + skin, each
  // member appending its rows' candidates, in row order, to its own buffer.
  candidates_.resize(static_cast<std::size_t>(tm.size()));
  tmp_count_.resize(n);
  // Without wall grains the rows are the cells' runs in cell order: a cell before i's then holds
  // only rows below i, and i's own cell its rows after i from i + 1, so the search tests each
  // cell's run after i whole, in the vectorised test; with them (each cell's rows in up to three
  // runs) it tests row by row. The same entries in the same order either way. (The peer cell
  // rebuilds about every 75 steps; its candidate search took 12.5 % of its one-thread time,
  // docs/dem.md section 8.)
  const bool wide = kernel == PairKernel::avx512;
  // One row's candidates, appended to `mine`: in cell order, or row by row.
  auto row_in_cell_order = [&](std::int64_t ii, double xi, double yi, double zi, double ri,
                               std::vector<std::int32_t>& mine) {
    // the runs of rows to test, in visit order; neighbouring cells along the fastest axis are
    // one run
    const int own = cell_of_[static_cast<std::size_t>(ii)];
    RowRun runs[27];
    int n_runs = 0;
    grid.for_each_adjacent(own, [&](int c2) {
      if (c2 < own) return;
      const std::int32_t lo = c2 == own ? static_cast<std::int32_t>(ii) + 1 : cell_start[c2];
      const std::int32_t hi = cell_start[c2 + 1];
      if (lo >= hi) return;
      if (n_runs > 0 && runs[n_runs - 1].hi == lo)
        runs[n_runs - 1].hi = hi;
      else
        runs[n_runs++] = {lo, hi};
    });
#if defined(__x86_64__)
    if (wide) {
      append_within_skin_avx512(p, runs, n_runs, xi, yi, zi, ri, skin, box, mine);
      return;
    }
#endif
    append_within_skin_scalar(p, runs, n_runs, xi, yi, zi, ri, skin, box, mine);
  };
  auto row_by_row = [&](std::int64_t ii, double xi, double yi, double zi, double ri,
                        std::vector<std::int32_t>& mine) {
    const std::size_t i = static_cast<std::size_t>(ii);
    grid.for_each_adjacent(cell_of_[i], [&](int c2) {
      for (std::int32_t q = cell_start[c2]; q < cell_start[c2 + 1]; ++q) {
        const std::int32_t jj = cell_row[q];
        const std::size_t j = static_cast<std::size_t>(jj);
        if (j <= i) continue;  // half list: each pair under its lower index
        // closer than the skin: a candidate contact
        if (spheres_touch(box.branch(xi, yi, zi, p.x[j], p.y[j], p.z[j]), ri + p.radius[j] + skin))
          mine.push_back(jj);
      }
    });
  };
  auto search = [&](int t, auto candidates_of_row) {
    std::vector<std::int32_t>& mine = candidates_[static_cast<std::size_t>(t)];
    mine.clear();
    for (std::int64_t ii = split[t]; ii < split[t + 1]; ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      const std::size_t before = mine.size();
      candidates_of_row(ii, p.x[i], p.y[i], p.z[i], p.radius[i], mine);
      tmp_count_[i] = static_cast<std::int32_t>(mine.size() - before);
    }
  };
  auto find_candidates = [&](int t) {
    if (cell_row)
      search(t, row_by_row);
    else
      search(t, row_in_cell_order);
  };
  tm.run(find_candidates);
  list_.offset.resize(n + 1);
  list_.offset[0] = 0;
  for (std::size_t i = 0; i < n; ++i) list_.offset[i + 1] = list_.offset[i] + tmp_count_[i];
  const std::size_t total = static_cast<std::size_t>(list_.offset[n]);
  list_.neighbour.resize(total);
  list_.spring.resize(total);
  auto carry_springs = [&](int t) {
    const std::vector<std::int32_t>& mine = candidates_[static_cast<std::size_t>(t)];
    std::size_t next = 0;  // this member's rows' candidates, in row order
    for (std::int64_t ii = split[t]; ii < split[t + 1]; ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      const std::int64_t base = list_.offset[i];
      const std::int32_t oi = order_[i];
      for (std::int32_t k = 0; k < tmp_count_[i]; ++k) {
        const std::int32_t j = mine[next++];
        list_.neighbour[base + k] = j;
        Vec3 s{};
        if (have_old) {
          // Carry the spring of the same pair from the old list (old indices). The pair was
          // stored under the lower OLD index: under oi with the same orientation, or under oj
          // with n reversed (spring negated).
          const std::int32_t oj = order_[j];
          bool found = false;
          for (std::int64_t q = old_list_.offset[oi]; q < old_list_.offset[oi + 1]; ++q) {
            if (old_list_.neighbour[q] == oj) {
              s = old_list_.spring[q];
              found = true;
              break;
            }
          }
          for (std::int64_t q = old_list_.offset[oj]; q < old_list_.offset[oj + 1] && !found; ++q) {
            if (old_list_.neighbour[q] == oi) {
              s = -old_list_.spring[q];
              found = true;
            }
          }
        }
        list_.spring[base + k] = s;
      }
    }
  };
  tm.run(carry_springs);
  for (std::size_t i = 0; i < n; ++i) {
    p.x_ref[i] = p.x[i];
    p.y_ref[i] = p.y[i];
    p.z_ref[i] = p.z[i];
  }
  size_derived_arrays(n);
}

void Neighbours::write_checkpoint(const io::H5Group& g) const {
  g.write("offset", std::span<const std::int64_t>(list_.offset), "1");
  g.describe("offset", "row i (a row of /particles) holds the entries offset[i] .. offset[i+1]-1");
  g.write("neighbour", std::span<const std::int32_t>(list_.neighbour), "1");
  g.describe("neighbour", "the particle j > i of each entry (a row of /particles)");
  std::vector<double> spring(3 * list_.spring.size());
  for (std::size_t k = 0; k < list_.spring.size(); ++k) {
    spring[3 * k] = list_.spring[k].x;
    spring[3 * k + 1] = list_.spring[k].y;
    spring[3 * k + 2] = list_.spring[k].z;
  }
  g.write("spring", spring, "m", {static_cast<hsize_t>(list_.spring.size()), 3});
  g.describe("spring", "tangential spring of each entry (x, y, z), oriented with n from j to i");
}

void Neighbours::read_checkpoint(const io::H5Group& g, std::size_t n, bool may_be_unbuilt) {
  NeighbourList l;
  l.offset = g.read_int64("offset", "1");
  if (l.offset.empty() && !may_be_unbuilt && n > 0)
    g.fail("offset", "is empty (no list built) although no rebuild is pending");
  if (!l.offset.empty() && l.offset.size() != n + 1)
    g.fail("offset",
           fmt::format("has {} values, expected {} (particles + 1)", l.offset.size(), n + 1));
  const std::size_t m = l.offset.empty() ? 0 : static_cast<std::size_t>(l.offset.back());
  l.neighbour = g.read_int32("neighbour", "1", m);
  const std::vector<double> spring = g.read_doubles("spring", "m", 3 * m);
  if (!l.offset.empty()) {
    if (l.offset[0] != 0) g.fail("offset", "does not start at 0");
    for (std::size_t i = 0; i < n; ++i) {
      if (l.offset[i + 1] < l.offset[i]) g.fail("offset", fmt::format("decreases at row {}", i));
      for (std::int64_t k = l.offset[i]; k < l.offset[i + 1]; ++k) {
        const std::int32_t j = l.neighbour[static_cast<std::size_t>(k)];
        if (j <= static_cast<std::int64_t>(i) || static_cast<std::size_t>(j) >= n)
          g.fail("neighbour",
                 fmt::format("entry {} of row {} names particle {}, not one in ({}, {})", k, i, j,
                             i, n));
      }
    }
  }
  l.spring.resize(m);
  for (std::size_t k = 0; k < m; ++k)
    l.spring[k] = Vec3{spring[3 * k], spring[3 * k + 1], spring[3 * k + 2]};
  list_ = std::move(l);
  if (!list_.offset.empty()) size_derived_arrays(n);
}

std::size_t Neighbours::memory_bytes() const {
  const auto& l = list_;
  std::size_t bytes =
      (l.offset.capacity() + old_list_.offset.capacity()) * sizeof(std::int64_t) +
      l.sums.capacity() * sizeof(std::int64_t) + l.cross.mapped_bytes() + l.crossed.capacity() +
      (l.neighbour.capacity() + l.owner.capacity() + old_list_.neighbour.capacity() +
       tmp_count_.capacity() + cell_of_.capacity() + cell_start_.capacity() + order_.capacity() +
       scratch_i_.capacity()) *
          sizeof(std::int32_t) +
      (l.spring.capacity() + old_list_.spring.capacity()) * sizeof(Vec3) +
      l.pair.capacity() * sizeof(PairForce) + scratch_d_.capacity() * sizeof(double);
  for (const auto& c : candidates_) bytes += c.capacity() * sizeof(std::int32_t);
  return bytes;
}

}  // namespace segmix::dem
