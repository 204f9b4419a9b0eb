// The GDAL plug-in's terrain reader (gdal_backend.hpp): a DEM (and optional
// forest map) read through GDAL, for Terrain::FromFile.
//
// The output grid is a square window of options.size_m metres around the
// centre, options.cells cells per side, north up, in the DEM's own CRS when it
// is projected and in the local WGS 84 / UTM zone of the window centre when it
// is geographic. Elevation is warped with bilinear resampling (GDALWarp into
// a MEM dataset); nodata cells left after warping are filled from their valid
// 8-neighbours, pass by pass. The forest map is warped onto exactly the same
// grid with "mode" or "nearest" resampling. Axis order is always
// (x, y) = (easting, northing) or (longitude, latitude).
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "terrain/gdal_backend.hpp"
#include "terrain/gdal_support.hpp"
#include "uavrelay/error.hpp"
#include "uavrelay/terrain/terrain.hpp"

namespace uavrelay {
namespace {

using gdal_support::ExportWkt;
using gdal_support::Extent;
using gdal_support::FormatExtent;
using gdal_support::Grid;
using gdal_support::LastMessage;
using gdal_support::OpenRaster;
using gdal_support::Quote;
using gdal_support::RasterCrs;
using gdal_support::RasterExtent;
using gdal_support::SelectBand;
using gdal_support::TransformPoint;
using gdal_support::WarpToGrid;

// Nodata of an Int32 warp output; never a forest class in practice.
constexpr double kInt32Nodata = std::numeric_limits<std::int32_t>::min();

OGRSpatialReference Wgs84() {
  OGRSpatialReference wgs84;
  wgs84.importFromEPSG(4326);
  wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  return wgs84;
}

// WGS 84 / UTM zone of (lon, lat) degrees: EPSG 32600 + zone (north) or
// 32700 + zone (south); the regular 6-degree zones.
OGRSpatialReference UtmFor(double lon, double lat) {
  double wrapped = std::fmod(lon + 180.0, 360.0);
  if (wrapped < 0.0) wrapped += 360.0;
  const int zone = std::min(60, static_cast<int>(wrapped / 6.0) + 1);
  OGRSpatialReference utm;
  if (utm.importFromEPSG((lat >= 0.0 ? 32600 : 32700) + zone) != OGRERR_NONE) {
    throw Error("crs: cannot create UTM zone " + std::to_string(zone) + ": " + LastMessage());
  }
  utm.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  return utm;
}

// Fills NaN cells of an n x n grid: each pass, every NaN cell with at least
// one valid 8-neighbour takes their mean, until none remain. Returns false
// when the grid has no valid cell. Linear time (a frontier of new cells).
bool FillNodata(std::vector<float>& z, int n) {
  const auto is_nan = [&](std::size_t k) { return std::isnan(z[k]); };
  if (std::all_of(z.begin(), z.end(), [](float v) { return std::isnan(v); })) {
    return false;
  }
  std::vector<std::uint8_t> queued(z.size(), 0);
  std::vector<std::size_t> frontier, next;
  const auto for_neighbours = [n](std::size_t k, auto&& visit) {
    const int i = static_cast<int>(k / n), j = static_cast<int>(k % n);
    for (int di = -1; di <= 1; ++di) {
      for (int dj = -1; dj <= 1; ++dj) {
        const int r = i + di, c = j + dj;
        if ((di || dj) && r >= 0 && r < n && c >= 0 && c < n) {
          visit(static_cast<std::size_t>(r) * n + c);
        }
      }
    }
  };
  for (std::size_t k = 0; k < z.size(); ++k) {
    if (!is_nan(k)) continue;
    bool has_valid = false;
    for_neighbours(k, [&](std::size_t m) { has_valid |= !is_nan(m); });
    if (has_valid) {
      queued[k] = 1;
      frontier.push_back(k);
    }
  }
  std::vector<float> filled;
  while (!frontier.empty()) {
    filled.clear();
    for (std::size_t k : frontier) {
      double sum = 0.0;
      int count = 0;
      for_neighbours(k, [&](std::size_t m) {
        if (!is_nan(m)) {
          sum += z[m];
          ++count;
        }
      });
      filled.push_back(static_cast<float>(sum / count));
    }
    for (std::size_t idx = 0; idx < frontier.size(); ++idx) {
      z[frontier[idx]] = filled[idx];
    }
    next.clear();
    for (std::size_t k : frontier) {
      for_neighbours(k, [&](std::size_t m) {
        if (is_nan(m) && !queued[m]) {
          queued[m] = 1;
          next.push_back(m);
        }
      });
    }
    frontier.swap(next);
  }
  return true;
}

bool IsFloatType(GDALDataType type) {
  return GDALDataTypeIsFloating(type) || GDALDataTypeIsComplex(type);
}

// The output grid around the window centre, and the centre (cx, cy) in its
// CRS: the DEM's own CRS when projected, else the UTM zone of the centre.
struct Window {
  Grid grid;
  double cx = 0.0, cy = 0.0;
};

Window TargetWindow(GDALDataset& dem, const OGRSpatialReference& source_crs,
                    const std::string& dem_path, const TerrainFileOptions& options) {
  const OGRSpatialReference wgs84 = Wgs84();
  // Centre of the raster in its own CRS; the target CRS; the window centre.
  const Extent source_extent = RasterExtent(dem, ExportWkt(source_crs), "dem_path", dem_path);
  const double raster_cx = 0.5 * (source_extent.min_x + source_extent.max_x);
  const double raster_cy = 0.5 * (source_extent.min_y + source_extent.max_y);
  OGRSpatialReference target;
  if (source_crs.IsGeographic()) {
    double lon = raster_cx, lat = raster_cy;
    if (options.center && options.center_is_lonlat) {
      lon = (*options.center)[0];
      lat = (*options.center)[1];
    } else {
      TransformPoint(source_crs, wgs84, lon, lat, "dem_path centre");
    }
    target = UtmFor(lon, lat);
  } else if (source_crs.IsProjected() || source_crs.IsLocal()) {
    target = source_crs;
    target.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  } else {
    throw Error("dem_path: " + Quote(dem_path) +
                " has a coordinate reference system that is neither projected"
                " nor geographic");
  }
  Window w;
  w.cx = raster_cx;
  w.cy = raster_cy;
  if (!options.center) {
    TransformPoint(source_crs, target, w.cx, w.cy, "dem_path centre");
  } else {
    w.cx = (*options.center)[0];
    w.cy = (*options.center)[1];
    if (options.center_is_lonlat) TransformPoint(wgs84, target, w.cx, w.cy, "center");
  }
  // The window, in CRS units (metres for UTM and most projected CRSs).
  double metres_per_unit = target.GetLinearUnits();
  if (!(metres_per_unit > 0.0)) metres_per_unit = 1.0;
  const double half = 0.5 * options.size_m / metres_per_unit;
  w.grid.wkt = ExportWkt(target);
  w.grid.window = {w.cx - half, w.cy - half, w.cx + half, w.cy + half};
  w.grid.cells = options.cells;
  return w;
}

// Throws Error naming `field` when the window misses the raster.
void RequireOverlap(GDALDataset& ds, const Window& w, double size_m, const std::string& field,
                    const std::string& path) {
  const Extent e = RasterExtent(ds, w.grid.wkt, field, path);
  const Extent& g = w.grid.window;
  if (g.min_x >= e.max_x || g.max_x <= e.min_x || g.min_y >= e.max_y || g.max_y <= e.min_y) {
    throw Error(field + ": window " + FormatExtent(g) + " (center (" + FormatValue(w.cx) + ", " +
                FormatValue(w.cy) + "), size_m " + FormatValue(size_m) +
                ") lies outside the raster " + Quote(path) + " (extent " + FormatExtent(e) +
                " in the target CRS)");
  }
}

// Elevation: bilinear, float32, NaN nodata, filled from neighbours.
std::vector<float> ReadElevation(GDALDataset& dem, const Window& w, const std::string& dem_path,
                                 const TerrainFileOptions& options) {
  RequireOverlap(dem, w, options.size_m, "dem_path", dem_path);
  GDALDatasetUniquePtr dem_band = SelectBand(dem, options.band, "dem_path", dem_path);
  const std::vector<double> warped =
      WarpToGrid(dem_band ? *dem_band : dem, w.grid, "bilinear", "Float32",
                 std::numeric_limits<double>::quiet_NaN(), "dem_path", dem_path);
  std::vector<float> elevation(warped.size());
  for (std::size_t k = 0; k < warped.size(); ++k) {
    elevation[k] = std::isfinite(warped[k]) ? static_cast<float>(warped[k])
                                            : std::numeric_limits<float>::quiet_NaN();
  }
  if (!FillNodata(elevation, w.grid.cells)) {
    throw Error("dem_path: no valid elevation data in the window " + FormatExtent(w.grid.window) +
                " of " + Quote(dem_path));
  }
  return elevation;
}

// Forest: same grid, majority or nearest class; nodata is not forest.
std::vector<std::uint8_t> ReadForest(const Window& w, const TerrainFileOptions& options) {
  const std::string& path = options.forest_path;
  GDALDatasetUniquePtr map = OpenRaster("forest_path", path);
  RasterCrs(*map, "forest_path", path);
  RequireOverlap(*map, w, options.size_m, "forest_path", path);
  GDALDatasetUniquePtr map_band = SelectBand(*map, 1, "forest_path", path);
  GDALDataset& source = map_band ? *map_band : *map;
  const bool is_float = IsFloatType(source.GetRasterBand(1)->GetRasterDataType());
  const double nodata = is_float ? std::numeric_limits<double>::quiet_NaN() : kInt32Nodata;
  const std::vector<double> classes =
      WarpToGrid(source, w.grid, options.forest_resampling == "mode" ? "mode" : "near",
                 is_float ? "Float32" : "Int32", nodata, "forest_path", path);
  std::vector<std::uint8_t> forest(classes.size(), 0);
  for (std::size_t k = 0; k < classes.size(); ++k) {
    const double v = classes[k];
    if (std::isnan(v) || (!is_float && v == kInt32Nodata)) continue;
    if (options.forest_classes.empty()) {
      forest[k] = v != 0.0;
    } else {
      forest[k] = std::any_of(options.forest_classes.begin(), options.forest_classes.end(),
                              [v](int c) { return v == static_cast<double>(c); });
    }
  }
  return forest;
}

}  // namespace

Terrain GdalReadTerrain(const std::string& dem_path, const TerrainFileOptions& options) {
  gdal_support::EnsureRegistered();
  gdal_support::QuietErrors quiet;

  GDALDatasetUniquePtr dem = OpenRaster("dem_path", dem_path);
  if (options.band > dem->GetRasterCount()) {
    throw std::invalid_argument("band: must be between 1 and " +
                                std::to_string(dem->GetRasterCount()) + " for " + Quote(dem_path) +
                                ", got " + std::to_string(options.band));
  }
  const OGRSpatialReference source_crs = RasterCrs(*dem, "dem_path", dem_path);
  const Window w = TargetWindow(*dem, source_crs, dem_path, options);
  std::vector<float> elevation = ReadElevation(*dem, w, dem_path, options);
  std::vector<std::uint8_t> forest;
  if (!options.forest_path.empty()) forest = ReadForest(w, options);

  Terrain terrain = Terrain::FromArray(std::move(elevation), w.grid.cells, w.grid.cells,
                                       options.size_m / w.grid.cells, std::move(forest));
  GeoReference georef;
  georef.known = true;
  georef.crs_wkt = w.grid.wkt;
  georef.origin_x = w.grid.window.min_x;
  georef.origin_y = w.grid.window.max_y;
  terrain.set_georeference(std::move(georef));
  return terrain;
}

}  // namespace uavrelay
