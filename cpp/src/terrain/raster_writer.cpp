// WriteGeoTiff: validates the grid and writes it through the process's
// raster backend (raster_backend.hpp; GDAL by default).
#include "uavrelay/terrain/raster_writer.hpp"

#include <stdexcept>
#include <string>
#include <vector>

#include "uavrelay/terrain/raster_backend.hpp"

namespace uavrelay {

void WriteGeoTiff(const std::string& path, const std::vector<float>& values, const Terrain& terrain,
                  const std::string& band_description) {
  const int rows = terrain.rows();
  const int cols = terrain.cols();
  const std::size_t expected = static_cast<std::size_t>(rows) * cols;
  if (values.size() != expected) {
    throw std::invalid_argument("values: expected " + std::to_string(expected) + " values (a " +
                                std::to_string(rows) + " x " + std::to_string(cols) +
                                " grid), got " + std::to_string(values.size()));
  }
  if (path.empty()) throw std::invalid_argument("path: must not be empty");
  ActiveRasterBackend()->WriteGeoTiff(path, values, terrain, band_description);
}

}  // namespace uavrelay
