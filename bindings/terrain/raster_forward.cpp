// Linked into uavrelay._core only, in place of the core library's
// terrain_file.cpp and raster_writer.cpp: the two entry points that need GDAL,
// Terrain::FromFile and WriteGeoTiff, forward to the module uavrelay._gdal,
// which is imported on first use and holds the library's real ones. So
// `import uavrelay` does not load GDAL (about 0.1 s and 280 shared libraries),
// while Terrain.from_file, write_geotiff and environments whose configuration
// names a DEM (env_scenario.cpp) work as before.
//
// The linker takes these definitions from the module's own objects and so
// never extracts the two GDAL members from libuavrelay.a; were anything else
// to pull them in, the link fails with a duplicate symbol rather than picking
// one silently. Errors of _gdal (uavrelay.Error, ValueError) propagate
// unchanged as pybind11::error_already_set.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "uavrelay/terrain/raster_writer.hpp"
#include "uavrelay/terrain/terrain.hpp"

namespace py = pybind11;

namespace uavrelay {

Terrain Terrain::FromFile(const std::string& dem_path, const TerrainFileOptions& options) {
  py::gil_scoped_acquire gil;
  py::object read = py::module_::import("uavrelay._gdal").attr("terrain_from_file");
  py::object center = options.center ? py::cast(*options.center) : py::none();
  py::object terrain = read(dem_path, options.forest_path, options.size_m, options.cells, center,
                            options.center_is_lonlat, options.forest_classes,
                            options.forest_resampling, options.band);
  return terrain.cast<Terrain>();
}

void WriteGeoTiff(const std::string& path, const std::vector<float>& values, const Terrain& terrain,
                  const std::string& band_description) {
  py::gil_scoped_acquire gil;
  py::array_t<float> array(static_cast<py::ssize_t>(values.size()), values.data());
  py::module_::import("uavrelay._gdal")
      .attr("write_geotiff")(path, array, py::cast(terrain, py::return_value_policy::reference),
                             band_description);
}

}  // namespace uavrelay
