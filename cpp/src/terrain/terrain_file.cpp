// Terrain::FromFile: validates the options and reads the raster through the
// process's raster backend (raster_backend.hpp; GDAL by default).
#include <stdexcept>
#include <string>

#include "uavrelay/error.hpp"
#include "uavrelay/terrain/raster_backend.hpp"
#include "uavrelay/terrain/terrain.hpp"

namespace uavrelay {
namespace {

void ValidateOptions(const std::string& dem_path, const TerrainFileOptions& o) {
  if (dem_path.empty()) {
    throw std::invalid_argument("dem_path: must not be empty");
  }
  if (o.cells < 2) {
    throw std::invalid_argument("cells: must be >= 2, got " + std::to_string(o.cells));
  }
  RequirePositive("size_m", o.size_m);
  if (o.forest_resampling != "mode" && o.forest_resampling != "nearest") {
    throw std::invalid_argument("forest_resampling: must be \"mode\" or \"nearest\", got \"" +
                                o.forest_resampling + "\"");
  }
  if (o.band < 1) {
    throw std::invalid_argument("band: must be >= 1, got " + std::to_string(o.band));
  }
  if (o.center) {
    RequireFinite("center[0]", (*o.center)[0]);
    RequireFinite("center[1]", (*o.center)[1]);
    if (o.center_is_lonlat) {
      const double lon = (*o.center)[0], lat = (*o.center)[1];
      if (lon < -180.0 || lon > 180.0) {
        throw std::invalid_argument("center[0]: longitude must be in [-180, 180] degrees, got " +
                                    FormatValue(lon));
      }
      if (lat < -90.0 || lat > 90.0) {
        throw std::invalid_argument("center[1]: latitude must be in [-90, 90] degrees, got " +
                                    FormatValue(lat));
      }
    }
  }
}

}  // namespace

Terrain Terrain::FromFile(const std::string& dem_path, const TerrainFileOptions& options) {
  ValidateOptions(dem_path, options);
  return ActiveRasterBackend()->ReadTerrain(dem_path, options);
}

RasterBounds Terrain::FileBounds(const std::string& dem_path) {
  if (dem_path.empty()) throw std::invalid_argument("dem_path: must not be empty");
  return ActiveRasterBackend()->ReadBounds(dem_path);
}

RasterBounds RasterBackend::ReadBounds(const std::string& dem_path) const {
  throw Error("dem_path: the raster backend '" + Name() + "' cannot report the extent of '" +
              dem_path + "'");
}

}  // namespace uavrelay
