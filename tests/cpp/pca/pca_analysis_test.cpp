// PCA analysis (pca_analysis.hpp): the variance curve of Fig. 3 and the
// reconstruction MAE of Fig. 5, on real coverage maps.
#include "uavrelay/pca/pca_analysis.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "pca/coverage_maps_for_tests.hpp"
#include "uavrelay/error.hpp"

namespace uavrelay {
namespace {

using testing_maps::CoverageMaps;

void ExpectMonotoneEndingAtOne(const VarianceCurve& curve) {
  ASSERT_FALSE(curve.cumulative_variance.empty());
  ASSERT_EQ(curve.fraction.size(), curve.cumulative_variance.size());
  for (std::size_t k = 0; k < curve.fraction.size(); ++k) {
    EXPECT_DOUBLE_EQ(curve.fraction[k], (k + 1.0) / curve.n_features);
    EXPECT_GE(curve.cumulative_variance[k], 0.0);
    if (k > 0) EXPECT_GE(curve.cumulative_variance[k], curve.cumulative_variance[k - 1]);
  }
  EXPECT_NEAR(curve.cumulative_variance.back(), 1.0, 1e-9);
}

TEST(PcaAnalysisTest, RowsCurveSpansAllFeaturesOverSeveralBatches) {
  const auto maps = CoverageMaps(16, 150, 1);  // two partial fits (100 + 50)
  const VarianceCurve curve = PcaVarianceCurve(maps, CompressionMode::kRows);
  EXPECT_EQ(curve.mode, CompressionMode::kRows);
  EXPECT_EQ(curve.n_features, 16);
  EXPECT_EQ(curve.fraction.size(), 16u);
  ExpectMonotoneEndingAtOne(curve);
  EXPECT_GT(curve.cumulative_variance[0], 0.3);  // smooth maps: a dominant component
}

TEST(PcaAnalysisTest, MapsCurveHoldsOneComponentPerMap) {
  const auto maps = CoverageMaps(16, 60, 2);
  const VarianceCurve curve = PcaVarianceCurve(maps, CompressionMode::kMaps);
  EXPECT_EQ(curve.n_features, 256);
  EXPECT_EQ(curve.fraction.size(), 60u);  // min(60 maps, 256 features)
  ExpectMonotoneEndingAtOne(curve);
}

TEST(PcaAnalysisTest, FeatureFractionForVariance) {
  const auto maps = CoverageMaps(16, 40, 3);
  const VarianceCurve curve = PcaVarianceCurve(maps, CompressionMode::kRows);
  for (double target : {0.5, 0.9, 0.99, 1.0}) {
    const double f = FeatureFractionForVariance(curve, target);
    const std::size_t k = static_cast<std::size_t>(std::lround(f * 16)) - 1;
    EXPECT_GE(curve.cumulative_variance[k], target - 1e-9);
    if (k > 0) EXPECT_LT(curve.cumulative_variance[k - 1], target - 1e-9);
  }
  EXPECT_THROW(FeatureFractionForVariance(curve, 0.0), std::invalid_argument);
  EXPECT_THROW(FeatureFractionForVariance(curve, 1.01), std::invalid_argument);
  EXPECT_THROW(FeatureFractionForVariance(curve, std::nan("")), std::invalid_argument);
  VarianceCurve partial;
  partial.n_features = 10;
  partial.fraction = {0.1, 0.2};
  partial.cumulative_variance = {0.8, 0.9};
  EXPECT_DOUBLE_EQ(FeatureFractionForVariance(partial, 0.85), 0.2);
  EXPECT_THROW(FeatureFractionForVariance(partial, 0.95), std::invalid_argument);
  EXPECT_THROW(FeatureFractionForVariance(VarianceCurve{}, 0.5), std::invalid_argument);
}

TEST(PcaAnalysisTest, MaeFallsAsTheVarianceTargetRises) {
  const auto maps = CoverageMaps(32, 60, 4);
  double previous = INFINITY;
  for (double target : {0.9, 0.99, 0.999}) {
    MapCompressorOptions o;
    o.pca.variance = target;
    MapCompressor c(32, o);
    c.FitBatch(maps);
    const std::vector<double> mae = ReconstructionMaeDb(c, maps);
    ASSERT_EQ(mae.size(), maps.size());
    for (double e : mae) EXPECT_GE(e, 0.0);
    const double mean = std::accumulate(mae.begin(), mae.end(), 0.0) / mae.size();
    EXPECT_LT(mean, previous) << target;
    previous = mean;
  }
  // All components: exact up to float rounding.
  MapCompressorOptions all;
  all.pca = PcaOptions{};
  MapCompressor c(32, all);
  c.FitBatch(maps);
  for (double e : ReconstructionMaeDb(c, maps)) EXPECT_LT(e, 1e-3);
}

TEST(PcaAnalysisTest, RejectsBadInput) {
  const auto maps = CoverageMaps(16, 5, 5);
  EXPECT_THROW(PcaVarianceCurve({maps[0]}, CompressionMode::kRows), std::invalid_argument);
  std::vector<RowMatrixXf> mixed = maps;
  mixed[2] = RowMatrixXf::Zero(8, 8);
  try {
    PcaVarianceCurve(mixed, CompressionMode::kMaps);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "maps[2]: expected 16 x 16, got 8 x 8");
  }
  mixed[2] = maps[2];
  mixed[3](0, 0) = NAN;
  EXPECT_THROW(PcaVarianceCurve(mixed, CompressionMode::kRows), std::invalid_argument);

  MapCompressor c(16);
  EXPECT_THROW(ReconstructionMaeDb(c, maps), NotFittedError);
  c.FitBatch(maps);
  try {
    ReconstructionMaeDb(c, {maps[0], RowMatrixXf::Zero(16, 4)});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "maps[1]: expected 16 x 16, got 16 x 4");
  }
}

}  // namespace
}  // namespace uavrelay
