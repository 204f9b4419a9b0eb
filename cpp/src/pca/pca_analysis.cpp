#include "uavrelay/pca/pca_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "uavrelay/error.hpp"

namespace uavrelay {
namespace {

std::string Shape(Eigen::Index rows, Eigen::Index cols) {
  return std::to_string(rows) + " x " + std::to_string(cols);
}

// Throws std::invalid_argument naming maps[i] unless every map is
// grid x grid and finite.
void RequireMaps(const std::vector<RowMatrixXf>& maps, int grid) {
  for (std::size_t i = 0; i < maps.size(); ++i) {
    const std::string name = "maps[" + std::to_string(i) + "]";
    if (maps[i].rows() != grid || maps[i].cols() != grid) {
      throw std::invalid_argument(name + ": expected " + Shape(grid, grid) + ", got " +
                                  Shape(maps[i].rows(), maps[i].cols()));
    }
    if (!maps[i].allFinite()) {
      throw std::invalid_argument(name + ": must be finite");
    }
  }
}

}  // namespace

VarianceCurve PcaVarianceCurve(const std::vector<RowMatrixXf>& maps, CompressionMode mode) {
  if (maps.size() < 2) {
    throw std::invalid_argument("maps: need at least 2 maps, got " + std::to_string(maps.size()));
  }
  const int grid = static_cast<int>(maps[0].rows());
  if (grid < 2 || maps[0].cols() != grid) {
    throw std::invalid_argument(
        "maps[0]: must be square with at least 2 x 2 "
        "cells, got " +
        Shape(maps[0].rows(), maps[0].cols()));
  }
  RequireMaps(maps, grid);
  const bool rows = mode == CompressionMode::kRows;
  const int spm = rows ? grid : 1;
  const int features = rows ? grid : grid * grid;
  const std::size_t n_maps = maps.size();
  std::size_t batch_maps = kCurveBatchMaps;
  if (!rows) {
    const std::size_t map_bytes = static_cast<std::size_t>(features) * sizeof(double);
    batch_maps = std::max<std::size_t>(2, kCurveMaxBatchBytes / map_bytes);
  }

  IncrementalPCA pca;  // no selection: the whole basis
  RowMatrixXd samples;
  for (std::size_t start = 0; start < n_maps; start += batch_maps) {
    const std::size_t count = std::min(batch_maps, n_maps - start);
    samples.resize(static_cast<Eigen::Index>(count) * spm, features);
    for (std::size_t i = 0; i < count; ++i) {
      const RowMatrixXf& m = maps[start + i];
      if (rows) {
        samples.middleRows(static_cast<Eigen::Index>(i) * grid, grid) = m.cast<double>();
      } else {
        samples.row(static_cast<Eigen::Index>(i)) =
            Eigen::Map<const Eigen::RowVectorXf>(m.data(), m.size()).cast<double>();
      }
    }
    pca.PartialFit(samples);
  }

  VarianceCurve curve;
  curve.mode = mode;
  curve.n_features = features;
  const int n = static_cast<int>(pca.basis().rows());
  const Eigen::VectorXd& ratio = pca.all_explained_variance_ratio();
  curve.fraction.resize(n);
  curve.cumulative_variance.resize(n);
  double cumulative = 0.0;
  for (int k = 0; k < n; ++k) {
    cumulative += ratio(k);
    curve.fraction[k] = static_cast<double>(k + 1) / features;
    curve.cumulative_variance[k] = cumulative;
  }
  return curve;
}

double FeatureFractionForVariance(const VarianceCurve& curve, double target) {
  if (!(target > 0.0 && target <= 1.0)) {
    throw std::invalid_argument("target: must be in (0, 1], got " + FormatValue(target));
  }
  if (curve.cumulative_variance.empty() ||
      curve.cumulative_variance.size() != curve.fraction.size()) {
    throw std::invalid_argument("curve: is empty or inconsistent");
  }
  for (std::size_t k = 0; k < curve.cumulative_variance.size(); ++k) {
    if (curve.cumulative_variance[k] >= target - 1e-9) return curve.fraction[k];
  }
  throw std::invalid_argument("target: " + FormatValue(target) + " exceeds the curve's maximum " +
                              FormatValue(curve.cumulative_variance.back()) + " (basis not full)");
}

std::vector<double> ReconstructionMaeDb(const MapCompressor& compressor,
                                        const std::vector<RowMatrixXf>& maps) {
  if (!compressor.fitted()) {
    throw NotFittedError(
        "reconstruction_mae_db: the compressor is not fitted yet; call "
        "fit_batch or observe first");
  }
  RequireMaps(maps, compressor.grid());
  std::vector<double> mae(maps.size());
  for (std::size_t i = 0; i < maps.size(); ++i) {
    const RowMatrixXf back = compressor.Decompress(compressor.Compress(maps[i]));
    mae[i] = (back - maps[i]).cast<double>().cwiseAbs().mean();
  }
  return mae;
}

}  // namespace uavrelay
