// Test helpers shared by the Terrain::FromFile tests: a temporary directory,
// rasters written with GDAL in chosen CRSs, and exception-message capture.
#pragma once

#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "uavrelay/error.hpp"
#include "uavrelay/terrain/terrain.hpp"

namespace uavrelay {
namespace testing_gdal {

namespace fs = std::filesystem;
using ValueFn = std::function<double(double x, double y, int row, int col)>;

// A fresh directory under the system temporary directory, removed at exit.
class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
    path_ = fs::temp_directory_path() / ("uavrelay_terrain_file_test_" + std::to_string(stamp) +
                                         "_" + std::to_string(counter++));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  std::string File(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

struct RasterSpec {
  int cols = 100;
  int rows = 100;
  std::array<double, 6> geotransform = {0, 1, 0, 0, 0, -1};
  int epsg = 0;  // 0: no CRS
  GDALDataType type = GDT_Float32;
  std::optional<double> nodata;
  int bands = 1;
};

// Writes a GeoTIFF whose band b (1-based) holds value(x, y, row, col) + 1000
// * (b - 1), with (x, y) the georeferenced pixel centre.
void WriteRaster(const std::string& path, const RasterSpec& spec, const ValueFn& value) {
  GDALAllRegister();
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
  ASSERT_NE(driver, nullptr);
  GDALDatasetUniquePtr ds(
      driver->Create(path.c_str(), spec.cols, spec.rows, spec.bands, spec.type, nullptr));
  ASSERT_TRUE(ds) << path;
  std::array<double, 6> gt = spec.geotransform;
  ASSERT_EQ(ds->SetGeoTransform(gt.data()), CE_None);
  if (spec.epsg != 0) {
    OGRSpatialReference srs;
    ASSERT_EQ(srs.importFromEPSG(spec.epsg), OGRERR_NONE);
    ASSERT_EQ(ds->SetSpatialRef(&srs), CE_None);
  }
  std::vector<double> buffer(static_cast<std::size_t>(spec.cols) * spec.rows);
  for (int b = 1; b <= spec.bands; ++b) {
    for (int r = 0; r < spec.rows; ++r) {
      for (int c = 0; c < spec.cols; ++c) {
        const double x = gt[0] + (c + 0.5) * gt[1];
        const double y = gt[3] + (r + 0.5) * gt[5];
        buffer[static_cast<std::size_t>(r) * spec.cols + c] = value(x, y, r, c) + 1000.0 * (b - 1);
      }
    }
    GDALRasterBand* band = ds->GetRasterBand(b);
    if (spec.nodata) ASSERT_EQ(band->SetNoDataValue(*spec.nodata), CE_None);
    ASSERT_EQ(band->RasterIO(GF_Write, 0, 0, spec.cols, spec.rows, buffer.data(), spec.cols,
                             spec.rows, GDT_Float64, 0, 0),
              CE_None);
  }
}

// Plane z = 100 + 0.01 (x - x0) + 0.02 (y - y0) over a 12 km x 12 km
// EPSG:32629 raster of 30 m pixels, north-west corner (x0, y0 + 12000).
constexpr double kX0 = 500000.0;
constexpr double kY0 = 4500000.0;
double Plane(double x, double y) { return 100.0 + 0.01 * (x - kX0) + 0.02 * (y - kY0); }
RasterSpec ProjectedSpec() {
  RasterSpec spec;
  spec.cols = spec.rows = 400;
  spec.geotransform = {kX0, 30.0, 0.0, kY0 + 12000.0, 0.0, -30.0};
  spec.epsg = 32629;
  return spec;
}
const ValueFn kPlane = [](double x, double y, int, int) { return Plane(x, y); };

// Geographic tile: lon [9.0, 9.5], lat [45.0, 45.5], 600 x 600 pixels,
// z = 1000 (lon - 9) + 2000 (lat - 45).
double GeoPlane(double lon, double lat) { return 1000.0 * (lon - 9.0) + 2000.0 * (lat - 45.0); }
RasterSpec GeographicSpec() {
  RasterSpec spec;
  spec.cols = spec.rows = 600;
  spec.geotransform = {9.0, 0.5 / 600, 0.0, 45.5, 0.0, -0.5 / 600};
  spec.epsg = 4326;
  return spec;
}

// Centre of cell (row, col) of a terrain in its projected CRS.
std::array<double, 2> CellCentre(const Terrain& t, int row, int col) {
  const GeoReference& g = t.georeference();
  return {g.origin_x + (col + 0.5) * t.cell_size_m(), g.origin_y - (row + 0.5) * t.cell_size_m()};
}

OGRSpatialReference Srs(int epsg) {
  OGRSpatialReference srs;
  srs.importFromEPSG(epsg);
  srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  return srs;
}

// A (lon, lat) / (x, y) transformation between two EPSG codes.
std::unique_ptr<OGRCoordinateTransformation> Transformer(int from, int to) {
  const OGRSpatialReference a = Srs(from), b = Srs(to);
  return std::unique_ptr<OGRCoordinateTransformation>(OGRCreateCoordinateTransformation(&a, &b));
}

bool SameCrs(const std::string& wkt, int epsg) {
  OGRSpatialReference srs;
  if (srs.importFromWkt(wkt.c_str()) != OGRERR_NONE) return false;
  const OGRSpatialReference expected = Srs(epsg);
  return srs.IsSame(&expected);
}

template <typename Exception>
std::string MessageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Exception& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("WRONG EXCEPTION TYPE: ") + e.what();
  }
  return "NO EXCEPTION";
}

class TerrainFileTest : public ::testing::Test {
 protected:
  TempDir dir_;
};

}  // namespace testing_gdal
}  // namespace uavrelay
