// Tests of the forest raster of Terrain::FromFile: class lists, resampling,
// another CRS, and errors that name forest_path.
#include "terrain/gdal_test_rasters.hpp"

namespace uavrelay {
namespace {

using namespace testing_gdal;  // NOLINT: test helpers

// Forest classes in vertical stripes of 50 pixels (1500 m): 0, 1, 2, 0, ...
int StripeClass(int col) { return (col / 50) % 3; }

class ForestTest : public TerrainFileTest {
 protected:
  void SetUp() override {
    dem_ = dir_.File("dem.tif");
    forest_ = dir_.File("forest.tif");
    WriteRaster(dem_, ProjectedSpec(), kPlane);
    RasterSpec spec = ProjectedSpec();
    spec.type = GDT_Byte;
    WriteRaster(forest_, spec, [](double, double, int, int c) { return StripeClass(c); });
    options_.size_m = 12000.0;
    options_.cells = 120;  // 100 m cells
    options_.forest_path = forest_;
  }
  // Checks every cell whose centre is > 100 m from a stripe boundary.
  void ExpectForest(const Terrain& t, const std::function<bool(int)>& is_forest) {
    int checked = 0;
    for (int i = 0; i < t.rows(); ++i) {
      for (int j = 0; j < t.cols(); ++j) {
        const double x = (CellCentre(t, i, j)[0] - kX0) / 30.0;  // source col
        const double to_boundary = std::fabs(x / 50.0 - std::round(x / 50.0));
        if (to_boundary * 1500.0 < 100.0) continue;
        ++checked;
        ASSERT_EQ(t.ForestAt(i, j), is_forest(StripeClass(static_cast<int>(x))))
            << "row " << i << " col " << j;
      }
    }
    EXPECT_GT(checked, 100 * 120);
  }
  std::string dem_, forest_;
  TerrainFileOptions options_;
};

TEST_F(ForestTest, ClassListSelectsForestClasses) {
  options_.forest_classes = {1};
  ExpectForest(Terrain::FromFile(dem_, options_), [](int c) { return c == 1; });
}

TEST_F(ForestTest, EmptyClassListMeansNonZero) {
  options_.forest_classes = {};
  ExpectForest(Terrain::FromFile(dem_, options_), [](int c) { return c != 0; });
}

TEST_F(ForestTest, NearestResamplingAndSeveralClasses) {
  options_.forest_classes = {0, 2};
  options_.forest_resampling = "nearest";
  ExpectForest(Terrain::FromFile(dem_, options_), [](int c) { return c != 1; });
}

TEST_F(ForestTest, ForestMapInAnotherCrs) {
  // The same stripes on a geographic grid: check the warp runs and stripes
  // come out in the right places away from boundaries.
  const std::string geo = dir_.File("forest_geo.tif");
  RasterSpec spec;
  spec.cols = 1250;  // lon [-9.05, -8.8], lat [40.6, 40.8]: covers the DEM
  spec.rows = 1000;
  spec.geotransform = {-9.05, 0.0002, 0.0, 40.8, 0.0, -0.0002};
  spec.epsg = 4326;
  spec.type = GDT_Byte;
  const auto to_utm = Transformer(4326, 32629);
  ASSERT_TRUE(to_utm);
  WriteRaster(geo, spec, [&](double lon, double lat, int, int) {
    double x = lon, y = lat;
    if (!to_utm->Transform(1, &x, &y)) return 0.0;
    const double col = (x - kX0) / 30.0;
    return col < 0 ? 0.0 : static_cast<double>(StripeClass(static_cast<int>(col)));
  });
  options_.forest_path = geo;
  options_.forest_classes = {1};
  ExpectForest(Terrain::FromFile(dem_, options_), [](int c) { return c == 1; });
}

TEST_F(ForestTest, ForestErrorsNameForestPath) {
  options_.forest_path = dir_.File("missing_forest.tif");
  std::string message = MessageOf<Error>([&] { Terrain::FromFile(dem_, options_); });
  EXPECT_EQ(message.rfind("forest_path: cannot open", 0), 0u) << message;

  const std::string no_crs = dir_.File("forest_nocrs.tif");
  RasterSpec spec = ProjectedSpec();
  spec.epsg = 0;
  spec.type = GDT_Byte;
  WriteRaster(no_crs, spec, [](double, double, int, int) { return 1.0; });
  options_.forest_path = no_crs;
  message = MessageOf<Error>([&] { Terrain::FromFile(dem_, options_); });
  EXPECT_NE(message.find("forest_path"), std::string::npos) << message;
  EXPECT_NE(message.find("no coordinate reference system"), std::string::npos) << message;

  const std::string elsewhere = dir_.File("forest_elsewhere.tif");
  spec = ProjectedSpec();
  spec.geotransform[0] += 50000.0;
  spec.type = GDT_Byte;
  WriteRaster(elsewhere, spec, [](double, double, int, int) { return 1.0; });
  options_.forest_path = elsewhere;
  message = MessageOf<Error>([&] { Terrain::FromFile(dem_, options_); });
  EXPECT_EQ(message.rfind("forest_path: window", 0), 0u) << message;
  EXPECT_NE(message.find("outside"), std::string::npos) << message;
}

}  // namespace
}  // namespace uavrelay
