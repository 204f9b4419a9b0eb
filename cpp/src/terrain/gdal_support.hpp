// Internal GDAL helpers shared by terrain_file.cpp and raster_writer.cpp
// (not installed): one-time driver registration, a scope that keeps GDAL's
// error chatter off stderr, opening rasters with messages that name the
// option ("dem_path", "forest_path") and the file, raster extents in another
// CRS, and warping one band onto a square north-up grid (GDALWarp, MEM).
// Every CRS here uses the traditional GIS axis order: (x, y) is (easting,
// northing) or (longitude, latitude).
#pragma once

#include <cpl_error.h>
#include <gdal.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <mutex>
#include <string>
#include <vector>

namespace uavrelay {
namespace gdal_support {

// Registers every GDAL driver, once per process.
inline void EnsureRegistered() {
  static std::once_flag once;
  std::call_once(once, [] { GDALAllRegister(); });
}

// While alive, GDAL errors on this thread are recorded (CPLGetLastErrorMsg)
// instead of printed. Resets the last error on entry.
class QuietErrors {
 public:
  QuietErrors() {
    CPLPushErrorHandler(CPLQuietErrorHandler);
    CPLErrorReset();
  }
  ~QuietErrors() { CPLPopErrorHandler(); }
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;
};

// The last GDAL error message, or a placeholder when GDAL gave none.
inline std::string LastMessage() {
  const char* message = CPLGetLastErrorMsg();
  if (message == nullptr || message[0] == '\0') return "(no GDAL message)";
  return message;
}

// Axis-aligned bounds in some CRS.
struct Extent {
  double min_x = 0.0, min_y = 0.0, max_x = 0.0, max_y = 0.0;
};

// A square north-up output grid: CRS (WKT), window bounds in CRS units,
// cells per side.
struct Grid {
  std::string wkt;
  Extent window;
  int cells = 0;
};

// "'path'".
std::string Quote(const std::string& path);

// "[min_x, max_x] x [min_y, max_y]".
std::string FormatExtent(const Extent& extent);

// Opens path read-only as a raster with at least one band; throws
// uavrelay::Error "<field>: cannot open '<path>' as a raster: <GDAL message>".
GDALDatasetUniquePtr OpenRaster(const std::string& field, const std::string& path);

// The raster's CRS, or its GCPs' CRS; throws uavrelay::Error when it has
// neither.
OGRSpatialReference RasterCrs(GDALDataset& ds, const std::string& field, const std::string& path);

// The CRS as single-line WKT2; throws uavrelay::Error.
std::string ExportWkt(const OGRSpatialReference& crs);

// Bounds, in the CRS target_wkt, of a 21 x 21 lattice of pixel positions
// spanning the raster (geotransform or GCPs, reprojected by GDAL).
Extent RasterExtent(GDALDataset& ds, const std::string& target_wkt, const std::string& field,
                    const std::string& path);

// Transforms (x, y) in place from `from` to `to`; throws uavrelay::Error
// naming `what`.
void TransformPoint(const OGRSpatialReference& from, const OGRSpatialReference& to, double& x,
                    double& y, const std::string& what);

// A one-band VRT view of `band` (1-based) when the dataset has several
// bands; null when it has only one (use the dataset itself).
GDALDatasetUniquePtr SelectBand(GDALDataset& ds, int band, const std::string& field,
                                const std::string& path);

// Warps band 1 of src onto grid (GDALWarp -of MEM -t_srs -te -ts, the given
// -r resampling and -ot type, -dstnodata dst_nodata, -srcnodata when the band
// declares one). Returns cells * cells values, row-major, row 0 north.
// Throws uavrelay::Error when the source cannot be read.
std::vector<double> WarpToGrid(GDALDataset& src, const Grid& grid, const char* resampling,
                               const char* type, double dst_nodata, const std::string& field,
                               const std::string& path);

}  // namespace gdal_support
}  // namespace uavrelay
