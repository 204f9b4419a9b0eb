// libuavrelay_gdal.so: the GDAL raster backend and the plug-in entry point
// the core loads on the first raster call (raster_backend.hpp). It links
// libuavrelay.so, so the Terrain it returns and the exceptions it throws are
// the core's own.
#include "terrain/gdal_backend.hpp"

#include <string>
#include <vector>

#include "uavrelay/terrain/raster_backend.hpp"

namespace uavrelay {
namespace {

class GdalRasterBackend final : public RasterBackend {
 public:
  std::string Name() const override { return "gdal"; }
  Terrain ReadTerrain(const std::string& dem_path,
                      const TerrainFileOptions& options) const override {
    return GdalReadTerrain(dem_path, options);
  }
  RasterBounds ReadBounds(const std::string& dem_path) const override {
    return GdalReadBounds(dem_path);
  }
  void WriteGeoTiff(const std::string& path, const std::vector<float>& values,
                    const Terrain& terrain, const std::string& band_description) const override {
    GdalWriteGeoTiff(path, values, terrain, band_description);
  }
};

}  // namespace
}  // namespace uavrelay

extern "C" __attribute__((visibility("default"))) uavrelay::RasterBackend*
uavrelay_create_raster_backend() {
  static uavrelay::GdalRasterBackend backend;
  return &backend;
}
