// Writing grids as georeferenced GeoTIFF files through GDAL.
//
// The file's geotransform puts row 0, column 0 at the terrain's origin (its
// GeoReference, or (0, size_m) in local metres when unknown) with square
// cells of terrain.cell_size_m() and north up; the CRS is the terrain's when
// known.
#pragma once

#include <string>
#include <vector>

#include "uavrelay/terrain/terrain.hpp"

namespace uavrelay {

// Writes a float32 rows x cols (the terrain's grid) band to path as GeoTIFF.
// Throws uavrelay::Error when the
// file cannot be written, std::invalid_argument when values.size() does not
// match the grid.
void WriteGeoTiff(const std::string& path, const std::vector<float>& values, const Terrain& terrain,
                  const std::string& band_description);

}  // namespace uavrelay
