// The seam between the core library and raster files: reading a DEM (and
// forest map) onto a terrain grid, and writing a grid as GeoTIFF.
//
// The core (libuavrelay.so) links no raster library. Terrain::FromFile and
// WriteGeoTiff validate their arguments and call the process's raster
// backend, which is, unless SetRasterBackend installed another one, the GDAL
// plug-in libuavrelay_gdal.so, loaded with dlopen on the first call from the
// folder libuavrelay.so was loaded from (or from the path in the environment
// variable UAVRELAY_RASTER_PLUGIN). The plug-in links the same
// libuavrelay.so, so types and exceptions cross the seam unchanged: one
// definition of each core function in the process, whoever calls it.
//
// A plug-in is a shared library that exports
//   extern "C" uavrelay::RasterBackend* uavrelay_create_raster_backend();
// returning a backend that lives as long as the process (it is never
// deleted; plug-ins are never unloaded).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "uavrelay/terrain/terrain.hpp"

namespace uavrelay {

class RasterBackend {
 public:
  virtual ~RasterBackend() = default;

  // A short name for messages ("gdal").
  virtual std::string Name() const = 0;

  // Terrain::FromFile after validation (terrain.hpp): dem_path is not empty
  // and options are in range. Throws uavrelay::Error for unreadable files
  // and windows without data, std::invalid_argument for options the file
  // cannot satisfy (a band it lacks).
  virtual Terrain ReadTerrain(const std::string& dem_path,
                              const TerrainFileOptions& options) const = 0;

  // Terrain::FileBounds after validation (dem_path is not empty). The
  // default throws uavrelay::Error naming the backend: a backend that reads
  // no extents cannot cut terrain pools from a DEM.
  virtual RasterBounds ReadBounds(const std::string& dem_path) const;

  // WriteGeoTiff after validation (raster_writer.hpp): path is not empty and
  // values holds terrain.rows() * terrain.cols() values. Throws
  // uavrelay::Error when the file cannot be written.
  virtual void WriteGeoTiff(const std::string& path, const std::vector<float>& values,
                            const Terrain& terrain, const std::string& band_description) const = 0;
};

// The symbol a raster plug-in exports, and the type of its function.
inline constexpr const char* kRasterPluginEntry = "uavrelay_create_raster_backend";
using RasterPluginEntry = RasterBackend* (*)();

// File name of the GDAL plug-in, looked up beside libuavrelay.so.
inline constexpr const char* kGdalPluginFile = "libuavrelay_gdal.so";

// Installs backend for every later raster call of the process; nullptr
// restores the default (the plug-in). Thread-safe.
void SetRasterBackend(std::shared_ptr<const RasterBackend> backend);

// The backend raster calls use now: the one installed, else the plug-in,
// loaded on the first call (thread-safe; a failed load throws
// uavrelay::Error naming the file and dlopen's reason, and is retried on
// the next call).
std::shared_ptr<const RasterBackend> ActiveRasterBackend();

// The path the default plug-in is loaded from: $UAVRELAY_RASTER_PLUGIN when
// set and not empty, else kGdalPluginFile in the folder of libuavrelay.so.
std::string RasterPluginPath();

// Whether the default plug-in has been loaded into this process.
bool RasterPluginLoaded();

}  // namespace uavrelay
