// The AVX2 body of the profile walk (profile_walk.hpp), inline, for the
// translation units compiled with -mavx2 -mfma: the per-walk entry point
// (profile_walk_avx2.cpp) and the coverage-row kernel
// (coverage_row_avx2.cpp), which hoists the terrain constants out of its
// loop over cells. Four points per iteration; the last iteration repeats
// the last point in its unused lanes (a maximum does not change when a
// value it has seen comes again), so no scalar tail is needed and the
// maxima are bit-identical to the scalar walk's.
#pragma once

#include <immintrin.h>

#include "radio/profile_walk.hpp"

namespace uavrelay::internal {

// Terrain constants of every walk over one terrain.
struct Avx2Terrain {
  explicit Avx2Terrain(const float* elevation, int cells, double inv_cell)
      : row0(reinterpret_cast<const long long*>(elevation)),
        row1(reinterpret_cast<const long long*>(elevation + cells)),
        inv_cell(_mm256_set1_pd(inv_cell)),
        max_index(_mm256_set1_pd(cells - 1)),
        clamp(_mm_set1_epi32(cells - 2)),
        cells(_mm_set1_epi32(cells)) {}
  const long long* row0;  // gathered 8 bytes = (e[idx], e[idx + 1])
  const long long* row1;  // the same one row down
  __m256d inv_cell;
  __m256d max_index;  // cells - 1
  __m128i clamp;
  __m128i cells;
};

// _mm256_i32gather_pd with a defined source (GCC 12 warns that the plain
// form's source "may be used uninitialized").
inline __m256d GatherPd(const double* base, __m128i index) {
  return _mm256_mask_i32gather_pd(_mm256_setzero_pd(), base, index,
                                  _mm256_castsi256_pd(_mm256_set1_epi64x(-1)), 8);
}

inline __m256i GatherPairs(const long long* base, __m128i index) {
  return _mm256_mask_i32gather_epi64(_mm256_setzero_si256(), base, index, _mm256_set1_epi64x(-1),
                                     4);
}

// Terrain::GroundAt's bilinear step, four lanes: e0 + fu (e1 - e0) along
// both rows (the differences in float), then along fv, from the gathered
// pairs of cell `index` (row0, row1 as in Avx2Terrain).
inline __m256d BilinearAvx2(const long long* row0, const long long* row1, __m128i index, __m256d fu,
                            __m256d fv) {
  // (e[idx], e[idx + 1]) pairs -> (e[idx] x 4, e[idx + 1] x 4).
  const __m256i deinterleave = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7);
  const __m256 p0 =
      _mm256_permutevar8x32_ps(_mm256_castsi256_ps(GatherPairs(row0, index)), deinterleave);
  const __m256 p1 =
      _mm256_permutevar8x32_ps(_mm256_castsi256_ps(GatherPairs(row1, index)), deinterleave);
  const __m128 a0 = _mm256_castps256_ps128(p0), b0 = _mm256_extractf128_ps(p0, 1);
  const __m128 a1 = _mm256_castps256_ps128(p1), b1 = _mm256_extractf128_ps(p1, 1);
  const __m256d top =
      _mm256_add_pd(_mm256_cvtps_pd(a0), _mm256_mul_pd(fu, _mm256_cvtps_pd(_mm_sub_ps(b0, a0))));
  const __m256d bottom =
      _mm256_add_pd(_mm256_cvtps_pd(a1), _mm256_mul_pd(fu, _mm256_cvtps_pd(_mm_sub_ps(b1, a1))));
  return _mm256_add_pd(top, _mm256_mul_pd(fv, _mm256_sub_pd(bottom, top)));
}

inline double HorizontalMax(__m256d x, double best) {
  __m256d m = _mm256_max_pd(x, _mm256_permute2f128_pd(x, x, 1));
  m = _mm256_max_pd(m, _mm256_permute_pd(m, 0x5));
  const double lanes = _mm256_cvtsd_f64(m);
  return lanes > best ? lanes : best;
}

// The maxima of the walk w (w.elevation, cells, inv_cell as in `terrain`).
// The sample coordinates are clamped to the cell centres as
// Terrain::GroundAt does, which changes nothing inside the hull of the
// centres: the result equals WalkInteriorProfileScalar there and
// WalkClampedProfile everywhere.
inline ProfileMaxima WalkAvx2(const Avx2Terrain& terrain, const ProfileWalk& w) {
  const double m_over_d = w.m_over_d, slope = w.slope;
  const __m256d v_d = _mm256_set1_pd(w.d);
  const __m256d v_u0 = _mm256_set1_pd(w.u0), v_v0 = _mm256_set1_pd(w.v0);
  const __m256d v_du = _mm256_set1_pd(w.du), v_dv = _mm256_set1_pd(w.dv);
  const __m256d v_dstep = _mm256_set1_pd(w.dstep);
  const __m256d v_inv_2ka = _mm256_set1_pd(w.inv_2ka);
  const __m256d v_m_over_d = _mm256_set1_pd(m_over_d);
  const __m256d v_hts = _mm256_set1_pd(w.hts), v_hrs = _mm256_set1_pd(w.hrs);
  const __m256d v_slope = _mm256_set1_pd(slope);
  const __m256d v_abs = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL));
  const __m256d zero = _mm256_setzero_pd();
  __m256d key = _mm256_set1_pd(-1.0e300);
  __m256d s_tim = key, s_rim = key;
  const int last = w.segments - 1;  // points k = 1 .. last
  for (int k = 1; k <= last; k += 4) {
    __m256d kv, inv_k, inv_rest;
    if (k + 3 <= last) {
      kv = _mm256_setr_pd(k, k + 1, k + 2, k + 3);
      inv_k = _mm256_loadu_pd(w.inv + k);
      // inv[segments - k - 3 .. segments - k], reversed to lanes k .. k + 3.
      inv_rest = _mm256_permute4x64_pd(_mm256_loadu_pd(w.inv + (w.segments - k - 3)), 0x1B);
    } else {
      const __m128i lanes = _mm_min_epi32(
          _mm_add_epi32(_mm_set1_epi32(k), _mm_setr_epi32(0, 1, 2, 3)), _mm_set1_epi32(last));
      kv = _mm256_cvtepi32_pd(lanes);
      inv_k = GatherPd(w.inv, lanes);
      inv_rest = GatherPd(w.inv, _mm_sub_epi32(_mm_set1_epi32(w.segments), lanes));
    }
    const __m256d dk = _mm256_mul_pd(kv, v_dstep);
    const __m256d u_raw = _mm256_add_pd(v_u0, _mm256_mul_pd(kv, v_du));
    const __m256d v_raw = _mm256_add_pd(v_v0, _mm256_mul_pd(kv, v_dv));
    const __m256d u = _mm256_min_pd(_mm256_max_pd(u_raw, zero), terrain.max_index);
    const __m256d v = _mm256_min_pd(_mm256_max_pd(v_raw, zero), terrain.max_index);
    const __m128i j = _mm_min_epi32(_mm256_cvttpd_epi32(u), terrain.clamp);
    const __m128i i = _mm_min_epi32(_mm256_cvttpd_epi32(v), terrain.clamp);
    const __m256d fu = _mm256_sub_pd(u, _mm256_cvtepi32_pd(j));
    const __m256d fv = _mm256_sub_pd(v, _mm256_cvtepi32_pd(i));
    const __m128i index = _mm_add_epi32(_mm_mullo_epi32(i, terrain.cells), j);
    const __m256d ground = BilinearAvx2(terrain.row0, terrain.row1, index, fu, fv);
    const __m256d h =
        _mm256_add_pd(ground, _mm256_mul_pd(_mm256_mul_pd(dk, _mm256_sub_pd(v_d, dk)), v_inv_2ka));
    const __m256d q1 = _mm256_mul_pd(v_m_over_d, inv_k);
    const __m256d q2 = _mm256_mul_pd(v_m_over_d, inv_rest);
    const __m256d e = _mm256_sub_pd(h, _mm256_add_pd(v_hts, _mm256_mul_pd(v_slope, dk)));
    const __m256d kk =
        _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(e, _mm256_and_pd(e, v_abs)), q1), q2);
    // max_pd(a, b) = a > b ? a : b, the scalar walk's comparison.
    key = _mm256_max_pd(kk, key);
    if (w.bullington) {
      s_tim = _mm256_max_pd(_mm256_mul_pd(_mm256_sub_pd(h, v_hts), q1), s_tim);
      s_rim = _mm256_max_pd(_mm256_mul_pd(_mm256_sub_pd(h, v_hrs), q2), s_rim);
    }
  }
  ProfileMaxima m;
  m.key = HorizontalMax(key, m.key);
  if (w.bullington) {
    m.s_tim = HorizontalMax(s_tim, m.s_tim);
    m.s_rim = HorizontalMax(s_rim, m.s_rim);
  }
  return m;
}

}  // namespace uavrelay::internal
