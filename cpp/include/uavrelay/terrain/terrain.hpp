// Terrain: a square metric grid of ground elevation and forest cover.
//
// Models the terrain matrix M of the paper (section II-C, "State
// Representation"): elevation above sea level (float32, metres) and a forest
// mask (the vegetation loss F_j of eqs. 1-2 applies in forest cells), on a
// grid of square cells of side cell_size_m. See geometry.hpp for the frame.
//
// Sources:
//   Terrain::Synthetic  seeded fractal relief with forest patches (default,
//                       needs no data files);
//   Terrain::FromArray  user arrays;
//   Terrain::FromFile   any raster GDAL opens (GeoTIFF, SRTM .hgt), warped to
//                       the local UTM zone when its CRS is geographic.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace uavrelay {

// Where the grid sits on Earth, when known (FromFile). origin_x / origin_y are
// the projected coordinates of the grid's outer corner at row 0, column 0
// (the north-west corner of a north-up raster), in the units of crs_wkt.
struct GeoReference {
  bool known = false;
  std::string crs_wkt;  // empty when unknown
  double origin_x = 0.0;
  double origin_y = 0.0;
};

// The defaults of Terrain::Synthetic and Terrain::FromFile: a 28 km square
// (Table 2) of 128 x 128 cells; synthetic relief of 300 m with 30% forest.
inline constexpr double kDefaultTerrainSizeM = 28000.0;
inline constexpr int kDefaultTerrainCells = 128;
inline constexpr double kDefaultReliefM = 300.0;
inline constexpr double kDefaultForestFraction = 0.3;

// Options of Terrain::FromFile.
struct TerrainFileOptions {
  // Optional forest raster (any CRS GDAL can warp). Empty: no forest.
  std::string forest_path;
  // Values of the forest raster that mean forest. Empty: any non-zero value
  // (boolean rasters). Default {1}: forest / non-forest maps.
  std::vector<int> forest_classes = {1};
  // "mode" (majority of source pixels in a cell) or "nearest".
  std::string forest_resampling = "mode";
  // Side of the square window, metres, and cells per side of the output grid.
  double size_m = kDefaultTerrainSizeM;
  int cells = kDefaultTerrainCells;
  // Window centre. Unset: the centre of the DEM raster. With
  // center_is_lonlat, (longitude, latitude) in degrees (WGS 84); otherwise
  // (x, y) in the projected CRS of the output grid (the raster's own CRS when
  // projected, the local UTM zone when geographic).
  std::optional<std::array<double, 2>> center;
  bool center_is_lonlat = true;
  // Elevation band, 1-based.
  int band = 1;
};

// Where a DEM has data, as an axis-aligned box in the CRS of the grids
// Terrain::FromFile cuts from it with a centre given in that CRS
// (center_is_lonlat false): the raster's own CRS when projected, the UTM
// zone of the raster's centre when geographic. The box lies inside the
// raster's footprint (the inner box of its reprojected edges), so a window
// inside it holds data everywhere. metres_per_unit converts CRS units to
// metres (1 for UTM).
struct RasterBounds {
  double min_x = 0.0, min_y = 0.0, max_x = 0.0, max_y = 0.0;
  double metres_per_unit = 1.0;
};

class Terrain {
 public:
  // Seeded fractal (multi-octave value noise) relief spanning [0, relief_m]
  // metres, with forest patches covering forest_fraction of the cells.
  // size_m: side of the square area (metres, > 0); cells: cells per side
  // (>= 2); relief_m >= 0; forest_fraction in [0, 1].
  static Terrain Synthetic(double size_m = kDefaultTerrainSizeM, int cells = kDefaultTerrainCells,
                           std::uint64_t seed = 0, double relief_m = kDefaultReliefM,
                           double forest_fraction = kDefaultForestFraction);

  // elevation: cells * cells values, row-major, metres (finite). forest:
  // empty (no forest) or cells * cells values, non-zero meaning forest.
  static Terrain FromArray(std::vector<float> elevation, int rows, int cols, double cell_size_m,
                           std::vector<std::uint8_t> forest = {});

  // Loads dem_path through GDAL and resamples it (bilinear) onto an
  // options.cells x options.cells grid covering options.size_m around the
  // centre. Nodata cells are filled from valid neighbours. Throws
  // uavrelay::Error for unreadable files, rasters without a CRS, and windows
  // outside the raster or without valid data; std::invalid_argument for bad
  // options.
  static Terrain FromFile(const std::string& dem_path, const TerrainFileOptions& options = {});

  // The data box of dem_path (RasterBounds) through the raster backend;
  // throws uavrelay::Error for unreadable files or a backend without it.
  static RasterBounds FileBounds(const std::string& dem_path);

  int rows() const { return cells_; }
  int cols() const { return cells_; }
  int cells() const { return cells_; }
  double cell_size_m() const { return cell_size_m_; }
  double size_m() const { return cell_size_m_ * cells_; }
  const std::vector<float>& elevation() const { return elevation_; }
  const std::vector<std::uint8_t>& forest() const { return forest_; }
  const GeoReference& georeference() const { return georef_; }
  void set_georeference(GeoReference georef) { georef_ = std::move(georef); }

  // Elevation of cell (row, col); throws std::out_of_range.
  float ElevationAt(int row, int col) const;
  // Whether cell (row, col) is forest; throws std::out_of_range.
  bool ForestAt(int row, int col) const;

  // Bilinear ground elevation at (x, y) metres in the grid frame, between the
  // four nearest cell centres; clamped to the edge cells outside the centres.
  // Callers validate coordinates (ContainsPoint); this is the hot path.
  double GroundAt(double x, double y) const {
    double u = x * inv_cell_ - 0.5;
    double v = y * inv_cell_ - 0.5;
    const double max_index = static_cast<double>(cells_ - 1);
    u = u < 0.0 ? 0.0 : (u > max_index ? max_index : u);
    v = v < 0.0 ? 0.0 : (v > max_index ? max_index : v);
    int j = static_cast<int>(u);
    int i = static_cast<int>(v);
    if (j > cells_ - 2) j = cells_ - 2;
    if (i > cells_ - 2) i = cells_ - 2;
    const double fu = u - j;
    const double fv = v - i;
    const float* row0 = elevation_.data() + static_cast<std::size_t>(i) * cells_ + j;
    const float* row1 = row0 + cells_;
    const double top = row0[0] + fu * (row0[1] - row0[0]);
    const double bottom = row1[0] + fu * (row1[1] - row1[0]);
    return top + fv * (bottom - top);
  }

  // Whether the cell containing (x, y) is forest (nearest cell).
  bool ForestAtPoint(double x, double y) const;

  // Whether (x, y) lies inside the area [0, size_m] x [0, size_m].
  bool ContainsPoint(double x, double y) const;

  // Throws std::invalid_argument naming `name` unless (x, y) is finite and
  // inside the area.
  void RequireInside(const std::string& name, double x, double y) const;

 private:
  Terrain(std::vector<float> elevation, std::vector<std::uint8_t> forest, int cells,
          double cell_size_m);

  std::vector<float> elevation_;
  std::vector<std::uint8_t> forest_;  // cells * cells, 0 or 1
  int cells_ = 0;
  double cell_size_m_ = 0.0;
  double inv_cell_ = 0.0;
  GeoReference georef_;
};

}  // namespace uavrelay
