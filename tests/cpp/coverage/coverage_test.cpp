// Coverage maps and their summary (coverage.hpp).
#include "uavrelay/coverage/coverage.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace uavrelay {
namespace {

TEST(CoverageTest, EveryCellEqualsItsChannelGain) {
  const Terrain t = Terrain::Synthetic(6000.0, 24, 5, 250.0, 0.4);
  for (Diffraction m : {Diffraction::kNone, Diffraction::kSingle, Diffraction::kBullington,
                        Diffraction::kDeygout}) {
    RadioModel r;
    r.diffraction = m;
    const Point3 uav{2100.0, 3900.0, 60.0};
    const std::vector<float> map = CoverageMap(t, r, {uav});
    ASSERT_EQ(map.size(), 24u * 24u);
    for (int i = 0; i < 24; ++i) {
      for (int j = 0; j < 24; ++j) {
        const Point3 rx{(j + 0.5) * t.cell_size_m(), (i + 0.5) * t.cell_size_m(), 1.5};
        const double expected = 36.98 + ChannelGainDb(t, r, uav, rx, Link::kUav).total_db();
        ASSERT_NEAR(map[i * 24 + j], expected, 1e-3) << DiffractionName(m) << " " << i << "," << j;
      }
    }
  }
}

TEST(CoverageTest, BestServerIsTheMaximum) {
  const Terrain t = Terrain::Synthetic(5000.0, 20, 1, 200.0, 0.3);
  const RadioModel r;
  const Point3 a{500, 500, 80}, b{4500, 4000, 120};
  const auto ma = CoverageMap(t, r, {a});
  const auto mb = CoverageMap(t, r, {b});
  const auto both = CoverageMap(t, r, {a, b});
  for (std::size_t k = 0; k < both.size(); ++k) {
    EXPECT_FLOAT_EQ(both[k], std::max(ma[k], mb[k]));
  }
}

TEST(CoverageTest, SameResultForAnyThreadCount) {
  const Terrain t = Terrain::Synthetic(8000.0, 32, 2, 300.0, 0.3);
  CoverageOptions one;
  one.num_threads = 1;
  CoverageOptions two;
  two.num_threads = 2;
  EXPECT_EQ(CoverageMap(t, RadioModel{}, {{4000, 4000, 100}}, one),
            CoverageMap(t, RadioModel{}, {{4000, 4000, 100}}, two));
}

TEST(CoverageTest, PowerFallsAwayFromUavOnFlatGround) {
  const Terrain t = Terrain::FromArray(std::vector<float>(31 * 31, 0.0f), 31, 31, 100.0);
  const auto map = CoverageMap(t, RadioModel{}, {{1550, 1550, 100}});
  EXPECT_EQ(*std::max_element(map.begin(), map.end()), map[15 * 31 + 15]);
  EXPECT_GT(map[15 * 31 + 16], map[15 * 31 + 25]);
}

TEST(CoverageTest, RejectsBadInput) {
  const Terrain t = Terrain::Synthetic(1000.0, 8, 0);
  EXPECT_THROW(CoverageMap(t, RadioModel{}, {}), std::invalid_argument);
  EXPECT_THROW(CoverageMap(t, RadioModel{}, {{2000, 10, 10}}), std::invalid_argument);
  EXPECT_THROW(CoverageMap(t, RadioModel{}, {{10, 10, -1}}), std::invalid_argument);
  CoverageOptions o;
  o.tx_power_dbm = std::nan("");
  EXPECT_THROW(CoverageMap(t, RadioModel{}, {{10, 10, 10}}, o), std::invalid_argument);
  try {
    CoverageMap(t, RadioModel{}, {{10, 10, 10}, {10, 1e6, 10}});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("uav_xyz[1]"), std::string::npos);
  }
}

TEST(CoverageTest, SummaryAggregatesInLinearPower) {
  const std::vector<float> map = {-60.0f, -70.0f, -80.0f, -90.0f};
  const CoverageSummary s = SummarizeCoverage(map, -75.0);
  const double mean_mw = (1e-6 + 1e-7 + 1e-8 + 1e-9) / 4.0;
  EXPECT_NEAR(s.mean_power_dbm, 10 * std::log10(mean_mw), 1e-9);
  EXPECT_NEAR(s.total_power_dbm, 10 * std::log10(mean_mw * 4), 1e-9);
  EXPECT_DOUBLE_EQ(s.covered_fraction, 0.5);
  EXPECT_DOUBLE_EQ(s.min_dbm, -90.0);
  EXPECT_DOUBLE_EQ(s.max_dbm, -60.0);
  EXPECT_THROW(SummarizeCoverage({}, -75.0), std::invalid_argument);
  EXPECT_THROW(SummarizeCoverage({1.0f, std::nanf("")}, -75.0), std::invalid_argument);
  EXPECT_THROW(SummarizeCoverage(map, std::nan("")), std::invalid_argument);
}

}  // namespace
}  // namespace uavrelay
