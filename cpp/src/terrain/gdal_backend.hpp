// The GDAL plug-in libuavrelay_gdal.so (gdal_backend.cpp): the raster
// backend of raster_backend.hpp on GDAL. Internal to the plug-in; the core
// library never includes it.
#pragma once

#include <string>
#include <vector>

#include "uavrelay/terrain/terrain.hpp"

namespace uavrelay {

// Terrain::FromFile's reading, for validated options (gdal_terrain_reader.cpp).
Terrain GdalReadTerrain(const std::string& dem_path, const TerrainFileOptions& options);

// Terrain::FileBounds's reading (gdal_raster_bounds.cpp).
RasterBounds GdalReadBounds(const std::string& dem_path);

// WriteGeoTiff's writing, for a validated grid (gdal_raster_writer.cpp).
void GdalWriteGeoTiff(const std::string& path, const std::vector<float>& values,
                      const Terrain& terrain, const std::string& band_description);

}  // namespace uavrelay
