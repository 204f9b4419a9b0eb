// Terrain::Synthetic: seeded fractal relief with forest patches.
//
// Relief: sum of 6 octaves of value noise (random lattice values, smoothstep
// interpolation), persistence 0.5, base lattice of 4 x 4 cells over the
// area, rescaled to [0, relief_m]. Forest: an independent 4-octave field,
// thresholded at its forest_fraction quantile, so that the forest covers
// that fraction of the cells (ties aside). Deterministic for a seed on every
// platform: std::mt19937_64 and plain arithmetic only.
#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "uavrelay/error.hpp"
#include "uavrelay/terrain/terrain.hpp"

namespace uavrelay {
namespace {

double Smoothstep(double t) { return t * t * (3.0 - 2.0 * t); }

// Fractal noise on a cells x cells grid, values roughly in [-1, 1].
std::vector<double> FractalNoise(int cells, int octaves, int base_lattice, std::mt19937_64& rng) {
  std::vector<double> out(static_cast<std::size_t>(cells) * cells, 0.0);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  double amplitude = 1.0;
  int lattice = base_lattice;
  for (int o = 0; o < octaves; ++o) {
    const int n = lattice + 1;
    std::vector<double> knots(static_cast<std::size_t>(n) * n);
    for (auto& k : knots) k = uniform(rng);
    for (int i = 0; i < cells; ++i) {
      const double v = (i + 0.5) / cells * lattice;
      const int i0 = std::min(static_cast<int>(v), lattice - 1);
      const double fv = Smoothstep(v - i0);
      for (int j = 0; j < cells; ++j) {
        const double u = (j + 0.5) / cells * lattice;
        const int j0 = std::min(static_cast<int>(u), lattice - 1);
        const double fu = Smoothstep(u - j0);
        const double a = knots[i0 * n + j0], b = knots[i0 * n + j0 + 1];
        const double c = knots[(i0 + 1) * n + j0], d = knots[(i0 + 1) * n + j0 + 1];
        const double top = a + fu * (b - a), bottom = c + fu * (d - c);
        out[static_cast<std::size_t>(i) * cells + j] += amplitude * (top + fv * (bottom - top));
      }
    }
    amplitude *= 0.5;
    lattice *= 2;
  }
  return out;
}

}  // namespace

Terrain Terrain::Synthetic(double size_m, int cells, std::uint64_t seed, double relief_m,
                           double forest_fraction) {
  RequirePositive("size_m", size_m);
  if (cells < 2) {
    throw std::invalid_argument("cells: must be >= 2, got " + std::to_string(cells));
  }
  if (cells > 16384) {
    throw std::invalid_argument("cells: must be <= 16384, got " + std::to_string(cells));
  }
  RequireFinite("relief_m", relief_m);
  if (relief_m < 0.0) {
    throw std::invalid_argument("relief_m: must be >= 0, got " + FormatValue(relief_m));
  }
  if (!(forest_fraction >= 0.0 && forest_fraction <= 1.0)) {
    throw std::invalid_argument("forest_fraction: must be in [0, 1], got " +
                                FormatValue(forest_fraction));
  }
  std::mt19937_64 rng(seed);
  const std::size_t n = static_cast<std::size_t>(cells) * cells;

  std::vector<double> relief = FractalNoise(cells, /*octaves=*/6,
                                            /*base_lattice=*/4, rng);
  const auto [lo_it, hi_it] = std::minmax_element(relief.begin(), relief.end());
  const double lo = *lo_it, span = *hi_it - *lo_it;
  std::vector<float> elevation(n);
  for (std::size_t k = 0; k < n; ++k) {
    elevation[k] = static_cast<float>(span > 0.0 ? (relief[k] - lo) / span * relief_m : 0.0);
  }

  std::vector<double> canopy = FractalNoise(cells, /*octaves=*/4,
                                            /*base_lattice=*/6, rng);
  std::vector<std::uint8_t> forest(n, 0);
  const std::size_t forest_cells = static_cast<std::size_t>(std::llround(forest_fraction * n));
  if (forest_cells > 0) {
    std::vector<double> sorted = canopy;
    std::nth_element(sorted.begin(), sorted.begin() + (n - forest_cells), sorted.end());
    const double threshold = sorted[n - forest_cells];
    for (std::size_t k = 0; k < n; ++k) forest[k] = canopy[k] >= threshold;
  }
  return FromArray(std::move(elevation), cells, cells, size_m / cells, std::move(forest));
}

}  // namespace uavrelay
