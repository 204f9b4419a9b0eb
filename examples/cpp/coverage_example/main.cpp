// Coverage of one relay UAV over synthetic terrain, from C++.
// Prints the summary of eq. 6 and the received power under the UAV.
#include <cstdio>

#include "uavrelay/coverage/coverage.hpp"
#include "uavrelay/terrain/terrain.hpp"
#include "uavrelay/version.hpp"

int main() {
  const uavrelay::Terrain terrain =
      uavrelay::Terrain::Synthetic(/*size_m=*/28000.0, /*cells=*/64, /*seed=*/0);
  uavrelay::RadioModel radio;  // 2 GHz, Bullington diffraction, 5 dB forest
  const std::vector<float> map = uavrelay::CoverageMap(terrain, radio, {{14000.0, 14000.0, 120.0}});
  const uavrelay::CoverageSummary s = uavrelay::SummarizeCoverage(map, /*threshold_dbm=*/-90.0);
  std::printf(
      "uavrelay %s: mean %.2f dBm, %.1f%% of cells >= -90 dBm, "
      "max %.2f dBm at cell (32, 32): %.2f dBm\n",
      uavrelay::kVersion, s.mean_power_dbm, 100.0 * s.covered_fraction, s.max_dbm,
      map[32 * 64 + 32]);
  return s.max_dbm > s.min_dbm ? 0 : 1;
}
