// Terrain grid, synthetic relief and bilinear heights (terrain.hpp).
#include "uavrelay/terrain/terrain.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace uavrelay {
namespace {

TEST(TerrainTest, SyntheticIsSeededAndSpansRelief) {
  const Terrain a = Terrain::Synthetic(28000.0, 64, 7, 300.0, 0.3);
  const Terrain b = Terrain::Synthetic(28000.0, 64, 7, 300.0, 0.3);
  const Terrain c = Terrain::Synthetic(28000.0, 64, 8, 300.0, 0.3);
  EXPECT_EQ(a.elevation(), b.elevation());
  EXPECT_EQ(a.forest(), b.forest());
  EXPECT_NE(a.elevation(), c.elevation());
  const auto [lo, hi] = std::minmax_element(a.elevation().begin(), a.elevation().end());
  EXPECT_FLOAT_EQ(*lo, 0.0f);
  EXPECT_NEAR(*hi, 300.0f, 1e-3);
  EXPECT_DOUBLE_EQ(a.cell_size_m(), 28000.0 / 64);
  EXPECT_DOUBLE_EQ(a.size_m(), 28000.0);
  EXPECT_FALSE(a.georeference().known);
}

TEST(TerrainTest, SyntheticForestFraction) {
  for (double f : {0.0, 0.25, 0.5, 1.0}) {
    const Terrain t = Terrain::Synthetic(10000.0, 100, 3, 100.0, f);
    const double covered =
        std::accumulate(t.forest().begin(), t.forest().end(), 0.0) / t.forest().size();
    EXPECT_NEAR(covered, f, 0.01) << f;
  }
}

TEST(TerrainTest, SyntheticRejectsBadArguments) {
  EXPECT_THROW(Terrain::Synthetic(0.0, 64), std::invalid_argument);
  EXPECT_THROW(Terrain::Synthetic(-5.0, 64), std::invalid_argument);
  EXPECT_THROW(Terrain::Synthetic(1000.0, 1), std::invalid_argument);
  EXPECT_THROW(Terrain::Synthetic(1000.0, 16, 0, -1.0), std::invalid_argument);
  EXPECT_THROW(Terrain::Synthetic(1000.0, 16, 0, 10.0, 1.5), std::invalid_argument);
  EXPECT_THROW(Terrain::Synthetic(std::nan(""), 16), std::invalid_argument);
  try {
    Terrain::Synthetic(1000.0, 1);
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "cells: must be >= 2, got 1");
  }
}

TEST(TerrainTest, BilinearBetweenCellCentres) {
  // z = 2 x + 3 y at cell centres is reproduced exactly between them.
  const int n = 8;
  const double cell = 10.0;
  std::vector<float> e(n * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) e[i * n + j] = 2.0f * (j + 0.5f) * 10 + 3.0f * (i + 0.5f) * 10;
  const Terrain t = Terrain::FromArray(e, n, n, cell);
  EXPECT_NEAR(t.GroundAt(5.0, 5.0), 25.0, 1e-4);
  EXPECT_NEAR(t.GroundAt(12.3, 47.9), 2 * 12.3 + 3 * 47.9, 1e-3);
  EXPECT_NEAR(t.GroundAt(75.0, 75.0), 375.0, 1e-3);
  // Clamped outside the outermost centres.
  EXPECT_NEAR(t.GroundAt(0.0, 0.0), t.GroundAt(5.0, 5.0), 1e-9);
  EXPECT_NEAR(t.GroundAt(80.0, 80.0), t.GroundAt(75.0, 75.0), 1e-9);
  EXPECT_FLOAT_EQ(t.ElevationAt(2, 3), e[2 * n + 3]);
}

TEST(TerrainTest, FrameRowZeroIsFirstRow) {
  std::vector<float> e(4 * 4, 0.0f);
  std::vector<std::uint8_t> f(4 * 4, 0);
  f[0 * 4 + 3] = 1;  // row 0, column 3
  const Terrain t = Terrain::FromArray(e, 4, 4, 100.0, f);
  EXPECT_TRUE(t.ForestAt(0, 3));
  EXPECT_TRUE(t.ForestAtPoint(350.0, 50.0));
  EXPECT_FALSE(t.ForestAtPoint(50.0, 350.0));
}

TEST(TerrainTest, FromArrayValidates) {
  EXPECT_THROW(Terrain::FromArray(std::vector<float>(6, 0.f), 2, 3, 1.0), std::invalid_argument);
  EXPECT_THROW(Terrain::FromArray(std::vector<float>(5, 0.f), 2, 2, 1.0), std::invalid_argument);
  EXPECT_THROW(Terrain::FromArray(std::vector<float>(4, 0.f), 2, 2, 0.0), std::invalid_argument);
  EXPECT_THROW(Terrain::FromArray(std::vector<float>(1, 0.f), 1, 1, 1.0), std::invalid_argument);
  EXPECT_THROW(Terrain::FromArray(std::vector<float>(4, 0.f), 2, 2, 1.0, {1, 0}),
               std::invalid_argument);
  std::vector<float> e(4, 0.f);
  e[3] = std::nanf("");
  try {
    Terrain::FromArray(e, 2, 2, 1.0);
    FAIL();
  } catch (const std::invalid_argument& ex) {
    EXPECT_NE(std::string(ex.what()).find("row 1, column 1"), std::string::npos);
  }
  const Terrain t = Terrain::FromArray(std::vector<float>(4, 0.f), 2, 2, 1.0);
  EXPECT_THROW(t.ElevationAt(2, 0), std::out_of_range);
  EXPECT_THROW(t.RequireInside("uav", 3.0, 0.5), std::invalid_argument);
  EXPECT_NO_THROW(t.RequireInside("uav", 2.0, 0.0));
}

}  // namespace
}  // namespace uavrelay
