// The call convention between uavrelay._core (raster_forward.cpp) and
// libuavrelay_gdal.so (gdal_entry.cpp): both are built from the same sources,
// so the C++ types passed by pointer have one layout; errors come back as a
// status and a message.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "uavrelay/terrain/terrain.hpp"

namespace uavrelay::bindings {

enum class RasterCallStatus : int {
  kOk = 0,
  kError = 1,            // uavrelay::Error
  kInvalidArgument = 2,  // std::invalid_argument
  kOther = 3,            // any other std::exception
};

using ReadTerrainFn = int (*)(const std::string* dem_path, const TerrainFileOptions* options,
                              std::optional<Terrain>* out, std::string* message);
using WriteGeoTiffFn = int (*)(const std::string* path, const std::vector<float>* values,
                               const Terrain* terrain, const std::string* band_description,
                               std::string* message);

inline constexpr const char* kReadTerrainSymbol = "uavrelay_gdal_read_terrain";
inline constexpr const char* kWriteGeoTiffSymbol = "uavrelay_gdal_write_geotiff";

}  // namespace uavrelay::bindings
