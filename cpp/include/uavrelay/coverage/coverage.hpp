// Coverage maps: the matrix C of eq. 8, received power at every ground cell.
//
// C[i][j] = P_tx + h_uav(UAV -> cell centre (i, j) at rx_height_m above
// ground), eqs. 2 and 6 evaluated per cell; with several UAVs, each cell takes
// its best server (max over UAVs). The scalar coverage of eq. 6 is aggregated
// in linear power (see docs/model.md: squaring dB values, as eq. 6 is
// printed, has no physical meaning), together with the fraction of the area
// above a sensitivity threshold.
#pragma once

#include <vector>

#include "uavrelay/radio/radio.hpp"
#include "uavrelay/terrain/geometry.hpp"
#include "uavrelay/terrain/terrain.hpp"

namespace uavrelay {

struct CoverageOptions {
  double tx_power_dbm = 36.98;  // UAV transmit power (Table 2)
  double rx_height_m = 1.5;     // ground receivers, above ground (Table 2)
  Link link = Link::kUav;       // path-loss law (eq. 4 by default)
  int num_threads = 0;          // 0: OpenMP's default
};

// Received power in dBm at every cell centre, row-major rows x cols.
// Throws std::invalid_argument for an empty uav list, non-finite or
// out-of-area coordinates, heights below ground, or bad options.
std::vector<float> CoverageMap(const Terrain& terrain, const RadioModel& radio,
                               const std::vector<Point3>& uavs,
                               const CoverageOptions& options = {});

struct CoverageSummary {
  double mean_power_dbm = 0.0;    // 10 log10(mean over cells of 10^(C/10))
  double total_power_dbm = 0.0;   // 10 log10(sum over cells of 10^(C/10))
  double covered_fraction = 0.0;  // fraction of cells with C >= threshold
  double min_dbm = 0.0;
  double max_dbm = 0.0;
  double threshold_dbm = 0.0;
};

// Eq. 6 aggregated in linear power (mW). Throws std::invalid_argument for an
// empty map, non-finite values or threshold.
CoverageSummary SummarizeCoverage(const std::vector<float>& map_dbm, double threshold_dbm);

}  // namespace uavrelay
