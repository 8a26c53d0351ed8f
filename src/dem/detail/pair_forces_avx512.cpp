// Pass A of a DEM step in AVX-512, eight list entries at a time (docs/dem.md section 7): the same
// contact geometry and spring-dashpot law as the scalar pass (forces.cpp, contact_kernels.hpp),
//
//   d = wrap(x_i - x_j),  |d|^2 < (r_i + r_j)^2,  delta = r_i + r_j - |d|,  n = d/|d|,
//   v_ij = (v_i - v_j) - (r_i w_i + r_j w_j) x n,  m_eff = m_i m_j/(m_i + m_j),
//   F_n = (k_n/m delta - 2 gamma_n v_n) m_eff,  beta rotated into the tangent plane, + v_t dt,
//   F_t = -(k_t beta + 2 gamma_t m_eff v_t), capped at mu |F_n| (beta truncated alike),
//
// lane by lane, over the entries of the rows [begin, end) taken as one flat sequence: lane l of
// a batch is entry k + l, whatever row owns it, so a batch is full although a row holds 3-4
// entries. Every entry goes through this same vector code (the tail of a range is a masked
// batch, not a scalar loop), so an entry's force depends only on its own inputs: the result is
// bitwise independent of how the rows are split among threads, as the scalar pass is. It is not
// bitwise equal to the scalar pass (fused multiply-adds, another evaluation order of the dot
// products): tests/dem/test_pair_kernel_simd.cpp bounds the difference.
//
// Why: the scalar pass costs about 330 instructions per contact, with two square roots and
// three divisions in a dependent chain; eight lanes share them. The particle data is gathered
// (j of an entry is anywhere; i is the row), the springs and pair forces are contiguous per
// entry and moved with (de)interleaving permutes.
#include "pair_force_passes.hpp"

#include <immintrin.h>

#include <algorithm>

#include "segmix/dem/neighbours.hpp"

namespace segmix::dem::detail {

#define SEGMIX_AVX512 __attribute__((target("avx512f,avx512dq,avx512vl,fma")))
#define SEGMIX_AVX512_LAMBDA __attribute__((target("avx512f,avx512dq,avx512vl,fma"), always_inline))

bool avx512_pair_forces_available() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
         __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("fma");
}

namespace {

// How far ahead (in list entries, about 70 rows) the pass prefetches what it will read in
// sequence. Measured on the 100k cell, one thread: 128 entries +7 %, 256 +11 %, 512 the same.
constexpr std::int64_t kPrefetchEntries = 256;

// A prefetch into all cache levels of the line holding *p (a hint: never faults).
inline void prefetch(const void* p) { _mm_prefetch(static_cast<const char*>(p), _MM_HINT_T0); }

// Mask of the doubles [8 v, 8 v + 8) that belong to the first `count` doubles.
SEGMIX_AVX512 inline __mmask8 part_mask(int count, int v) {
  const int c = std::clamp(count - 8 * v, 0, 8);
  return static_cast<__mmask8>((1u << c) - 1u);
}

// Eight Vec3 stored contiguously (24 doubles) -> three vectors of x, y, z.
SEGMIX_AVX512 inline void load_vec3x8(const double* p, int n, __m512d& x, __m512d& y, __m512d& z) {
  const int count = 3 * n;
  const __m512d a0 = _mm512_maskz_loadu_pd(part_mask(count, 0), p);
  const __m512d a1 = _mm512_maskz_loadu_pd(part_mask(count, 1), p + 8);
  const __m512d a2 = _mm512_maskz_loadu_pd(part_mask(count, 2), p + 16);
  // element g = 3 l + c of the 24; the first step picks from a0|a1, the second adds a2's
  const __m512i x1 = _mm512_setr_epi64(0, 3, 6, 9, 12, 15, 0, 0);
  const __m512i x2 = _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 10, 13);
  const __m512i y1 = _mm512_setr_epi64(1, 4, 7, 10, 13, 0, 0, 0);
  const __m512i y2 = _mm512_setr_epi64(0, 1, 2, 3, 4, 8, 11, 14);
  const __m512i z1 = _mm512_setr_epi64(2, 5, 8, 11, 14, 0, 0, 0);
  const __m512i z2 = _mm512_setr_epi64(0, 1, 2, 3, 4, 9, 12, 15);
  x = _mm512_permutex2var_pd(_mm512_permutex2var_pd(a0, x1, a1), x2, a2);
  y = _mm512_permutex2var_pd(_mm512_permutex2var_pd(a0, y1, a1), y2, a2);
  z = _mm512_permutex2var_pd(_mm512_permutex2var_pd(a0, z1, a1), z2, a2);
}

// The inverse of load_vec3x8: the first n of eight Vec3 written contiguously.
SEGMIX_AVX512 inline void store_vec3x8(double* p, int n, __m512d x, __m512d y, __m512d z) {
  const int count = 3 * n;
  // a0 = x0 y0 z0 x1 y1 z1 x2 y2 | a1 = z2 x3 y3 z3 x4 y4 z4 x5 | a2 = y5 z5 x6 y6 z6 x7 y7 z7
  const __m512i p0 = _mm512_setr_epi64(0, 8, 0, 1, 9, 0, 2, 10);
  const __m512i q0 = _mm512_setr_epi64(0, 1, 8, 3, 4, 9, 6, 7);
  const __m512i p1 = _mm512_setr_epi64(0, 3, 11, 0, 4, 12, 0, 5);
  const __m512i q1 = _mm512_setr_epi64(10, 1, 2, 11, 4, 5, 12, 7);
  const __m512i p2 = _mm512_setr_epi64(13, 0, 6, 14, 0, 7, 15, 0);
  const __m512i q2 = _mm512_setr_epi64(0, 13, 2, 3, 14, 5, 6, 15);
  const __m512d a0 = _mm512_permutex2var_pd(_mm512_permutex2var_pd(x, p0, y), q0, z);
  const __m512d a1 = _mm512_permutex2var_pd(_mm512_permutex2var_pd(x, p1, y), q1, z);
  const __m512d a2 = _mm512_permutex2var_pd(_mm512_permutex2var_pd(x, p2, y), q2, z);
  _mm512_mask_storeu_pd(p, part_mask(count, 0), a0);
  _mm512_mask_storeu_pd(p + 8, part_mask(count, 1), a1);
  _mm512_mask_storeu_pd(p + 16, part_mask(count, 2), a2);
}

// Six vectors q = 0..5 of eight lanes -> 48 doubles out[6 l + q] (eight PairForce), the first
// n entries written. First the pairs (q0, q1), (q2, q3), (q4, q5) of each lane side by side,
// then three pairs per entry.
SEGMIX_AVX512 inline void store_pairs6x8(double* out, int n, const __m512d (&f)[6]) {
  const __m512i lo = _mm512_setr_epi64(0, 8, 1, 9, 2, 10, 3, 11);
  const __m512i hi = _mm512_setr_epi64(4, 12, 5, 13, 6, 14, 7, 15);
  const __m512d a[2] = {_mm512_permutex2var_pd(f[0], lo, f[1]),
                        _mm512_permutex2var_pd(f[0], hi, f[1])};
  const __m512d b[2] = {_mm512_permutex2var_pd(f[2], lo, f[3]),
                        _mm512_permutex2var_pd(f[2], hi, f[3])};
  const __m512d c[2] = {_mm512_permutex2var_pd(f[4], lo, f[5]),
                        _mm512_permutex2var_pd(f[4], hi, f[5])};
  // per half h (lanes 4h..4h+3), pair p of a/b/c sits at elements 2p, 2p+1
  const __m512i s0 = _mm512_setr_epi64(0, 1, 8, 9, 0, 0, 2, 3);
  const __m512i t0 = _mm512_setr_epi64(0, 1, 2, 3, 8, 9, 6, 7);
  const __m512i s1 = _mm512_setr_epi64(10, 11, 0, 0, 4, 5, 12, 13);
  const __m512i t1 = _mm512_setr_epi64(0, 1, 10, 11, 4, 5, 6, 7);
  const __m512i s2 = _mm512_setr_epi64(0, 0, 6, 7, 14, 15, 0, 0);
  const __m512i t2 = _mm512_setr_epi64(12, 13, 2, 3, 4, 5, 14, 15);
  const int count = 6 * n;
  for (int h = 0; h < 2; ++h) {
    const __m512d v0 = _mm512_permutex2var_pd(_mm512_permutex2var_pd(a[h], s0, b[h]), t0, c[h]);
    const __m512d v1 = _mm512_permutex2var_pd(_mm512_permutex2var_pd(a[h], s1, b[h]), t1, c[h]);
    const __m512d v2 = _mm512_permutex2var_pd(_mm512_permutex2var_pd(a[h], s2, b[h]), t2, c[h]);
    _mm512_mask_storeu_pd(out + 24 * h, part_mask(count, 3 * h), v0);
    _mm512_mask_storeu_pd(out + 24 * h + 8, part_mask(count, 3 * h + 1), v1);
    _mm512_mask_storeu_pd(out + 24 * h + 16, part_mask(count, 3 * h + 2), v2);
  }
}

SEGMIX_AVX512 inline __m512d gather(__mmask8 m, __m256i index, const double* base) {
  return _mm512_mask_i32gather_pd(_mm512_setzero_pd(), m, index, base, 8);
}

// Minimum image of a displacement: d - L if d > L/2, d + L if d < -L/2 (as PeriodicBox).
SEGMIX_AVX512 inline __m512d wrap(__m512d d, __m512d half, __m512d length) {
  const __mmask8 above = _mm512_cmp_pd_mask(d, half, _CMP_GT_OQ);
  const __mmask8 below =
      _mm512_cmp_pd_mask(d, _mm512_sub_pd(_mm512_setzero_pd(), half), _CMP_LT_OQ);
  d = _mm512_mask_sub_pd(d, above, d, length);
  return _mm512_mask_add_pd(d, below, d, length);
}

SEGMIX_AVX512 inline __m512d dot3(__m512d ax, __m512d ay, __m512d az, __m512d bx, __m512d by,
                                  __m512d bz) {
  return _mm512_fmadd_pd(az, bz, _mm512_fmadd_pd(ay, by, _mm512_mul_pd(ax, bx)));
}

}  // namespace

SEGMIX_AVX512 void avx512_pair_forces(const ContactCoefficients& c, double dt,
                                      const PeriodicBox& box, const Particles& p,
                                      NeighbourList& list, std::int64_t begin, std::int64_t end,
                                      PairPassTarget target) {
  const double* X = p.x.data();
  const double* Y = p.y.data();
  const double* Z = p.z.data();
  const double* VX = p.vx.data();
  const double* VY = p.vy.data();
  const double* VZ = p.vz.data();
  const double* WX = p.wx.data();
  const double* WY = p.wy.data();
  const double* WZ = p.wz.data();
  const double* R = p.radius.data();
  const double* M = p.mass.data();
  const std::int64_t* OFF = list.offset.data();
  const std::int64_t k_begin = OFF[begin], k_end = OFF[end];
  // No entries (one particle against a wall, say): the spring and pair arrays may then be
  // empty, and taking a member's address through their null data() is undefined.
  if (k_begin == k_end) return;
  const std::int32_t* NB = list.neighbour.data();
  double* SP = &list.spring.data()->x;      // 3 doubles per entry
  double* PF = &list.pair.data()->force.x;  // 6 doubles per entry: force, arm
  static_assert(sizeof(Vec3) == 3 * sizeof(double) && sizeof(PairForce) == 6 * sizeof(double));

  const __m512d half_l = _mm512_set1_pd(box.half_l), len_l = _mm512_set1_pd(box.length);
  const __m512d half_w = _mm512_set1_pd(box.half_w), len_w = _mm512_set1_pd(box.width);
  const __m512d kn = _mm512_set1_pd(c.kn_per_mass), gn2 = _mm512_set1_pd(c.two_gamma_n);
  const __m512d kt_m = _mm512_set1_pd(c.kt_per_mass), gt2 = _mm512_set1_pd(c.two_gamma_t);
  const __m512d mu = _mm512_set1_pd(c.mu), vdt = _mm512_set1_pd(dt);
  const __m512d zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0);
  const __m512d units_per_newton = _mm512_set1_pd(kForceUnits);

  const std::int32_t* OWN = list.owner.data();
  const ContactSums sums(list, target.cross_from, target.shared_cross);
  for (std::int64_t k = k_begin; k < k_end; k += 8) {
    // Software prefetch of what a batch kPrefetchEntries ahead reads in sequence: its row's
    // particle data, its springs and its row's sums. Past the caches (the 100k cell) the
    // hardware prefetchers do not keep up with the sixteen streams of this pass: +6-11 % there
    // on one thread, +6 % on two, the cells in cache unchanged (docs/dem.md section 8).
    if (k + kPrefetchEntries + 8 < k_end) {  // (+8: the springs' three lines stay inside)
      const std::int64_t ahead = k + kPrefetchEntries;
      const std::int32_t row = OWN[ahead];
      for (const double* a : {X, Y, Z, VX, VY, VZ, WX, WY, WZ, R, M}) prefetch(a + row);
      for (int line = 0; line < 3; ++line) prefetch(SP + 3 * ahead + 8 * line);
      prefetch(sums.own + 6 * static_cast<std::int64_t>(row));
    }
    const int n = static_cast<int>(std::min<std::int64_t>(8, k_end - k));
    const __mmask8 live = static_cast<__mmask8>((1u << n) - 1u);
    // the rows of the eight entries (the last live one repeated in the empty lanes)
    const __m256i last = _mm256_set1_epi32(OWN[k + n - 1]);
    const __m256i vi = _mm256_mask_loadu_epi32(last, live, OWN + k);
    const __m256i vj = _mm256_mask_loadu_epi32(vi, live, NB + k);
    // The eight entries' rows usually lie within eight consecutive particles: then i's data is
    // one contiguous load and a permute instead of a gather. Near the end of this call's rows
    // the load is masked to the rows needed: the particles after them may be another thread's,
    // being integrated in its pass B (or lie past the end of the arrays).
    const std::int32_t row0 = OWN[k];
    const std::int32_t rows = OWN[k + n - 1] - row0 + 1;
    const bool near = rows <= 8;
    const bool inside = row0 + 8 <= end;
    const __mmask8 row_lanes = static_cast<__mmask8>((1u << std::min(rows, 8)) - 1u);
    const __m512i lane_of_i = _mm512_cvtepi32_epi64(_mm256_sub_epi32(vi, _mm256_set1_epi32(row0)));
    auto of_i = [&](__mmask8 m, const double* a) SEGMIX_AVX512_LAMBDA {
      if (!near) return gather(m, vi, a);
      const __m512d rows_i =
          inside ? _mm512_loadu_pd(a + row0) : _mm512_maskz_loadu_pd(row_lanes, a + row0);
      return _mm512_maskz_permutexvar_pd(m, lane_of_i, rows_i);
    };

    const __m512d dx = wrap(_mm512_sub_pd(of_i(live, X), gather(live, vj, X)), half_l, len_l);
    const __m512d dy = _mm512_sub_pd(of_i(live, Y), gather(live, vj, Y));
    const __m512d dz = wrap(_mm512_sub_pd(of_i(live, Z), gather(live, vj, Z)), half_w, len_w);
    const __m512d ri = of_i(live, R), rj = gather(live, vj, R);
    const __m512d rs = _mm512_add_pd(ri, rj);
    const __m512d d2 = dot3(dx, dy, dz, dx, dy, dz);
    const __mmask8 touch = _mm512_mask_cmp_pd_mask(live, d2, _mm512_mul_pd(rs, rs), _CMP_LT_OQ);

    // springs: kept while in contact, zeroed once the pair has separated
    __m512d sx, sy, sz;
    load_vec3x8(SP + 3 * k, n, sx, sy, sz);
    if (touch == 0) {
      const __mmask8 nonzero = _mm512_cmp_pd_mask(sx, zero, _CMP_NEQ_UQ) |
                               _mm512_cmp_pd_mask(sy, zero, _CMP_NEQ_UQ) |
                               _mm512_cmp_pd_mask(sz, zero, _CMP_NEQ_UQ);
      if (nonzero) store_vec3x8(SP + 3 * k, n, zero, zero, zero);
      if (target.store_pairs)
        for (int q = 0; q < 6; ++q)
          _mm512_mask_storeu_pd(PF + 6 * k + 8 * q, part_mask(6 * n, q), zero);
      continue;
    }

    const __m512d dist = _mm512_sqrt_pd(d2);
    const __m512d inv = _mm512_div_pd(one, dist);
    const __m512d nx = _mm512_mul_pd(dx, inv), ny = _mm512_mul_pd(dy, inv),
                  nz = _mm512_mul_pd(dz, inv);
    const __m512d overlap = _mm512_sub_pd(rs, dist);
    // relative velocity at the contact point
    const __m512d ax =
        _mm512_fmadd_pd(ri, of_i(touch, WX), _mm512_mul_pd(rj, gather(touch, vj, WX)));
    const __m512d ay =
        _mm512_fmadd_pd(ri, of_i(touch, WY), _mm512_mul_pd(rj, gather(touch, vj, WY)));
    const __m512d az =
        _mm512_fmadd_pd(ri, of_i(touch, WZ), _mm512_mul_pd(rj, gather(touch, vj, WZ)));
    const __m512d vrx = _mm512_sub_pd(_mm512_sub_pd(of_i(touch, VX), gather(touch, vj, VX)),
                                      _mm512_fmsub_pd(ay, nz, _mm512_mul_pd(az, ny)));
    const __m512d vry = _mm512_sub_pd(_mm512_sub_pd(of_i(touch, VY), gather(touch, vj, VY)),
                                      _mm512_fmsub_pd(az, nx, _mm512_mul_pd(ax, nz)));
    const __m512d vrz = _mm512_sub_pd(_mm512_sub_pd(of_i(touch, VZ), gather(touch, vj, VZ)),
                                      _mm512_fmsub_pd(ax, ny, _mm512_mul_pd(ay, nx)));
    const __m512d mi = of_i(touch, M), mj = gather(touch, vj, M);
    // m_eff; the masked-off lanes divide 0 by 1, not 0 by 0
    const __m512d meff =
        _mm512_div_pd(_mm512_mul_pd(mi, mj), _mm512_mask_add_pd(one, touch, mi, mj));

    const __m512d vn = dot3(vrx, vry, vrz, nx, ny, nz);
    const __m512d fn = _mm512_mul_pd(_mm512_fmsub_pd(kn, overlap, _mm512_mul_pd(gn2, vn)), meff);
    const __m512d vtx = _mm512_fnmadd_pd(vn, nx, vrx), vty = _mm512_fnmadd_pd(vn, ny, vry),
                  vtz = _mm512_fnmadd_pd(vn, nz, vrz);

    // rotate the spring into the tangent plane, keeping its length
    const __m512d s2_old = dot3(sx, sy, sz, sx, sy, sz);
    const __mmask8 had = _mm512_mask_cmp_pd_mask(touch, s2_old, zero, _CMP_GT_OQ);
    if (had) {
      const __m512d sn = dot3(sx, sy, sz, nx, ny, nz);
      sx = _mm512_mask_mov_pd(sx, had, _mm512_fnmadd_pd(sn, nx, sx));
      sy = _mm512_mask_mov_pd(sy, had, _mm512_fnmadd_pd(sn, ny, sy));
      sz = _mm512_mask_mov_pd(sz, had, _mm512_fnmadd_pd(sn, nz, sz));
      const __m512d s2_new = dot3(sx, sy, sz, sx, sy, sz);
      const __mmask8 keep = _mm512_mask_cmp_pd_mask(had, s2_new, zero, _CMP_GT_OQ);
      const __m512d scale =
          _mm512_sqrt_pd(_mm512_div_pd(s2_old, _mm512_mask_mov_pd(one, keep, s2_new)));
      sx = _mm512_mask_mul_pd(sx, keep, scale, sx);
      sy = _mm512_mask_mul_pd(sy, keep, scale, sy);
      sz = _mm512_mask_mul_pd(sz, keep, scale, sz);
    }
    sx = _mm512_fmadd_pd(vdt, vtx, sx);
    sy = _mm512_fmadd_pd(vdt, vty, sy);
    sz = _mm512_fmadd_pd(vdt, vtz, sz);

    const __m512d kt = _mm512_mul_pd(kt_m, meff), eta = _mm512_mul_pd(gt2, meff);
    __m512d ftx = _mm512_sub_pd(zero, _mm512_fmadd_pd(kt, sx, _mm512_mul_pd(eta, vtx)));
    __m512d fty = _mm512_sub_pd(zero, _mm512_fmadd_pd(kt, sy, _mm512_mul_pd(eta, vty)));
    __m512d ftz = _mm512_sub_pd(zero, _mm512_fmadd_pd(kt, sz, _mm512_mul_pd(eta, vtz)));
    const __m512d ft2 = dot3(ftx, fty, ftz, ftx, fty, ftz);
    const __m512d cap = _mm512_mul_pd(mu, _mm512_abs_pd(fn));
    const __m512d cap2 = _mm512_mul_pd(cap, cap);
    const __mmask8 slide = _mm512_mask_cmp_pd_mask(touch, ft2, cap2, _CMP_GT_OQ);
    if (slide) {
      // Coulomb: the force capped along its trial direction, the spring truncated to match
      const __m512d f_scale =
          _mm512_div_pd(cap, _mm512_sqrt_pd(_mm512_mask_mov_pd(one, slide, ft2)));
      ftx = _mm512_mask_mul_pd(ftx, slide, f_scale, ftx);
      fty = _mm512_mask_mul_pd(fty, slide, f_scale, fty);
      ftz = _mm512_mask_mul_pd(ftz, slide, f_scale, ftz);
      const __m512d ks2 = _mm512_mul_pd(_mm512_mul_pd(kt, kt), dot3(sx, sy, sz, sx, sy, sz));
      const __mmask8 cut = _mm512_mask_cmp_pd_mask(slide, ks2, cap2, _CMP_GT_OQ);
      const __m512d s_scale = _mm512_div_pd(cap, _mm512_sqrt_pd(_mm512_mask_mov_pd(one, cut, ks2)));
      sx = _mm512_mask_mul_pd(sx, cut, s_scale, sx);
      sy = _mm512_mask_mul_pd(sy, cut, s_scale, sy);
      sz = _mm512_mask_mul_pd(sz, cut, s_scale, sz);
    }
    store_vec3x8(SP + 3 * k, n, _mm512_maskz_mov_pd(touch, sx), _mm512_maskz_mov_pd(touch, sy),
                 _mm512_maskz_mov_pd(touch, sz));

    // force on i and n x F_t, zero for the entries not in contact
    const __m512d pair[6] = {_mm512_maskz_fmadd_pd(touch, fn, nx, ftx),
                             _mm512_maskz_fmadd_pd(touch, fn, ny, fty),
                             _mm512_maskz_fmadd_pd(touch, fn, nz, ftz),
                             _mm512_maskz_fmsub_pd(touch, ny, ftz, _mm512_mul_pd(nz, fty)),
                             _mm512_maskz_fmsub_pd(touch, nz, ftx, _mm512_mul_pd(nx, ftz)),
                             _mm512_maskz_fmsub_pd(touch, nx, fty, _mm512_mul_pd(ny, ftx))};
    if (target.store_pairs) store_pairs6x8(PF + 6 * k, n, pair);
    // the six components in force units, rounded to nearest, added to both particles' sums for
    // the lanes in contact; a NaN or a component beyond 2^63 units (8.4e6 N) converts to -2^63
    // (the conversion's "indefinite"), as in to_force_units: a blow-up stays one
    alignas(64) std::int64_t units[6][8];
    for (int q = 0; q < 6; ++q)
      _mm512_store_si512(reinterpret_cast<__m512i*>(units[q]),
                         _mm512_cvtpd_epi64(_mm512_mul_pd(pair[q], units_per_newton)));
    for (unsigned m = touch; m != 0; m &= m - 1) {
      const int l = __builtin_ctz(m);
      const std::int64_t q[6] = {units[0][l], units[1][l], units[2][l],
                                 units[3][l], units[4][l], units[5][l]};
      sums.add(OWN[k + l], NB[k + l], q);
    }
  }
}

}  // namespace segmix::dem::detail
