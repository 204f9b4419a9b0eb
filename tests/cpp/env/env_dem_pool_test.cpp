// Environment (env.hpp, env_terrain_pool.cpp): terrain pools cut from a DEM
// (a 12 km x 12 km plane written by the test in EPSG:32629), the split of
// its extent along x at env.terrain.heldout_fraction, and Terrain::FileBounds.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "terrain/gdal_test_rasters.hpp"
#include "uavrelay/config/config.hpp"
#include "uavrelay/env/env.hpp"

namespace uavrelay {
namespace {

using testing_gdal::kX0;
using testing_gdal::kY0;
using testing_gdal::MessageOf;

class DemPoolTest : public testing_gdal::TerrainFileTest {
 protected:
  void SetUp() override {
    path_ = dir_.File("plane.tif");
    testing_gdal::WriteRaster(path_, testing_gdal::ProjectedSpec(), testing_gdal::kPlane);
  }
  Config PoolConfig(const std::string& split, int pool_size) const {
    Config c;
    c.seed = 3;
    c.env.area_m = 3000.0;
    c.env.cells = 8;
    c.env.users.count = 3;
    c.env.users.max_spread_m = 1000.0;
    c.env.observation.mode = "raw";
    c.env.scenario.redraw = "per_episode";
    c.env.terrain.source = "file";
    c.env.terrain.dem_path = path_;
    c.env.terrain.split = split;
    c.env.terrain.pool_size = pool_size;
    return c;
  }
  std::string path_;
};

TEST_F(DemPoolTest, FileBoundsIsTheRastersExtent) {
  const RasterBounds b = Terrain::FileBounds(path_);
  EXPECT_NEAR(b.min_x, kX0, 1e-6);
  EXPECT_NEAR(b.max_x, kX0 + 12000.0, 1e-6);
  EXPECT_NEAR(b.min_y, kY0, 1e-6);
  EXPECT_NEAR(b.max_y, kY0 + 12000.0, 1e-6);
  EXPECT_EQ(b.metres_per_unit, 1.0);
}

// The split line at x0 + 0.6 * 12 km = x0 + 7200 m.
TEST_F(DemPoolTest, TrainTilesLieWestAndHeldoutTilesEastOfTheLine) {
  const double line = kX0 + 7200.0;
  for (const std::string split : {"train", "heldout"}) {
    Environment env(PoolConfig(split, 5));
    ASSERT_EQ(env.terrain_pool_size(), 5);
    std::set<double> origins;
    for (int e = 0; e < 30; ++e) {
      env.Reset();
      const GeoReference& g = env.terrain().georeference();
      ASSERT_TRUE(g.known);
      const double west = g.origin_x, east = g.origin_x + 3000.0;
      if (split == "train") {
        EXPECT_GE(west, kX0 - 1e-6);
        EXPECT_LE(east, line + 1e-6);
      } else {
        EXPECT_GE(west, line - 1e-6);
        EXPECT_LE(east, kX0 + 12000.0 + 1e-6);
      }
      EXPECT_GE(g.origin_y - 3000.0, kY0 - 1e-6);
      EXPECT_LE(g.origin_y, kY0 + 12000.0 + 1e-6);
      // The tile's ground is the plane at its cells.
      const auto centre = testing_gdal::CellCentre(env.terrain(), 3, 4);
      EXPECT_NEAR(env.terrain().ElevationAt(3, 4), testing_gdal::Plane(centre[0], centre[1]), 0.05);
      origins.insert(g.origin_x);
    }
    EXPECT_EQ(origins.size(), 5u) << split;  // five different tiles, each reused
  }
}

TEST_F(DemPoolTest, ARegionTooSmallForOneTileIsAnError) {
  Config c = PoolConfig("heldout", 2);
  c.env.area_m = 5000.0;  // the east part is 4.8 km wide
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] { Environment env(c); }),
            "env.terrain.split: the heldout region of '" + path_ +
                "' is 4800 m x 12000 m (x in [507200, 512000]), too small for one "
                "tile of env.area_m 5000 m");
}

TEST_F(DemPoolTest, AnExplicitTileMustLieInItsSplitsRegion) {
  Config c = PoolConfig("heldout", 0);
  c.env.terrain.center = std::array<double, 2>{kX0 + 9000.0, kY0 + 6000.0};
  c.env.terrain.center_is_lonlat = false;
  Environment inside(c);
  EXPECT_NEAR(inside.terrain().georeference().origin_x, kX0 + 7500.0, 1e-6);
  c.env.terrain.center = std::array<double, 2>{kX0 + 8000.0, kY0 + 6000.0};
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] { Environment env(c); }),
            "env.terrain.center: the tile [506500, 509500] x [4504500, 4507500] does "
            "not lie in the heldout region [507200, 512000] x [4500000, 4512000] of '" +
                path_ + "'");
  c.env.terrain.pool_size = 2;
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] { Environment env(c); }),
            "env.terrain.center: must be null with env.terrain.pool_size 2 (the tiles are "
            "drawn), got [508000, 4506000]");
}

}  // namespace
}  // namespace uavrelay
