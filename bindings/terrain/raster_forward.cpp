// Linked into uavrelay._core only, in place of the core library's
// terrain_file.cpp and raster_writer.cpp: the two entry points that need GDAL,
// Terrain::FromFile and WriteGeoTiff, call the library's real ones in
// libuavrelay_gdal.so (gdal_entry.cpp), which sits in the module's lib/
// folder and is loaded with dlopen on first use. So `import uavrelay` does not load GDAL
// (about 0.1 s and 280 shared libraries), while Terrain.from_file,
// write_geotiff and environments whose configuration names a DEM
// (env_scenario.cpp) work as before, on any thread and without the GIL.
//
// The linker takes these definitions from the module's own objects and so
// never extracts the two GDAL members from libuavrelay.a; were anything else
// to pull them in, the link fails with a duplicate symbol rather than picking
// one silently.
#include <dlfcn.h>

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "terrain/raster_call.hpp"
#include "uavrelay/error.hpp"
#include "uavrelay/terrain/raster_writer.hpp"
#include "uavrelay/terrain/terrain.hpp"

#ifndef UAVRELAY_GDAL_LIBRARY
#error "UAVRELAY_GDAL_LIBRARY: the file name of libuavrelay_gdal.so (CMakeLists.txt)"
#endif

namespace uavrelay {
namespace {

struct GdalEntryPoints {
  bindings::ReadTerrainFn read = nullptr;
  bindings::WriteGeoTiffFn write = nullptr;
};

// The folder of this module's own file; libuavrelay_gdal.so is in its lib/.
std::string ModuleFolder() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&ModuleFolder), &info) == 0 || info.dli_fname == nullptr) {
    throw Error("raster files: cannot locate the uavrelay._core module file");
  }
  const std::string self = info.dli_fname;
  const std::size_t slash = self.rfind('/');
  return slash == std::string::npos ? "." : self.substr(0, slash);
}

GdalEntryPoints Load() {
  const std::string path = ModuleFolder() + "/" + UAVRELAY_GDAL_LIBRARY;
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = dlerror();
    throw Error("raster files need GDAL through " + path + ": " + (why ? why : "dlopen failed"));
  }
  GdalEntryPoints e;
  e.read = reinterpret_cast<bindings::ReadTerrainFn>(dlsym(handle, bindings::kReadTerrainSymbol));
  e.write =
      reinterpret_cast<bindings::WriteGeoTiffFn>(dlsym(handle, bindings::kWriteGeoTiffSymbol));
  if (e.read == nullptr || e.write == nullptr) {
    throw Error(path + ": lacks the entry points " + bindings::kReadTerrainSymbol + " and " +
                bindings::kWriteGeoTiffSymbol);
  }
  return e;
}

// Loaded once (thread-safe); a failed load is retried on the next call.
const GdalEntryPoints& Gdal() {
  static const GdalEntryPoints entry_points = Load();
  return entry_points;
}

void Rethrow(int status, const std::string& message) {
  switch (static_cast<bindings::RasterCallStatus>(status)) {
    case bindings::RasterCallStatus::kOk:
      return;
    case bindings::RasterCallStatus::kInvalidArgument:
      throw std::invalid_argument(message);
    case bindings::RasterCallStatus::kError:
      throw Error(message);
    default:
      throw std::runtime_error(message);
  }
}

}  // namespace

Terrain Terrain::FromFile(const std::string& dem_path, const TerrainFileOptions& options) {
  std::optional<Terrain> terrain;
  std::string message;
  Rethrow(Gdal().read(&dem_path, &options, &terrain, &message), message);
  return std::move(*terrain);
}

void WriteGeoTiff(const std::string& path, const std::vector<float>& values, const Terrain& terrain,
                  const std::string& band_description) {
  std::string message;
  Rethrow(Gdal().write(&path, &values, &terrain, &band_description, &message), message);
}

}  // namespace uavrelay
