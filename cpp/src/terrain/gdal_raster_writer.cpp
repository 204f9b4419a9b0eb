// The GDAL plug-in's GeoTIFF writer (gdal_backend.hpp), for WriteGeoTiff: a
// float32 grid as a one-band, DEFLATE-compressed GeoTIFF.
//
// Geotransform (origin_x, cell, 0, origin_y, 0, -cell) from the terrain's
// GeoReference when known, else (0, cell, 0, size_m, 0, -cell) in local
// metres without a CRS. The file is written to path + ".tmp" and renamed onto
// path, so readers never see a partial file; the temporary file is removed
// on failure.
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "terrain/gdal_backend.hpp"
#include "terrain/gdal_support.hpp"
#include "uavrelay/error.hpp"

namespace uavrelay {
namespace {

// Removes the temporary file unless disarmed.
class TempFileGuard {
 public:
  explicit TempFileGuard(std::string path) : path_(std::move(path)) {}
  ~TempFileGuard() {
    if (armed_) std::remove(path_.c_str());
  }
  TempFileGuard(const TempFileGuard&) = delete;
  TempFileGuard& operator=(const TempFileGuard&) = delete;
  void Disarm() { armed_ = false; }

 private:
  std::string path_;
  bool armed_ = true;
};

}  // namespace

void GdalWriteGeoTiff(const std::string& path, const std::vector<float>& values,
                      const Terrain& terrain, const std::string& band_description) {
  const int rows = terrain.rows();
  const int cols = terrain.cols();
  gdal_support::EnsureRegistered();
  gdal_support::QuietErrors quiet;
  const GeoReference& georef = terrain.georeference();
  const double cell = terrain.cell_size_m();
  double geotransform[6] = {0.0, cell, 0.0, terrain.size_m(), 0.0, -cell};
  OGRSpatialReference crs;
  if (georef.known) {
    geotransform[0] = georef.origin_x;
    geotransform[3] = georef.origin_y;
    if (!georef.crs_wkt.empty() && crs.importFromWkt(georef.crs_wkt.c_str()) != OGRERR_NONE) {
      throw Error("georeference.crs_wkt: cannot parse the CRS for '" + path +
                  "': " + gdal_support::LastMessage());
    }
  }

  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
  if (driver == nullptr) {
    throw Error("path: cannot write '" + path + "': the GDAL GTiff driver is not available");
  }
  const std::string temp_path = path + ".tmp";
  TempFileGuard guard(temp_path);
  const auto fail = [&](const std::string& what) {
    throw Error("path: cannot " + what + " '" + path + "' (via '" + temp_path +
                "'): " + gdal_support::LastMessage());
  };
  {
    char** create_options = CSLSetNameValue(nullptr, "COMPRESS", "DEFLATE");
    GDALDatasetUniquePtr ds(driver->Create(temp_path.c_str(), cols, rows,
                                           /*nBands=*/1, GDT_Float32, create_options));
    CSLDestroy(create_options);
    if (!ds) fail("create");
    if (ds->SetGeoTransform(geotransform) != CE_None) fail("georeference");
    if (!crs.IsEmpty() && ds->SetSpatialRef(&crs) != CE_None) {
      fail("set the CRS of");
    }
    GDALRasterBand* band = ds->GetRasterBand(1);
    band->SetDescription(band_description.c_str());
    if (band->RasterIO(GF_Write, 0, 0, cols, rows, const_cast<float*>(values.data()), cols, rows,
                       GDT_Float32, 0, 0) != CE_None) {
      fail("write");
    }
    CPLErrorReset();
    ds.reset();  // closes the file, flushing compressed blocks
    if (CPLGetLastErrorType() == CE_Failure) fail("finish writing");
  }
  if (std::rename(temp_path.c_str(), path.c_str()) != 0) {
    throw Error("path: cannot rename '" + temp_path + "' to '" + path +
                "': " + std::strerror(errno));
  }
  guard.Disarm();
}

}  // namespace uavrelay
