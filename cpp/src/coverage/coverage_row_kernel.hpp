// The body of the coverage-row kernel (coverage_row.hpp), a template over
// the profile walk (AVX2 or AVX-512); included only by the translation
// units compiled with -mavx2 -mfma (coverage_row_avx2.cpp, and with
// -mavx512f coverage_row_avx512.cpp).
#pragma once

#include <immintrin.h>

#include <algorithm>
#include <cmath>

#include "coverage/coverage_row.hpp"
#include "coverage/simd_math_avx2.hpp"
#include "radio/profile_walk.hpp"
#include "radio/profile_walk_avx2.hpp"
#include "uavrelay/radio/knife_edge.hpp"
#include "uavrelay/radio/radio.hpp"

namespace uavrelay::internal {

// J(v) of knife_edge.hpp, four lanes (v finite).
inline __m256d KnifeEdgeAvx2(__m256d v) {
  const __m256d above = _mm256_cmp_pd(v, _mm256_set1_pd(kKnifeEdgeThresholdV), _CMP_GT_OQ);
  const __m256d t = _mm256_sub_pd(v, _mm256_set1_pd(kKnifeEdgeShiftV));
  const __m256d root = _mm256_sqrt_pd(_mm256_add_pd(_mm256_mul_pd(t, t), _mm256_set1_pd(1.0)));
  const __m256d j = _mm256_add_pd(
      _mm256_set1_pd(kKnifeEdgeOffsetDb),
      _mm256_mul_pd(_mm256_set1_pd(kKnifeEdgeSlopeDb), Log10Avx2(_mm256_add_pd(root, t))));
  return _mm256_and_pd(above, j);
}

// The per-cell arrays of one row's kernel, in the scratch of
// RowScratchSize(g) * 12 doubles (coverage_row.hpp).
struct RowArrays {
  explicit RowArrays(double* scratch, int padded)
      : d(scratch),
        hrs(scratch + padded),
        key(scratch + 2 * padded),
        tim(scratch + 3 * padded),
        rim(scratch + 4 * padded),
        walked(scratch + 5 * padded),
        du(scratch + 6 * padded),
        dv(scratch + 7 * padded),
        dstep(scratch + 8 * padded),
        mod(scratch + 9 * padded),
        slope(scratch + 10 * padded),
        seg(reinterpret_cast<int*>(scratch + 11 * padded)) {}
  double *d, *hrs, *key, *tim, *rim;
  double* walked;  // all-ones bits where a walk ran
  double *du, *dv, *dstep, *mod, *slope;
  int* seg;
};

// Phase 0, four cells at a time: the receiver's ground (as
// Terrain::GroundAt), the distance and the walk's derived values, with the
// scalar path's operations (IEEE sqrt, division and ceil are exact, so the
// values are the same).
inline void RowGeometry(const CoverageRowInputs& in, double y, int padded, const RowArrays& a) {
  const Terrain& terrain = *in.terrain;
  const int g = terrain.cells();
  const double cell = terrain.cell_size_m();
  const __m256d v_cell = _mm256_set1_pd(cell), v_inv_cell = _mm256_set1_pd(1.0 / cell);
  const __m256d half = _mm256_set1_pd(0.5), zero = _mm256_setzero_pd();
  const __m256d max_index = _mm256_set1_pd(g - 1);
  const __m128i clamp = _mm_set1_epi32(g - 2);
  const auto* row0 = reinterpret_cast<const long long*>(terrain.elevation().data());
  const auto* row1 = reinterpret_cast<const long long*>(terrain.elevation().data() + g);
  const double v_scalar = y * (1.0 / cell) - 0.5;
  const double v_clamped = v_scalar < 0.0 ? 0.0 : (v_scalar > g - 1.0 ? g - 1.0 : v_scalar);
  const int i_row = std::min(static_cast<int>(v_clamped), g - 2);
  const __m256d fv = _mm256_set1_pd(v_clamped - i_row);
  const __m256d tx_x = _mm256_set1_pd(in.tx_x), dy = _mm256_set1_pd(y - in.tx_y);
  const __m256d hts = _mm256_set1_pd(in.tx_abs), rx_h = _mm256_set1_pd(in.rx_height_m);
  for (int j = 0; j < padded; j += 4) {
    const __m256d jv =
        _mm256_cvtepi32_pd(_mm_add_epi32(_mm_set1_epi32(j), _mm_setr_epi32(0, 1, 2, 3)));
    const __m256d x = _mm256_mul_pd(_mm256_add_pd(jv, half), v_cell);
    const __m256d u = _mm256_min_pd(
        _mm256_max_pd(_mm256_sub_pd(_mm256_mul_pd(x, v_inv_cell), half), zero), max_index);
    const __m128i jj = _mm_min_epi32(_mm256_cvttpd_epi32(u), clamp);
    const __m256d fu = _mm256_sub_pd(u, _mm256_cvtepi32_pd(jj));
    const __m128i index = _mm_add_epi32(_mm_set1_epi32(i_row * g), jj);
    const __m256d ground =
        in.corner_patches != nullptr ? BilinearPatchesAvx2(in.corner_patches, index, fu, fv)
        : in.corner_quads != nullptr ? BilinearQuadsAvx2(in.corner_quads, index, fu, fv)
                                     : BilinearAvx2(row0, row1, index, fu, fv);
    const __m256d rx_abs = _mm256_add_pd(ground, rx_h);
    const __m256d dx = _mm256_sub_pd(x, tx_x);
    const __m256d d = _mm256_sqrt_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)));
    const __m128i seg =
        _mm_max_epi32(_mm256_cvttpd_epi32(_mm256_round_pd(
                          _mm256_sub_pd(_mm256_div_pd(d, v_cell), _mm256_set1_pd(1e-9)),
                          _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC)),
                      _mm_set1_epi32(1));
    const __m256d seg_d = _mm256_cvtepi32_pd(seg);
    const __m256d step = _mm256_div_pd(_mm256_set1_pd(1.0), seg_d);
    _mm256_storeu_pd(a.d + j, d);
    _mm256_storeu_pd(a.hrs + j, rx_abs);
    _mm256_storeu_pd(a.dstep + j, _mm256_mul_pd(step, d));
    _mm256_storeu_pd(a.du + j, _mm256_mul_pd(_mm256_mul_pd(dx, step), v_inv_cell));
    _mm256_storeu_pd(a.dv + j, _mm256_mul_pd(_mm256_mul_pd(dy, step), v_inv_cell));
    _mm256_storeu_pd(a.mod + j, _mm256_div_pd(seg_d, d));
    _mm256_storeu_pd(a.slope + j, _mm256_div_pd(_mm256_sub_pd(rx_abs, hts), d));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(a.seg + j), seg);
  }
}

// Phase 1, cell by cell: the profile maxima.
template <typename Walk>
inline void RowProfileMaxima(const CoverageRowInputs& in, int padded, const RowArrays& a,
                             const Walk& walk) {
  const Terrain& terrain = *in.terrain;
  const int g = terrain.cells();
  double all_ones;
  {
    const long long bits = -1;
    __builtin_memcpy(&all_ones, &bits, sizeof bits);
  }
  ProfileWalk w;
  w.elevation = terrain.elevation().data();
  w.cells = g;
  w.inv_cell = 1.0 / terrain.cell_size_m();
  w.x0 = in.tx_x;
  w.y0 = in.tx_y;
  w.hts = in.tx_abs;
  w.inv_2ka = in.inv_2ka;
  w.inv = in.inv;
  w.bullington = in.method == Diffraction::kBullington;
  w.u0 = w.x0 * w.inv_cell - 0.5;
  w.v0 = w.y0 * w.inv_cell - 0.5;
  for (int j = 0; j < padded; ++j) {
    a.key[j] = a.tim[j] = a.rim[j] = -1.0e300;
    a.walked[j] = 0.0;
    // Padding, `none`, or no intermediate point.
    if (j >= g || in.method == Diffraction::kNone || a.seg[j] < 2) continue;
    w.d = a.d[j];
    w.segments = a.seg[j];
    w.hrs = a.hrs[j];
    w.m_over_d = a.mod[j];
    w.slope = a.slope[j];
    w.dstep = a.dstep[j];
    w.du = a.du[j];
    w.dv = a.dv[j];
    const ProfileMaxima m = walk(w);
    a.key[j] = m.key;
    a.tim[j] = m.s_tim;
    a.rim[j] = m.s_rim;
    a.walked[j] = all_ones;
  }
}

// Phase 2, four cells at a time: losses and path loss, into gain_db[0, g).
inline void RowLosses(const CoverageRowInputs& in, int padded, const RowArrays& a,
                      double* gain_db) {
  const int g = in.terrain->cells();
  const __m256d hts = _mm256_set1_pd(in.tx_abs);
  const __m256d two_over_lambda = _mm256_set1_pd(2.0 / in.wavelength_m);
  const __m256d one = _mm256_set1_pd(1.0);
  const PathLossCoefficients pl = PathLossFor(in.link);
  const __m256d pl_slope = _mm256_set1_pd(pl.slope);
  const __m256d pl_carrier = _mm256_set1_pd(pl.slope * in.log10_carrier);
  const __m256d pl_const = _mm256_set1_pd(pl.offset_db);
  const __m256d min_d = _mm256_set1_pd(kMinLinkDistanceM);
  alignas(32) double out[4];
  for (int j = 0; j < padded; j += 4) {
    const __m256d d = _mm256_loadu_pd(a.d + j);
    const __m256d hrs = _mm256_loadu_pd(a.hrs + j);
    const __m256d key = _mm256_loadu_pd(a.key + j);
    const __m256d mask = _mm256_loadu_pd(a.walked + j);
    // FresnelFromOrderKey: v |v| = key 2 d / lambda.
    const __m256d v2 = _mm256_div_pd(_mm256_mul_pd(_mm256_mul_pd(key, _mm256_set1_pd(2.0)), d),
                                     _mm256_set1_pd(in.wavelength_m));
    const __m256d sign = _mm256_and_pd(v2, _mm256_set1_pd(-0.0));
    const __m256d v_max =
        _mm256_or_pd(_mm256_sqrt_pd(_mm256_andnot_pd(_mm256_set1_pd(-0.0), v2)), sign);
    __m256d loss;
    if (in.method == Diffraction::kNone) {
      loss = _mm256_setzero_pd();
    } else if (in.method == Diffraction::kSingle) {
      loss = KnifeEdgeAvx2(v_max);
    } else {
      const __m256d s_tim = _mm256_loadu_pd(a.tim + j);
      const __m256d s_rim = _mm256_loadu_pd(a.rim + j);
      const __m256d rise = _mm256_sub_pd(hrs, hts);
      const __m256d s_tr = _mm256_div_pd(rise, d);
      const __m256d los = _mm256_cmp_pd(s_tim, s_tr, _CMP_LT_OQ);
      const __m256d denom = _mm256_add_pd(s_tim, s_rim);
      __m256d db =
          _mm256_blendv_pd(_mm256_mul_pd(_mm256_set1_pd(0.5), d),
                           _mm256_div_pd(_mm256_add_pd(rise, _mm256_mul_pd(s_rim, d)), denom),
                           _mm256_cmp_pd(denom, _mm256_setzero_pd(), _CMP_GT_OQ));
      db = _mm256_min_pd(_mm256_max_pd(db, _mm256_mul_pd(_mm256_set1_pd(1.0e-6), d)),
                         _mm256_mul_pd(d, _mm256_set1_pd(1.0 - 1.0e-6)));
      const __m256d rest = _mm256_sub_pd(d, db);
      const __m256d h = _mm256_sub_pd(
          _mm256_add_pd(hts, _mm256_mul_pd(s_tim, db)),
          _mm256_div_pd(_mm256_add_pd(_mm256_mul_pd(hts, rest), _mm256_mul_pd(hrs, db)), d));
      const __m256d v_b = _mm256_mul_pd(
          h,
          _mm256_sqrt_pd(_mm256_mul_pd(
              two_over_lambda, _mm256_add_pd(_mm256_div_pd(one, db), _mm256_div_pd(one, rest)))));
      const __m256d luc = KnifeEdgeAvx2(_mm256_blendv_pd(v_b, v_max, los));
      const __m256d decay = ExpAvx2(_mm256_div_pd(luc, _mm256_set1_pd(-6.0)));
      loss = _mm256_add_pd(
          luc, _mm256_mul_pd(_mm256_sub_pd(one, decay),
                             _mm256_add_pd(_mm256_set1_pd(10.0),
                                           _mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(0.02), d),
                                                         _mm256_set1_pd(1.0e-3)))));
    }
    loss = _mm256_and_pd(mask, loss);  // no walk: no diffraction
    const __m256d dz = _mm256_sub_pd(hrs, hts);
    const __m256d d3 = _mm256_max_pd(
        _mm256_sqrt_pd(_mm256_add_pd(_mm256_mul_pd(d, d), _mm256_mul_pd(dz, dz))), min_d);
    const __m256d path_loss = _mm256_sub_pd(
        _mm256_setzero_pd(),
        _mm256_sub_pd(_mm256_add_pd(_mm256_mul_pd(pl_slope, Log10Avx2(d3)), pl_carrier), pl_const));
    _mm256_store_pd(out, _mm256_sub_pd(path_loss, loss));
    for (int l = 0; l < 4 && j + l < g; ++l) gain_db[j + l] = out[l];
  }
}

// One row of the coverage map (coverage_row.hpp): the three phases above.
template <typename Walk>
void CoverageRowKernel(const CoverageRowInputs& in, int row, double* scratch, double* gain_db,
                       const Walk& walk) {
  const int padded = RowScratchSize(in.terrain->cells());
  const RowArrays a(scratch, padded);
  RowGeometry(in, (row + 0.5) * in.terrain->cell_size_m(), padded, a);
  RowProfileMaxima(in, padded, a, walk);
  RowLosses(in, padded, a, gain_db);
}

}  // namespace uavrelay::internal
