// The AVX-512 body of the profile walk (profile_walk.hpp): the AVX2 walk of
// profile_walk_avx2.hpp eight points per iteration. Same arithmetic lane by
// lane and the same clamps; lanes past the last point are masked out, so its
// maxima are bit-identical to the scalar walk's. The four corners of each
// point's bilinear patch come either from two gathers of (e[idx], e[idx+1])
// pairs, or, when the terrain's corner quads are given (CornerQuads), from
// one 16-byte load per point and a transpose, which measured 1.3x faster. Inline, for the unit
// compiled with -mavx512f (coverage_row_avx512.cpp).
#pragma once

#include <immintrin.h>

#include <algorithm>

#include "radio/profile_walk.hpp"

namespace uavrelay::internal {

struct Avx512Terrain {
  explicit Avx512Terrain(const float* elevation, int cells, double inv_cell,
                         const float* corner_quads = nullptr)
      : quads(corner_quads),
        row0(elevation),
        row1(elevation + cells),
        inv_cell(_mm512_set1_pd(inv_cell)),
        max_index(_mm512_set1_pd(cells - 1)),
        clamp(_mm256_set1_epi32(cells - 2)),
        cells(_mm256_set1_epi32(cells)) {}
  const float* quads;  // CornerQuads(terrain), or nullptr: gather from the rows
  const float* row0;   // gathered 8 bytes = (e[idx], e[idx + 1])
  const float* row1;   // the same one row down
  __m512d inv_cell;
  __m512d max_index;
  __m256i clamp;
  __m256i cells;
};

inline double HorizontalMax512(__m512d x, double best) {
  const double lanes = _mm512_reduce_max_pd(x);
  return lanes > best ? lanes : best;
}

// The four corners of eight points' bilinear patches at `index` (row-major
// cell of the top-left corner): *p0 = (e00 x 8 | e01 x 8), *p1 = (e10 x 8 |
// e11 x 8). From the corner quads, one 16-byte load per point and a
// transpose; else two gathers of (e[idx], e[idx + 1]) pairs, deinterleaved.
__attribute__((always_inline)) inline void Corners512(const Avx512Terrain& terrain, __m256i index,
                                                      __m512i deinterleave, __m512* p0,
                                                      __m512* p1) {
  if (terrain.quads != nullptr) {
    alignas(32) int at[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(at), index);
    const float* q = terrain.quads;
    __m512 lo = _mm512_castps128_ps512(_mm_loadu_ps(q + 4 * at[0]));
    lo = _mm512_insertf32x4(lo, _mm_loadu_ps(q + 4 * at[1]), 1);
    lo = _mm512_insertf32x4(lo, _mm_loadu_ps(q + 4 * at[2]), 2);
    lo = _mm512_insertf32x4(lo, _mm_loadu_ps(q + 4 * at[3]), 3);
    __m512 hi = _mm512_castps128_ps512(_mm_loadu_ps(q + 4 * at[4]));
    hi = _mm512_insertf32x4(hi, _mm_loadu_ps(q + 4 * at[5]), 1);
    hi = _mm512_insertf32x4(hi, _mm_loadu_ps(q + 4 * at[6]), 2);
    hi = _mm512_insertf32x4(hi, _mm_loadu_ps(q + 4 * at[7]), 3);
    const __m512i top_pair =
        _mm512_setr_epi32(0, 4, 8, 12, 16, 20, 24, 28, 1, 5, 9, 13, 17, 21, 25, 29);
    const __m512i bottom_pair =
        _mm512_setr_epi32(2, 6, 10, 14, 18, 22, 26, 30, 3, 7, 11, 15, 19, 23, 27, 31);
    *p0 = _mm512_permutex2var_ps(lo, top_pair, hi);
    *p1 = _mm512_permutex2var_ps(lo, bottom_pair, hi);
  } else {
    *p0 = _mm512_permutexvar_ps(
        deinterleave, _mm512_castsi512_ps(_mm512_i32gather_epi64(index, terrain.row0, 4)));
    *p1 = _mm512_permutexvar_ps(
        deinterleave, _mm512_castsi512_ps(_mm512_i32gather_epi64(index, terrain.row1, 4)));
  }
}

// Terrain::GroundAt's bilinear step, eight lanes: e0 + fu (e1 - e0) along
// both rows (the differences in float), then along fv, from the corners at
// `index`.
__attribute__((always_inline)) inline __m512d Ground512(const Avx512Terrain& terrain, __m256i index,
                                                        __m512d fu, __m512d fv,
                                                        __m512i deinterleave) {
  __m512 p0, p1;
  Corners512(terrain, index, deinterleave, &p0, &p1);
  const __m256 a0 = _mm512_castps512_ps256(p0);
  const __m256 b0 = _mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(p0), 1));
  const __m256 a1 = _mm512_castps512_ps256(p1);
  const __m256 b1 = _mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(p1), 1));
  const __m512d top =
      _mm512_add_pd(_mm512_cvtps_pd(a0), _mm512_mul_pd(fu, _mm512_cvtps_pd(_mm256_sub_ps(b0, a0))));
  const __m512d bottom =
      _mm512_add_pd(_mm512_cvtps_pd(a1), _mm512_mul_pd(fu, _mm512_cvtps_pd(_mm256_sub_ps(b1, a1))));
  return _mm512_add_pd(top, _mm512_mul_pd(fv, _mm512_sub_pd(bottom, top)));
}

inline ProfileMaxima WalkAvx512(const Avx512Terrain& terrain, const ProfileWalk& w) {
  const double m_over_d = w.m_over_d, slope = w.slope;
  const __m512d v_d = _mm512_set1_pd(w.d);
  const __m512d v_u0 = _mm512_set1_pd(w.u0), v_v0 = _mm512_set1_pd(w.v0);
  const __m512d v_du = _mm512_set1_pd(w.du), v_dv = _mm512_set1_pd(w.dv);
  const __m512d v_dstep = _mm512_set1_pd(w.dstep);
  const __m512d v_inv_2ka = _mm512_set1_pd(w.inv_2ka);
  const __m512d v_m_over_d = _mm512_set1_pd(m_over_d);
  const __m512d v_hts = _mm512_set1_pd(w.hts), v_hrs = _mm512_set1_pd(w.hrs);
  const __m512d v_slope = _mm512_set1_pd(slope);
  const __m512d zero = _mm512_setzero_pd();
  // (e[idx], e[idx + 1]) pairs in 16 floats -> e[idx] x 8, e[idx + 1] x 8.
  const __m512i deinterleave =
      _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 1, 3, 5, 7, 9, 11, 13, 15);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m512i reverse = _mm512_setr_epi64(7, 6, 5, 4, 3, 2, 1, 0);

  __m512d key = _mm512_set1_pd(-1.0e300);
  __m512d s_tim = key, s_rim = key;
  const int last = w.segments - 1;  // points k = 1 .. last
  for (int k = 1; k <= last; k += 8) {
    // Lanes past the last point are masked out: not loaded, not counted.
    const int left = last - k + 1;
    const __mmask8 live = left >= 8 ? __mmask8(0xFF) : __mmask8((1u << left) - 1u);
    const __m512d kv = _mm512_cvtepi32_pd(_mm256_add_epi32(_mm256_set1_epi32(k), lane));
    const __m512d inv_k = _mm512_maskz_loadu_pd(live, w.inv + k);
    // inv[segments - k - 7 .. segments - k], reversed to lanes k .. k + 7;
    // for the live lanes only (the others would read before the table).
    const __m512d inv_rest = _mm512_permutexvar_pd(
        reverse, _mm512_maskz_loadu_pd(static_cast<__mmask8>(live << (8 - std::min(left, 8))),
                                       w.inv + (w.segments - k - 7)));
    const __m512d dk = _mm512_mul_pd(kv, v_dstep);
    const __m512d u_raw = _mm512_add_pd(v_u0, _mm512_mul_pd(kv, v_du));
    const __m512d v_raw = _mm512_add_pd(v_v0, _mm512_mul_pd(kv, v_dv));
    const __m512d u = _mm512_min_pd(_mm512_max_pd(u_raw, zero), terrain.max_index);
    const __m512d v = _mm512_min_pd(_mm512_max_pd(v_raw, zero), terrain.max_index);
    const __m256i j = _mm256_min_epi32(_mm512_cvttpd_epi32(u), terrain.clamp);
    const __m256i i = _mm256_min_epi32(_mm512_cvttpd_epi32(v), terrain.clamp);
    const __m512d fu = _mm512_sub_pd(u, _mm512_cvtepi32_pd(j));
    const __m512d fv = _mm512_sub_pd(v, _mm512_cvtepi32_pd(i));
    const __m256i index = _mm256_add_epi32(_mm256_mullo_epi32(i, terrain.cells), j);
    const __m512d ground = Ground512(terrain, index, fu, fv, deinterleave);
    const __m512d h =
        _mm512_add_pd(ground, _mm512_mul_pd(_mm512_mul_pd(dk, _mm512_sub_pd(v_d, dk)), v_inv_2ka));
    const __m512d q1 = _mm512_mul_pd(v_m_over_d, inv_k);
    const __m512d q2 = _mm512_mul_pd(v_m_over_d, inv_rest);
    const __m512d e = _mm512_sub_pd(h, _mm512_add_pd(v_hts, _mm512_mul_pd(v_slope, dk)));
    const __m512d kk = _mm512_mul_pd(_mm512_mul_pd(_mm512_mul_pd(e, _mm512_abs_pd(e)), q1), q2);
    key = _mm512_mask_max_pd(key, live, kk, key);
    if (w.bullington) {
      s_tim = _mm512_mask_max_pd(s_tim, live, _mm512_mul_pd(_mm512_sub_pd(h, v_hts), q1), s_tim);
      s_rim = _mm512_mask_max_pd(s_rim, live, _mm512_mul_pd(_mm512_sub_pd(h, v_hrs), q2), s_rim);
    }
  }
  ProfileMaxima m;
  m.key = HorizontalMax512(key, m.key);
  if (w.bullington) {
    m.s_tim = HorizontalMax512(s_tim, m.s_tim);
    m.s_rim = HorizontalMax512(s_rim, m.s_rim);
  }
  return m;
}

}  // namespace uavrelay::internal
