#include "uavrelay/terrain/terrain.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "uavrelay/error.hpp"

namespace uavrelay {

Terrain::Terrain(std::vector<float> elevation, std::vector<std::uint8_t> forest, int cells,
                 double cell_size_m)
    : elevation_(std::move(elevation)),
      forest_(std::move(forest)),
      cells_(cells),
      cell_size_m_(cell_size_m),
      inv_cell_(1.0 / cell_size_m) {}

Terrain Terrain::FromArray(std::vector<float> elevation, int rows, int cols, double cell_size_m,
                           std::vector<std::uint8_t> forest) {
  if (rows < 2 || cols < 2) {
    throw std::invalid_argument("elevation: needs at least 2 x 2 cells, got " +
                                std::to_string(rows) + " x " + std::to_string(cols));
  }
  if (rows != cols) {
    throw std::invalid_argument("elevation: the grid must be square, got " + std::to_string(rows) +
                                " x " + std::to_string(cols));
  }
  RequirePositive("cell_size_m", cell_size_m);
  const std::size_t n = static_cast<std::size_t>(rows) * cols;
  if (elevation.size() != n) {
    throw std::invalid_argument("elevation: expected " + std::to_string(n) + " values, got " +
                                std::to_string(elevation.size()));
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(elevation[k])) {
      throw std::invalid_argument("elevation: must be finite, got " + FormatValue(elevation[k]) +
                                  " at row " + std::to_string(k / cols) + ", column " +
                                  std::to_string(k % cols));
    }
  }
  if (forest.empty()) {
    forest.assign(n, 0);
  } else if (forest.size() != n) {
    throw std::invalid_argument("forest: expected " + std::to_string(n) +
                                " values (same shape as elevation), got " +
                                std::to_string(forest.size()));
  }
  for (auto& f : forest) f = f ? 1 : 0;
  return Terrain(std::move(elevation), std::move(forest), rows, cell_size_m);
}

float Terrain::ElevationAt(int row, int col) const {
  if (row < 0 || row >= cells_ || col < 0 || col >= cells_) {
    throw std::out_of_range("cell (" + std::to_string(row) + ", " + std::to_string(col) +
                            ") outside a " + std::to_string(cells_) + " x " +
                            std::to_string(cells_) + " grid");
  }
  return elevation_[static_cast<std::size_t>(row) * cells_ + col];
}

bool Terrain::ForestAt(int row, int col) const {
  ElevationAt(row, col);  // bounds check
  return forest_[static_cast<std::size_t>(row) * cells_ + col] != 0;
}

bool Terrain::ForestAtPoint(double x, double y) const {
  int j = static_cast<int>(std::floor(x * inv_cell_));
  int i = static_cast<int>(std::floor(y * inv_cell_));
  j = j < 0 ? 0 : (j >= cells_ ? cells_ - 1 : j);
  i = i < 0 ? 0 : (i >= cells_ ? cells_ - 1 : i);
  return forest_[static_cast<std::size_t>(i) * cells_ + j] != 0;
}

bool Terrain::ContainsPoint(double x, double y) const {
  const double s = size_m();
  return x >= 0.0 && x <= s && y >= 0.0 && y <= s;
}

void Terrain::RequireInside(const std::string& name, double x, double y) const {
  RequireFinite(name + ".x", x);
  RequireFinite(name + ".y", y);
  if (!ContainsPoint(x, y)) {
    throw std::invalid_argument(name + ": (" + FormatValue(x) + ", " + FormatValue(y) +
                                ") m is outside the area [0, " + FormatValue(size_m()) +
                                "] x [0, " + FormatValue(size_m()) + "] m");
  }
}

}  // namespace uavrelay
