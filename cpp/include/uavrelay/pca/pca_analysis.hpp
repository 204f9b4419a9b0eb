// Analysis of the coverage-map PCA for the paper's figures.
//
// PcaVarianceCurve: the cumulative explained variance against the fraction
// of features kept (paper Fig. 3 b-d: 96% of the variance at 7% of the
// features, 98% at 11%, 99.5% at 22%). An IncrementalPCA without component
// selection (scikit-learn's n_components=None) is fitted on all maps, and
// for k = 1 .. n_internal the curve gives k / n_features and the sum of the
// first k explained-variance ratios, relative to the total variance of the
// maps (IncrementalPCA::all_explained_variance_ratio). It ends at 1 when
// the basis is full (rows mode always: n_internal = G).
//   rows  G features per sample (the maps' rows); one partial fit per batch
//         of up to kCurveBatchMaps maps.
//   maps  G^2 features per sample (one per map); all maps in one partial
//         fit when their samples fit in kCurveMaxBatchBytes, so the basis
//         holds min(n_maps, G^2) components; otherwise batches as large as
//         that budget allows (the basis keeps the first batch's count).
//
// ReconstructionMaeDb: per map, the mean absolute error in dB between the
// map and Decompress(Compress(map)) (paper Fig. 5: about 3 dB).
#pragma once

#include <cstddef>
#include <vector>

#include "uavrelay/pca/map_compressor.hpp"
#include "uavrelay/pca/pca.hpp"

namespace uavrelay {

inline constexpr int kCurveBatchMaps = 100;
inline constexpr std::size_t kCurveMaxBatchBytes = std::size_t{1} << 30;

struct VarianceCurve {
  CompressionMode mode = CompressionMode::kRows;
  int n_features = 0;  // G (rows) or G^2 (maps)
  // k / n_features for k = 1 .. n_internal, increasing.
  std::vector<double> fraction;
  // Cumulative explained-variance ratio of the first k components,
  // non-decreasing, in [0, 1] up to rounding.
  std::vector<double> cumulative_variance;
};

// maps: G x G maps (dBm), at least 2, all the same G >= 2 and finite.
// Throws std::invalid_argument naming maps[i] otherwise.
VarianceCurve PcaVarianceCurve(const std::vector<RowMatrixXf>& maps, CompressionMode mode);

// The smallest feature fraction whose cumulative variance reaches target
// (in (0, 1]; reached within 1e-9). Throws std::invalid_argument for a
// target outside (0, 1], an empty curve, or a target the curve never
// reaches (a basis that is not full).
double FeatureFractionForVariance(const VarianceCurve& curve, double target);

// Mean |map - Decompress(Compress(map))| in dB, one value per map. Throws
// NotFittedError (a std::logic_error) before the compressor's first fit,
// std::invalid_argument naming maps[i] for a map of the wrong shape or with
// non-finite values.
std::vector<double> ReconstructionMaeDb(const MapCompressor& compressor,
                                        const std::vector<RowMatrixXf>& maps);

}  // namespace uavrelay
