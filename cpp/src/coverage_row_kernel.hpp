// The body of the coverage-row kernel (coverage_row.hpp), a template over
// the profile walk (AVX2 or AVX-512); included only by the translation
// units compiled with -mavx2 -mfma (coverage_row_avx2.cpp, and with
// -mavx512f coverage_row_avx512.cpp).
#pragma once

#include <immintrin.h>

#include <algorithm>
#include <cmath>

#include "coverage_row.hpp"
#include "profile_walk.hpp"
#include "simd_math_avx2.hpp"
#include "uavrelay/knife_edge.hpp"
#include "uavrelay/radio.hpp"

namespace uavrelay::internal {

// J(v) of knife_edge.hpp, four lanes (v finite).
inline __m256d KnifeEdgeAvx2(__m256d v) {
  const __m256d above = _mm256_cmp_pd(v, _mm256_set1_pd(kKnifeEdgeThresholdV), _CMP_GT_OQ);
  const __m256d t = _mm256_sub_pd(v, _mm256_set1_pd(0.1));
  const __m256d root = _mm256_sqrt_pd(_mm256_add_pd(_mm256_mul_pd(t, t), _mm256_set1_pd(1.0)));
  const __m256d j = _mm256_add_pd(
      _mm256_set1_pd(6.9),
      _mm256_mul_pd(_mm256_set1_pd(20.0), Log10Avx2(_mm256_add_pd(root, t))));
  return _mm256_and_pd(above, j);
}

template <typename Walk>
void CoverageRowKernel(const CoverageRowInputs& in, int row, double* scratch,
                       double* gain_db, const Walk& walk) {
  const Terrain& terrain = *in.terrain;
  const int g = terrain.cells();
  const int padded = RowScratchSize(g);
  double* d_arr = scratch;
  double* hrs_arr = scratch + padded;
  double* key_arr = scratch + 2 * padded;
  double* tim_arr = scratch + 3 * padded;
  double* rim_arr = scratch + 4 * padded;
  double* walked = scratch + 5 * padded;  // all-ones bits where a walk ran

  const double cell = terrain.cell_size_m();
  ProfileWalk w;
  w.elevation = terrain.elevation().data();
  w.cells = g;
  w.inv_cell = 1.0 / cell;
  w.x0 = in.tx_x;
  w.y0 = in.tx_y;
  w.hts = in.tx_abs;
  w.inv_2ka = in.inv_2ka;
  w.inv = in.inv;
  w.bullington = in.method == Diffraction::kBullington;
  const double y = (row + 0.5) * cell;
  double all_ones;
  {
    const long long bits = -1;
    __builtin_memcpy(&all_ones, &bits, sizeof bits);
  }
  // Phase 1, cell by cell: geometry and the profile maxima.
  for (int j = 0; j < padded; ++j) {
    if (j >= g) {  // padding lanes: harmless values, results unused
      d_arr[j] = 1.0;
      hrs_arr[j] = in.tx_abs;
      key_arr[j] = tim_arr[j] = rim_arr[j] = -1.0e300;
      walked[j] = 0.0;
      continue;
    }
    const double x = (j + 0.5) * cell;
    const double rx_abs = terrain.GroundAt(x, y) + in.rx_height_m;
    const double dx = x - in.tx_x, dy = y - in.tx_y;
    const double d = std::sqrt(dx * dx + dy * dy);
    const int segments =
        std::max(1, static_cast<int>(std::ceil(d / cell - 1e-9)));
    d_arr[j] = d;
    hrs_arr[j] = rx_abs;
    walked[j] = 0.0;
    key_arr[j] = tim_arr[j] = rim_arr[j] = -1.0e300;
    if (segments < 2) continue;
    w.dx = dx;
    w.dy = dy;
    w.d = d;
    w.segments = segments;
    w.hrs = rx_abs;
    const ProfileMaxima m = walk(w);
    key_arr[j] = m.key;
    tim_arr[j] = m.s_tim;
    rim_arr[j] = m.s_rim;
    walked[j] = all_ones;
  }
  // Phase 2, four cells at a time: losses and path loss.
  const __m256d hts = _mm256_set1_pd(in.tx_abs);
  const __m256d two_over_lambda = _mm256_set1_pd(2.0 / in.wavelength_m);
  const __m256d one = _mm256_set1_pd(1.0);
  const bool bs = in.link == Link::kBs;
  const __m256d pl_slope = _mm256_set1_pd(bs ? 20.0 : 21.3);
  const __m256d pl_carrier = _mm256_set1_pd((bs ? 20.0 : 21.3) * in.log10_carrier);
  const __m256d pl_const = _mm256_set1_pd(bs ? 147.55 : 157.2);
  const __m256d min_d = _mm256_set1_pd(kMinLinkDistanceM);
  alignas(32) double out[4];
  for (int j = 0; j < padded; j += 4) {
    const __m256d d = _mm256_loadu_pd(d_arr + j);
    const __m256d hrs = _mm256_loadu_pd(hrs_arr + j);
    const __m256d key = _mm256_loadu_pd(key_arr + j);
    const __m256d mask = _mm256_loadu_pd(walked + j);
    // FresnelFromOrderKey: v |v| = key 2 d / lambda.
    const __m256d v2 = _mm256_div_pd(_mm256_mul_pd(_mm256_mul_pd(key, _mm256_set1_pd(2.0)), d),
                                     _mm256_set1_pd(in.wavelength_m));
    const __m256d sign = _mm256_and_pd(v2, _mm256_set1_pd(-0.0));
    const __m256d v_max = _mm256_or_pd(
        _mm256_sqrt_pd(_mm256_andnot_pd(_mm256_set1_pd(-0.0), v2)), sign);
    __m256d loss;
    if (in.method == Diffraction::kSingle) {
      loss = KnifeEdgeAvx2(v_max);
    } else {
      const __m256d s_tim = _mm256_loadu_pd(tim_arr + j);
      const __m256d s_rim = _mm256_loadu_pd(rim_arr + j);
      const __m256d rise = _mm256_sub_pd(hrs, hts);
      const __m256d s_tr = _mm256_div_pd(rise, d);
      const __m256d los = _mm256_cmp_pd(s_tim, s_tr, _CMP_LT_OQ);
      const __m256d denom = _mm256_add_pd(s_tim, s_rim);
      __m256d db = _mm256_blendv_pd(
          _mm256_mul_pd(_mm256_set1_pd(0.5), d),
          _mm256_div_pd(_mm256_add_pd(rise, _mm256_mul_pd(s_rim, d)), denom),
          _mm256_cmp_pd(denom, _mm256_setzero_pd(), _CMP_GT_OQ));
      db = _mm256_min_pd(_mm256_max_pd(db, _mm256_mul_pd(_mm256_set1_pd(1.0e-6), d)),
                         _mm256_mul_pd(d, _mm256_set1_pd(1.0 - 1.0e-6)));
      const __m256d rest = _mm256_sub_pd(d, db);
      const __m256d h = _mm256_sub_pd(
          _mm256_add_pd(hts, _mm256_mul_pd(s_tim, db)),
          _mm256_div_pd(_mm256_add_pd(_mm256_mul_pd(hts, rest), _mm256_mul_pd(hrs, db)), d));
      const __m256d v_b = _mm256_mul_pd(
          h, _mm256_sqrt_pd(_mm256_mul_pd(
                 two_over_lambda,
                 _mm256_add_pd(_mm256_div_pd(one, db), _mm256_div_pd(one, rest)))));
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
        _mm256_sub_pd(_mm256_add_pd(_mm256_mul_pd(pl_slope, Log10Avx2(d3)), pl_carrier),
                      pl_const));
    _mm256_store_pd(out, _mm256_sub_pd(path_loss, loss));
    for (int l = 0; l < 4 && j + l < g; ++l) gain_db[j + l] = out[l];
  }
}

}  // namespace uavrelay::internal
