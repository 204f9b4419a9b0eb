// libuavrelay_gdal.so, in the Python package's lib/ folder: the core library's GDAL
// entry points (Terrain::FromFile, terrain_file.cpp; WriteGeoTiff,
// raster_writer.cpp) behind two C functions, which uavrelay._core's
// raster_forward.cpp loads with dlopen on first use. So `import uavrelay`
// does not load GDAL, and no Python (nor the GIL) is involved in reading a
// raster: environments built on OpenMP threads read their DEM the same way.
//
// Errors cross as a kind and a message (RasterCallStatus) and are rethrown
// as the same C++ types on the other side.
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "terrain/raster_call.hpp"
#include "uavrelay/error.hpp"
#include "uavrelay/terrain/raster_writer.hpp"
#include "uavrelay/terrain/terrain.hpp"

namespace {

template <typename F>
int Guarded(F&& f, std::string* message) {
  using uavrelay::bindings::RasterCallStatus;
  try {
    f();
    return static_cast<int>(RasterCallStatus::kOk);
  } catch (const uavrelay::Error& e) {
    *message = e.what();
    return static_cast<int>(RasterCallStatus::kError);
  } catch (const std::invalid_argument& e) {
    *message = e.what();
    return static_cast<int>(RasterCallStatus::kInvalidArgument);
  } catch (const std::exception& e) {
    *message = e.what();
    return static_cast<int>(RasterCallStatus::kOther);
  }
}

}  // namespace

extern "C" __attribute__((visibility("default"))) int uavrelay_gdal_read_terrain(
    const std::string* dem_path, const uavrelay::TerrainFileOptions* options,
    std::optional<uavrelay::Terrain>* out, std::string* message) {
  return Guarded([&] { out->emplace(uavrelay::Terrain::FromFile(*dem_path, *options)); }, message);
}

extern "C" __attribute__((visibility("default"))) int uavrelay_gdal_write_geotiff(
    const std::string* path, const std::vector<float>* values, const uavrelay::Terrain* terrain,
    const std::string* band_description, std::string* message) {
  return Guarded([&] { uavrelay::WriteGeoTiff(*path, *values, *terrain, *band_description); },
                 message);
}
