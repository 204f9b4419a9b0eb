// Test helper shared by the MapCompressor and PCA-analysis tests: real
// coverage maps (coverage.hpp) of a synthetic terrain from seeded random UAV
// positions, as G x G row-major float matrices (dBm).
#pragma once

#include <random>
#include <vector>

#include "uavrelay/coverage/coverage.hpp"
#include "uavrelay/pca/pca.hpp"
#include "uavrelay/terrain/terrain.hpp"

namespace uavrelay::testing_maps {

inline std::vector<RowMatrixXf> CoverageMaps(int cells, int count, unsigned seed,
                                             double size_m = 4000.0) {
  const Terrain terrain = Terrain::Synthetic(size_m, cells, seed);
  const RadioModel radio;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> xy(0.0, size_m), z(20.0, 300.0);
  std::vector<RowMatrixXf> maps;
  for (int i = 0; i < count; ++i) {
    std::vector<float> m = CoverageMap(terrain, radio, {{xy(rng), xy(rng), z(rng)}});
    maps.emplace_back(Eigen::Map<const RowMatrixXf>(m.data(), cells, cells));
  }
  return maps;
}

}  // namespace uavrelay::testing_maps
