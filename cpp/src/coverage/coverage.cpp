#include "uavrelay/coverage/coverage.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include "coverage/coverage_row.hpp"
#include "radio/profile_walk.hpp"
#include "uavrelay/error.hpp"
#include "uavrelay/runtime.hpp"
#include "uavrelay/thread_limits.hpp"

namespace uavrelay {

namespace internal {

std::vector<float> CornerQuads(const Terrain& terrain) {
  const int g = terrain.cells();
  const float* e = terrain.elevation().data();
  std::vector<float> quads(4 * static_cast<std::size_t>(g) * g, 0.0f);
  for (int i = 0; i + 1 < g; ++i) {
    for (int j = 0; j + 1 < g; ++j) {
      const std::size_t c = static_cast<std::size_t>(i) * g + j;
      quads[4 * c] = e[c];
      quads[4 * c + 1] = e[c + 1];
      quads[4 * c + 2] = e[c + g];
      quads[4 * c + 3] = e[c + g + 1];
    }
  }
  return quads;
}

std::vector<double> CornerPatches(const Terrain& terrain) {
  const int g = terrain.cells();
  const float* e = terrain.elevation().data();
  std::vector<double> patches(4 * static_cast<std::size_t>(g) * g, 0.0);
  for (int i = 0; i + 1 < g; ++i) {
    for (int j = 0; j + 1 < g; ++j) {
      const std::size_t c = static_cast<std::size_t>(i) * g + j;
      patches[4 * c] = e[c];
      patches[4 * c + 1] = e[c + 1] - e[c];  // in float
      patches[4 * c + 2] = e[c + g];
      patches[4 * c + 3] = e[c + g + 1] - e[c + g];
    }
  }
  return patches;
}

}  // namespace internal

namespace {

#ifdef UAVRELAY_HAVE_AVX2_WALK
// The vectorised path (coverage_row.hpp): row by row, each UAV's gains,
// then the forest loss and the best server, as the scalar loop below.
void CoverageRows(const Terrain& terrain, const RadioModel& radio, const std::vector<Point3>& uavs,
                  const std::vector<double>& tx_abs, const CoverageOptions& options,
                  double log10_carrier, double wavelength, int threads, std::vector<float>* map) {
  const int g = terrain.cells();
  const bool under_canopy = options.rx_height_m < radio.canopy_height_m;
  const bool wide = internal::Avx512WalkAvailable();
  // The walks load each point's four corners at once from these instead of
  // gathering them (docs/performance.md).
  const std::vector<float> quads = wide ? internal::CornerQuads(terrain) : std::vector<float>();
  const std::vector<double> patches =
      wide ? std::vector<double>() : internal::CornerPatches(terrain);
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
    const int padded = internal::RowScratchSize(g);
    std::vector<double> scratch(internal::kRowScratchArrays * static_cast<std::size_t>(padded));
    std::vector<double> gain(g), best(g);
    std::vector<internal::CoverageRowInputs> inputs(uavs.size());
    const double* inv = internal::Reciprocals(2 * g + 2);
    for (std::size_t u = 0; u < uavs.size(); ++u) {
      internal::CoverageRowInputs& in = inputs[u];
      in.terrain = &terrain;
      in.tx_x = uavs[u].x;
      in.tx_y = uavs[u].y;
      in.tx_abs = tx_abs[u];
      in.rx_height_m = options.rx_height_m;
      in.method = radio.diffraction;
      in.inv_2ka = 1.0 / (2.0 * radio.earth_k * kEarthRadiusM);
      in.wavelength_m = wavelength;
      in.log10_carrier = log10_carrier;
      in.link = options.link;
      in.inv = inv;
      in.corner_quads = quads.empty() ? nullptr : quads.data();
      in.corner_patches = patches.empty() ? nullptr : patches.data();
    }
#pragma omp for schedule(dynamic, 2)
    for (int i = 0; i < g; ++i) {
      const std::uint8_t* forest_row = terrain.forest().data() + static_cast<std::size_t>(i) * g;
      std::fill(best.begin(), best.end(), -std::numeric_limits<double>::infinity());
      for (std::size_t u = 0; u < uavs.size(); ++u) {
        if (wide) {
          internal::CoverageRowAvx512(inputs[u], i, scratch.data(), gain.data());
        } else {
          internal::CoverageRowAvx2(inputs[u], i, scratch.data(), gain.data());
        }
        for (int j = 0; j < g; ++j) {
          // The cell centre's own cell, as ForestAtPoint finds it.
          const double forest_db = under_canopy && forest_row[j] ? -radio.forest_loss_db : 0.0;
          best[j] = std::max(best[j], gain[j] + forest_db);
        }
      }
      float* out = map->data() + static_cast<std::size_t>(i) * g;
      for (int j = 0; j < g; ++j) {
        out[j] = static_cast<float>(options.tx_power_dbm + best[j]);
      }
    }
  }
}
#endif

}  // namespace

std::vector<float> CoverageMap(const Terrain& terrain, const RadioModel& radio,
                               const std::vector<Point3>& uavs, const CoverageOptions& options) {
  radio.Validate();
  if (uavs.empty()) {
    throw std::invalid_argument("uav_xyz: needs at least one UAV, got none");
  }
  for (std::size_t u = 0; u < uavs.size(); ++u) {
    ValidateTerminal(terrain, uavs.size() == 1 ? "uav_xyz" : "uav_xyz[" + std::to_string(u) + "]",
                     uavs[u]);
  }
  RequireFinite("tx_power_dbm", options.tx_power_dbm);
  RequireFinite("rx_height_m", options.rx_height_m);
  if (options.rx_height_m < 0.0) {
    throw std::invalid_argument("rx_height_m: must be >= 0, got " +
                                FormatValue(options.rx_height_m));
  }
  RequireThreadCount("num_threads", options.num_threads);

  const int g = terrain.cells();
  const double cell = terrain.cell_size_m();
  const double log10_carrier = std::log10(radio.carrier_hz);
  const double wavelength = radio.wavelength_m();
  std::vector<double> tx_abs(uavs.size());
  for (std::size_t u = 0; u < uavs.size(); ++u) {
    tx_abs[u] = terrain.GroundAt(uavs[u].x, uavs[u].y) + uavs[u].z;
  }
  std::vector<float> map(static_cast<std::size_t>(g) * g);
  const int threads = options.num_threads > 0 ? options.num_threads : omp_get_max_threads();

#ifdef UAVRELAY_HAVE_AVX2_WALK
  const bool rows_kernel =
      (radio.diffraction == Diffraction::kNone || radio.diffraction == Diffraction::kSingle ||
       radio.diffraction == Diffraction::kBullington) &&
      SimdEnabled() && internal::Avx2WalkAvailable();
  if (rows_kernel) {
    CoverageRows(terrain, radio, uavs, tx_abs, options, log10_carrier, wavelength, threads, &map);
    return map;
  }
#endif
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
    PathProfile scratch;
    scratch.distances_m.reserve(2 * g);
    scratch.heights_m.reserve(2 * g);
#pragma omp for schedule(dynamic, 2)
    for (int i = 0; i < g; ++i) {
      for (int j = 0; j < g; ++j) {
        const Point3 rx{(j + 0.5) * cell, (i + 0.5) * cell, options.rx_height_m};
        double best = -std::numeric_limits<double>::infinity();
        for (std::size_t u = 0; u < uavs.size(); ++u) {
          const ChannelGain gain =
              ChannelGainUnchecked(terrain, radio, uavs[u], tx_abs[u], rx, options.link,
                                   log10_carrier, wavelength, &scratch);
          best = std::max(best, gain.total_db());
        }
        map[static_cast<std::size_t>(i) * g + j] = static_cast<float>(options.tx_power_dbm + best);
      }
    }
  }
  return map;
}

namespace {
constexpr double kLn10Over10 = 0.23025850929940456840;  // ln(10) / 10
}  // namespace

CoverageSummary SummarizeCoverage(const std::vector<float>& map_dbm, double threshold_dbm) {
  if (map_dbm.empty()) {
    throw std::invalid_argument("map_dbm: must not be empty");
  }
  RequireFinite("threshold_dbm", threshold_dbm);
  // Sum in linear power relative to the maximum, to stay in range.
  double max_dbm = -std::numeric_limits<double>::infinity();
  double min_dbm = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < map_dbm.size(); ++k) {
    const double p = map_dbm[k];
    if (!std::isfinite(p)) {
      throw std::invalid_argument("map_dbm: must be finite, got " + FormatValue(p) + " at index " +
                                  std::to_string(k));
    }
    max_dbm = std::max(max_dbm, p);
    min_dbm = std::min(min_dbm, p);
  }
  double sum_rel = 0.0;
  std::size_t covered = 0;
  for (float p : map_dbm) {
    // 10^(x / 10) as exp(x ln(10) / 10): 3x faster than pow, within an ulp.
    sum_rel += std::exp((p - max_dbm) * kLn10Over10);
    covered += p >= threshold_dbm;
  }
  CoverageSummary s;
  const double n = static_cast<double>(map_dbm.size());
  s.total_power_dbm = max_dbm + 10.0 * std::log10(sum_rel);
  s.mean_power_dbm = s.total_power_dbm - 10.0 * std::log10(n);
  s.covered_fraction = covered / n;
  s.min_dbm = min_dbm;
  s.max_dbm = max_dbm;
  s.threshold_dbm = threshold_dbm;
  return s;
}

}  // namespace uavrelay
