// One row of a coverage map for one UAV, vectorised (internal to the
// library): the gain PL + (-KED loss) in dB (eqs. 2, 4, 7; forest loss
// excluded) at the centres of the cells of one grid row, for `none`,
// `single` and `bullington` diffraction. coverage.cpp uses it when the AVX2 walk is
// available and enabled (runtime.hpp); otherwise it takes the scalar path,
// cell by cell (ChannelGainUnchecked), which is the reference.
//
// Per cell: the same sample points, terrain heights and profile maxima as
// the scalar path (bit-identical, profile_walk.hpp); then four cells at a
// time the Fresnel parameter, J(v) (knife_edge.hpp), Bullington's
// construction (diffraction.hpp) and the path loss, with the vector log10
// and exp of simd_math_avx2.hpp (`none`: sqrt(dx^2 + dy^2) where the scalar
// path calls hypot). Those agree with libm to a few units in the last place, so a map differs from
// the scalar path's by at most a float32 rounding step (tests/cpp/coverage/simd_test.cpp).
#pragma once

#include <vector>

#include "uavrelay/radio/diffraction.hpp"
#include "uavrelay/radio/path_loss.hpp"
#include "uavrelay/terrain/terrain.hpp"

namespace uavrelay::internal {

struct CoverageRowInputs {
  const Terrain* terrain = nullptr;
  double tx_x = 0.0, tx_y = 0.0;              // UAV, inside the area
  double tx_abs = 0.0;                        // UAV antenna above sea level, m
  double rx_height_m = 0.0;                   // receivers above ground, m
  Diffraction method = Diffraction::kSingle;  // not kDeygout
  double inv_2ka = 0.0;
  double wavelength_m = 0.0;
  double log10_carrier = 0.0;
  Link link = Link::kUav;
  const double* inv = nullptr;  // 1 / k for k = 1 .. 2 cells + 2
  // CornerQuads(*terrain) for the AVX-512 kernel and CornerPatches(*terrain)
  // for the AVX2 kernel, or nullptr (the walks gather the corners).
  const float* corner_quads = nullptr;
  const double* corner_patches = nullptr;
};

// For every cell (i, j) with i, j <= cells - 2, the four corners of its
// bilinear patch (e[i][j], e[i][j+1], e[i+1][j], e[i+1][j+1]) at
// 4 (i cells + j): one 16-byte load per profile point instead of two gathers
// (defined in coverage.cpp, which builds them once per map).
std::vector<float> CornerQuads(const Terrain& terrain);

// For the four-lane walk: for every such cell (e00, e01 - e00, e10, e11 - e10)
// in double at 4 (i cells + j), the differences taken in float as
// Terrain::GroundAt takes them: one 32-byte load per point, no conversions.
std::vector<double> CornerPatches(const Terrain& terrain);

// Scratch of kRowScratchArrays * RowScratchSize(cells) doubles per thread.
inline constexpr int kRowScratchArrays = 12;
inline int RowScratchSize(int cells) { return (cells + 3) / 4 * 4; }

// gain_db[j] for j = 0 .. cells - 1 of grid row `row`.
void CoverageRowAvx2(const CoverageRowInputs& in, int row, double* scratch, double* gain_db);

// The same with the eight-lane walk; only when Avx512WalkAvailable().
void CoverageRowAvx512(const CoverageRowInputs& in, int row, double* scratch, double* gain_db);

}  // namespace uavrelay::internal
