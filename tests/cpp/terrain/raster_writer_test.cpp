// Tests of WriteGeoTiff (cpp/src/terrain/raster_writer.cpp): round trips through
// GDAL (values, geotransform, CRS, band description, compression), local
// metres when the terrain has no georeference, errors, and a round trip
// Terrain::FromFile(WriteGeoTiff(...)).
#include "uavrelay/terrain/raster_writer.hpp"

#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "uavrelay/error.hpp"
#include "uavrelay/terrain/terrain.hpp"

namespace uavrelay {
namespace {

namespace fs = std::filesystem;

class RasterWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    GDALAllRegister();
    static std::atomic<int> counter{0};
    const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
    dir_ = fs::temp_directory_path() / ("uavrelay_raster_writer_test_" + std::to_string(stamp) +
                                        "_" + std::to_string(counter++));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }
  std::string File(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

constexpr int kCells = 32;
constexpr double kCell = 50.0;

std::vector<float> Ramp(int n) {
  std::vector<float> values(static_cast<std::size_t>(n) * n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      values[static_cast<std::size_t>(i) * n + j] =
          100.0f + 1.5f * i - 0.25f * j + 0.125f * ((i * j) % 7);
    }
  }
  return values;
}

std::string Utm29Wkt() {
  OGRSpatialReference srs;
  srs.importFromEPSG(32629);
  char* wkt = nullptr;
  srs.exportToWkt(&wkt);
  std::string result(wkt);
  CPLFree(wkt);
  return result;
}

Terrain GeoreferencedTerrain() {
  Terrain t = Terrain::FromArray(Ramp(kCells), kCells, kCells, kCell);
  GeoReference g;
  g.known = true;
  g.crs_wkt = Utm29Wkt();
  g.origin_x = 512000.0;
  g.origin_y = 4507000.0;
  t.set_georeference(g);
  return t;
}

std::vector<float> ReadBand(GDALDataset& ds) {
  std::vector<float> values(static_cast<std::size_t>(ds.GetRasterXSize()) * ds.GetRasterYSize());
  EXPECT_EQ(ds.GetRasterBand(1)->RasterIO(GF_Read, 0, 0, ds.GetRasterXSize(), ds.GetRasterYSize(),
                                          values.data(), ds.GetRasterXSize(), ds.GetRasterYSize(),
                                          GDT_Float32, 0, 0),
            CE_None);
  return values;
}

TEST_F(RasterWriterTest, RoundTripKeepsValuesGeotransformAndCrs) {
  const Terrain t = GeoreferencedTerrain();
  const std::string path = File("coverage.tif");
  const std::vector<float> values = Ramp(kCells);
  WriteGeoTiff(path, values, t, "received power (dBm)");
  ASSERT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp"));

  GDALDatasetUniquePtr ds(GDALDataset::Open(path.c_str(), GDAL_OF_RASTER));
  ASSERT_TRUE(ds);
  EXPECT_STREQ(ds->GetDriver()->GetDescription(), "GTiff");
  ASSERT_EQ(ds->GetRasterXSize(), kCells);
  ASSERT_EQ(ds->GetRasterYSize(), kCells);
  ASSERT_EQ(ds->GetRasterCount(), 1);
  GDALRasterBand* band = ds->GetRasterBand(1);
  EXPECT_EQ(band->GetRasterDataType(), GDT_Float32);
  EXPECT_STREQ(band->GetDescription(), "received power (dBm)");
  const char* compression = ds->GetMetadataItem("COMPRESSION", "IMAGE_STRUCTURE");
  ASSERT_NE(compression, nullptr);
  EXPECT_STREQ(compression, "DEFLATE");
  EXPECT_EQ(ReadBand(*ds), values);

  double gt[6];
  ASSERT_EQ(ds->GetGeoTransform(gt), CE_None);
  EXPECT_DOUBLE_EQ(gt[0], 512000.0);
  EXPECT_DOUBLE_EQ(gt[1], kCell);
  EXPECT_DOUBLE_EQ(gt[2], 0.0);
  EXPECT_DOUBLE_EQ(gt[3], 4507000.0);
  EXPECT_DOUBLE_EQ(gt[4], 0.0);
  EXPECT_DOUBLE_EQ(gt[5], -kCell);
  const OGRSpatialReference* srs = ds->GetSpatialRef();
  ASSERT_NE(srs, nullptr);
  OGRSpatialReference expected;
  expected.importFromEPSG(32629);
  EXPECT_TRUE(srs->IsSame(&expected));
}

TEST_F(RasterWriterTest, WithoutGeoreferenceUsesLocalMetresAndNoCrs) {
  const Terrain t = Terrain::FromArray(Ramp(kCells), kCells, kCells, kCell);
  const std::string path = File("local.tif");
  WriteGeoTiff(path, Ramp(kCells), t, "elevation (m)");
  GDALDatasetUniquePtr ds(GDALDataset::Open(path.c_str(), GDAL_OF_RASTER));
  ASSERT_TRUE(ds);
  double gt[6];
  ASSERT_EQ(ds->GetGeoTransform(gt), CE_None);
  const double expected[6] = {0.0, kCell, 0.0, kCells * kCell, 0.0, -kCell};
  for (int k = 0; k < 6; ++k) EXPECT_DOUBLE_EQ(gt[k], expected[k]) << k;
  EXPECT_EQ(ds->GetSpatialRef(), nullptr);
  EXPECT_EQ(ReadBand(*ds), Ramp(kCells));
}

TEST_F(RasterWriterTest, OverwritesAnExistingFile) {
  const Terrain t = GeoreferencedTerrain();
  const std::string path = File("again.tif");
  WriteGeoTiff(path, std::vector<float>(kCells * kCells, 1.0f), t, "first");
  WriteGeoTiff(path, Ramp(kCells), t, "second");
  GDALDatasetUniquePtr ds(GDALDataset::Open(path.c_str(), GDAL_OF_RASTER));
  ASSERT_TRUE(ds);
  EXPECT_STREQ(ds->GetRasterBand(1)->GetDescription(), "second");
  EXPECT_EQ(ReadBand(*ds), Ramp(kCells));
  // Only the output file remains in the directory.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) {
    ++files;
    EXPECT_EQ(entry.path().filename(), "again.tif");
  }
  EXPECT_EQ(files, 1);
}

TEST_F(RasterWriterTest, WrongSizeIsInvalidArgument) {
  const Terrain t = GeoreferencedTerrain();
  const std::string path = File("wrong.tif");
  try {
    WriteGeoTiff(path, std::vector<float>(10, 0.0f), t, "x");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("values"), std::string::npos) << message;
    EXPECT_NE(message.find("1024"), std::string::npos) << message;
    EXPECT_NE(message.find("got 10"), std::string::npos) << message;
  }
  EXPECT_FALSE(fs::exists(path));
}

TEST_F(RasterWriterTest, UnwritablePathIsAnErrorNamingThePath) {
  const Terrain t = GeoreferencedTerrain();
  const std::string path = File("no_such_dir/out.tif");
  try {
    WriteGeoTiff(path, Ramp(kCells), t, "x");
    FAIL() << "no exception";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path), std::string::npos) << message;
  }
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  EXPECT_FALSE(fs::exists(path));
}

TEST_F(RasterWriterTest, RenameOntoADirectoryFailsAndRemovesTheTemporary) {
  const Terrain t = GeoreferencedTerrain();
  const std::string path = File("a_directory");
  fs::create_directories(fs::path(path) / "child");  // non-empty directory
  EXPECT_THROW(WriteGeoTiff(path, Ramp(kCells), t, "x"), Error);
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  EXPECT_TRUE(fs::is_directory(path));
}

TEST_F(RasterWriterTest, FromFileReadsBackAWrittenTerrain) {
  const Terrain t = GeoreferencedTerrain();
  const std::string path = File("dem.tif");
  WriteGeoTiff(path, t.elevation(), t, "elevation (m)");

  TerrainFileOptions options;
  options.size_m = t.size_m();
  options.cells = t.cells();
  const Terrain u = Terrain::FromFile(path, options);  // default centre
  EXPECT_DOUBLE_EQ(u.cell_size_m(), t.cell_size_m());
  EXPECT_NEAR(u.georeference().origin_x, t.georeference().origin_x, 1e-6);
  EXPECT_NEAR(u.georeference().origin_y, t.georeference().origin_y, 1e-6);
  OGRSpatialReference a, b;
  ASSERT_EQ(a.importFromWkt(u.georeference().crs_wkt.c_str()), OGRERR_NONE);
  ASSERT_EQ(b.importFromWkt(t.georeference().crs_wkt.c_str()), OGRERR_NONE);
  EXPECT_TRUE(a.IsSame(&b));
  ASSERT_EQ(u.elevation().size(), t.elevation().size());
  for (std::size_t k = 0; k < t.elevation().size(); ++k) {
    ASSERT_NEAR(u.elevation()[k], t.elevation()[k], 1e-3) << k;
  }

  // An explicit centre in CRS units; a sub-window at the same resolution.
  options.center_is_lonlat = false;
  options.center =
      std::array<double, 2>{t.georeference().origin_x + 400.0, t.georeference().origin_y - 600.0};
  options.size_m = 400.0;
  options.cells = 8;
  const Terrain w = Terrain::FromFile(path, options);
  for (int i = 0; i < 8; ++i) {
    for (int j = 0; j < 8; ++j) {
      ASSERT_NEAR(w.ElevationAt(i, j), t.ElevationAt(i + 8, j + 4), 1e-3) << i << ", " << j;
    }
  }
}

}  // namespace
}  // namespace uavrelay
