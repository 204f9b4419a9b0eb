// The scalar step of the profile walk (profile_walk.hpp), shared by the
// scalar walk and the tail of the AVX2 walk so that both do exactly the
// same arithmetic. Internal; include only from -ffp-contract=off units.
#pragma once

#include <cmath>
#include <cstddef>

#include "radio/profile_walk.hpp"

namespace uavrelay::internal {

// Folds point k of the walk into *m.
// With `clamp`, the grid coordinates are clamped to the cell centres as
// Terrain::GroundAt does (no change inside their hull).
inline void WalkPoint(const ProfileWalk& w, int k, bool clamp, ProfileMaxima* m) {
  const double m_over_d = w.m_over_d, slope = w.slope;
  const double dk = k * w.dstep;
  double u = w.u0 + k * w.du;
  double v = w.v0 + k * w.dv;
  if (clamp) {
    const double max_index = w.cells - 1.0;
    u = u < 0.0 ? 0.0 : (u > max_index ? max_index : u);
    v = v < 0.0 ? 0.0 : (v > max_index ? max_index : v);
  }
  int j = static_cast<int>(u);
  int i = static_cast<int>(v);
  if (j > w.cells - 2) j = w.cells - 2;
  if (i > w.cells - 2) i = w.cells - 2;
  const double fu = u - j, fv = v - i;
  const float* r0 = w.elevation + static_cast<std::size_t>(i) * w.cells + j;
  const float* r1 = r0 + w.cells;
  // The differences in float, as Terrain::GroundAt computes them.
  const double top = r0[0] + fu * (r0[1] - r0[0]);
  const double bottom = r1[0] + fu * (r1[1] - r1[0]);
  const double ground = top + fv * (bottom - top);
  const double h = ground + dk * (w.d - dk) * w.inv_2ka;
  const double q1 = m_over_d * w.inv[k];               // 1 / d_k
  const double q2 = m_over_d * w.inv[w.segments - k];  // 1 / (d - d_k)
  const double e = h - (w.hts + slope * dk);
  // Plain comparisons: std::fmax is a libm call without -ffast-math.
  const double kk = e * std::fabs(e) * q1 * q2;
  m->key = kk > m->key ? kk : m->key;
  if (w.bullington) {
    const double a = (h - w.hts) * q1, b = (h - w.hrs) * q2;
    m->s_tim = a > m->s_tim ? a : m->s_tim;
    m->s_rim = b > m->s_rim ? b : m->s_rim;
  }
}

}  // namespace uavrelay::internal
