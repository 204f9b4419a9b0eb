// The pybind11 module uavrelay._gdal: the core library's GDAL entry points
// (Terrain::FromFile, terrain_file.cpp; WriteGeoTiff, raster_writer.cpp) for
// uavrelay._core, whose raster_forward.cpp calls them. Imported on first use,
// so that GDAL is loaded only by programs that read or write rasters.
// Arguments arrive validated and converted by the bindings of
// bindings/terrain/terrain.cpp; the Terrain type is the one _core registers.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "uavrelay/terrain/raster_writer.hpp"
#include "uavrelay/terrain/terrain.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_gdal, m) {
  m.doc() = "uavrelay raster files through GDAL (used by uavrelay._core)";
  py::module_::import("uavrelay._core");
  m.def(
      "terrain_from_file",
      [](const std::string& dem_path, const std::string& forest_path, double size_m, int cells,
         std::optional<std::array<double, 2>> center, bool center_is_lonlat,
         std::vector<int> forest_classes, const std::string& forest_resampling, int band) {
        uavrelay::TerrainFileOptions o;
        o.forest_path = forest_path;
        o.size_m = size_m;
        o.cells = cells;
        o.center = center;
        o.center_is_lonlat = center_is_lonlat;
        o.forest_classes = std::move(forest_classes);
        o.forest_resampling = forest_resampling;
        o.band = band;
        py::gil_scoped_release release;
        return uavrelay::Terrain::FromFile(dem_path, o);
      },
      "Terrain::FromFile (terrain.hpp).");
  m.def(
      "write_geotiff",
      [](const std::string& path,
         py::array_t<float, py::array::c_style | py::array::forcecast> array,
         const uavrelay::Terrain& terrain, const std::string& description) {
        std::vector<float> values(array.data(), array.data() + array.size());
        py::gil_scoped_release release;
        uavrelay::WriteGeoTiff(path, values, terrain, description);
      },
      "WriteGeoTiff (raster_writer.hpp).");
}
