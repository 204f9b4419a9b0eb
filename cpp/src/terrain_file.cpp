// Terrain::FromFile: a DEM (and optional forest map) read through GDAL.
//
// The output grid is a square window of options.size_m metres around the
// centre, options.cells cells per side, north up, in the DEM's own CRS when it
// is projected and in the local WGS 84 / UTM zone of the window centre when it
// is geographic. Elevation is warped with bilinear resampling (GDALWarp into
// a MEM dataset); nodata cells left after warping are filled from their valid
// 8-neighbours, pass by pass. The forest map is warped onto exactly the same
// grid with "mode" or "nearest" resampling. Axis order is always
// (x, y) = (easting, northing) or (longitude, latitude).
#include <gdal_alg.h>
#include <gdal_priv.h>
#include <gdal_utils.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "gdal_support.hpp"
#include "uavrelay/error.hpp"
#include "uavrelay/terrain.hpp"

namespace uavrelay {
namespace {

using gdal_support::LastMessage;

// Nodata of an Int32 warp output; never a forest class in practice.
constexpr double kInt32Nodata = std::numeric_limits<std::int32_t>::min();

struct Extent {
  double min_x = 0.0, min_y = 0.0, max_x = 0.0, max_y = 0.0;
};

std::string Quote(const std::string& path) { return "'" + path + "'"; }

std::string Number(double value) {
  if (std::isnan(value)) return "nan";
  return CPLSPrintf("%.17g", value);
}

std::string FormatExtent(const Extent& e) {
  return "[" + FormatValue(e.min_x) + ", " + FormatValue(e.max_x) + "] x [" +
         FormatValue(e.min_y) + ", " + FormatValue(e.max_y) + "]";
}

void ValidateOptions(const std::string& dem_path, const TerrainFileOptions& o) {
  if (dem_path.empty()) {
    throw std::invalid_argument("dem_path: must not be empty");
  }
  if (o.cells < 2) {
    throw std::invalid_argument("cells: must be >= 2, got " +
                                std::to_string(o.cells));
  }
  RequirePositive("size_m", o.size_m);
  if (o.forest_resampling != "mode" && o.forest_resampling != "nearest") {
    throw std::invalid_argument(
        "forest_resampling: must be \"mode\" or \"nearest\", got \"" +
        o.forest_resampling + "\"");
  }
  if (o.band < 1) {
    throw std::invalid_argument("band: must be >= 1, got " +
                                std::to_string(o.band));
  }
  if (o.center) {
    RequireFinite("center[0]", (*o.center)[0]);
    RequireFinite("center[1]", (*o.center)[1]);
    if (o.center_is_lonlat) {
      const double lon = (*o.center)[0], lat = (*o.center)[1];
      if (lon < -180.0 || lon > 180.0) {
        throw std::invalid_argument(
            "center[0]: longitude must be in [-180, 180] degrees, got " +
            FormatValue(lon));
      }
      if (lat < -90.0 || lat > 90.0) {
        throw std::invalid_argument(
            "center[1]: latitude must be in [-90, 90] degrees, got " +
            FormatValue(lat));
      }
    }
  }
}

GDALDatasetUniquePtr OpenRaster(const std::string& field,
                                const std::string& path) {
  CPLErrorReset();
  GDALDatasetUniquePtr ds(GDALDataset::Open(
      path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY | GDAL_OF_VERBOSE_ERROR));
  if (!ds) {
    throw Error(field + ": cannot open " + Quote(path) +
                " as a raster: " + LastMessage());
  }
  if (ds->GetRasterCount() < 1) {
    throw Error(field + ": " + Quote(path) + " has no raster bands");
  }
  return ds;
}

// The raster's CRS (or its GCPs' CRS), in traditional GIS axis order.
OGRSpatialReference RasterCrs(GDALDataset& ds, const std::string& field,
                              const std::string& path) {
  const OGRSpatialReference* srs = ds.GetSpatialRef();
  if (srs == nullptr || srs->IsEmpty()) srs = ds.GetGCPSpatialRef();
  if (srs == nullptr || srs->IsEmpty()) {
    throw Error(field + ": " + Quote(path) +
                " has no coordinate reference system");
  }
  OGRSpatialReference crs(*srs);
  crs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  return crs;
}

std::string ExportWkt(const OGRSpatialReference& crs) {
  const char* const options[] = {"FORMAT=WKT2_2018", "MULTILINE=NO", nullptr};
  char* wkt = nullptr;
  if (crs.exportToWkt(&wkt, options) != OGRERR_NONE || wkt == nullptr) {
    CPLFree(wkt);
    throw Error("crs: cannot export the coordinate reference system as WKT: " +
                LastMessage());
  }
  std::string result(wkt);
  CPLFree(wkt);
  return result;
}

// Bounds, in the CRS `target_wkt`, of a 21 x 21 lattice of pixel positions
// spanning the raster (geotransform or GCPs, reprojected by GDAL).
Extent RasterExtent(GDALDataset& ds, const std::string& target_wkt,
                    const std::string& field, const std::string& path) {
  CPLStringList transformer_options;
  transformer_options.SetNameValue("DST_SRS", target_wkt.c_str());
  CPLErrorReset();
  std::unique_ptr<void, void (*)(void*)> transformer(
      GDALCreateGenImgProjTransformer2(GDALDataset::ToHandle(&ds), nullptr,
                                       transformer_options.List()),
      GDALDestroyGenImgProjTransformer);
  if (!transformer) {
    throw Error(field + ": cannot georeference " + Quote(path) + ": " +
                LastMessage());
  }
  constexpr int kSteps = 20;
  std::vector<double> xs, ys, zs;
  for (int i = 0; i <= kSteps; ++i) {
    for (int j = 0; j <= kSteps; ++j) {
      xs.push_back(ds.GetRasterXSize() * static_cast<double>(j) / kSteps);
      ys.push_back(ds.GetRasterYSize() * static_cast<double>(i) / kSteps);
      zs.push_back(0.0);
    }
  }
  std::vector<int> ok(xs.size(), 0);
  GDALGenImgProjTransform(transformer.get(), FALSE, static_cast<int>(xs.size()),
                          xs.data(), ys.data(), zs.data(), ok.data());
  Extent e{std::numeric_limits<double>::infinity(),
           std::numeric_limits<double>::infinity(),
           -std::numeric_limits<double>::infinity(),
           -std::numeric_limits<double>::infinity()};
  bool any = false;
  for (std::size_t k = 0; k < xs.size(); ++k) {
    if (!ok[k] || !std::isfinite(xs[k]) || !std::isfinite(ys[k])) continue;
    any = true;
    e.min_x = std::min(e.min_x, xs[k]);
    e.max_x = std::max(e.max_x, xs[k]);
    e.min_y = std::min(e.min_y, ys[k]);
    e.max_y = std::max(e.max_y, ys[k]);
  }
  if (!any) {
    throw Error(field + ": cannot transform the extent of " + Quote(path) +
                " to the target coordinate reference system: " +
                LastMessage());
  }
  return e;
}

// Transforms (x, y) in place from `from` to `to`.
void TransformPoint(const OGRSpatialReference& from,
                    const OGRSpatialReference& to, double& x, double& y,
                    const std::string& what) {
  std::unique_ptr<OGRCoordinateTransformation> ct(
      OGRCreateCoordinateTransformation(&from, &to));
  if (!ct || !ct->Transform(1, &x, &y)) {
    throw Error(what + ": cannot transform (" + FormatValue(x) + ", " +
                FormatValue(y) + ") between coordinate reference systems: " +
                LastMessage());
  }
}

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
    throw Error("crs: cannot create UTM zone " + std::to_string(zone) + ": " +
                LastMessage());
  }
  utm.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  return utm;
}

// A one-band VRT view of `band` when the dataset has other bands too.
GDALDatasetUniquePtr SelectBand(GDALDataset& ds, int band,
                                const std::string& field,
                                const std::string& path) {
  if (ds.GetRasterCount() == 1) return nullptr;
  const std::string band_text = std::to_string(band);
  const char* argv[] = {"-of", "VRT", "-b", band_text.c_str(), nullptr};
  std::unique_ptr<GDALTranslateOptions, void (*)(GDALTranslateOptions*)>
      options(GDALTranslateOptionsNew(const_cast<char**>(argv), nullptr),
              GDALTranslateOptionsFree);
  CPLErrorReset();
  GDALDatasetUniquePtr view(GDALDataset::FromHandle(GDALTranslate(
      "", GDALDataset::ToHandle(&ds), options.get(), nullptr)));
  if (!view) {
    throw Error(field + ": cannot select band " + band_text + " of " +
                Quote(path) + ": " + LastMessage());
  }
  return view;
}

// The output grid: CRS, window bounds in CRS units, cells per side.
struct Grid {
  std::string wkt;
  Extent window;
  int cells = 0;
};

// Warps band 1 of `src` onto `grid`; returns cells * cells values, row 0
// north, nodata as `dst_nodata`.
std::vector<double> WarpToGrid(GDALDataset& src, const Grid& grid,
                               const char* resampling, const char* type,
                               double dst_nodata, const std::string& field,
                               const std::string& path) {
  const std::string cells = std::to_string(grid.cells);
  CPLStringList args;
  for (const char* arg : {"-of", "MEM", "-r", resampling, "-ot", type}) {
    args.AddString(arg);
  }
  args.AddString("-t_srs");
  args.AddString(grid.wkt.c_str());
  args.AddString("-te");
  for (double v : {grid.window.min_x, grid.window.min_y, grid.window.max_x,
                   grid.window.max_y}) {
    args.AddString(Number(v).c_str());
  }
  for (const char* arg : {"-ts", cells.c_str(), cells.c_str(), "-dstnodata"}) {
    args.AddString(arg);
  }
  args.AddString(Number(dst_nodata).c_str());
  int has_nodata = FALSE;
  const double src_nodata = src.GetRasterBand(1)->GetNoDataValue(&has_nodata);
  if (has_nodata) {
    args.AddString("-srcnodata");
    args.AddString(Number(src_nodata).c_str());
  }
  std::unique_ptr<GDALWarpAppOptions, void (*)(GDALWarpAppOptions*)> options(
      GDALWarpAppOptionsNew(args.List(), nullptr), GDALWarpAppOptionsFree);
  if (!options) {
    throw Error(field + ": invalid warp options for " + Quote(path) + ": " +
                LastMessage());
  }
  CPLErrorReset();
  GDALDatasetH src_handle = GDALDataset::ToHandle(&src);
  int usage_error = FALSE;
  GDALDatasetUniquePtr out(GDALDataset::FromHandle(
      GDALWarp("", nullptr, 1, &src_handle, options.get(), &usage_error)));
  if (!out || CPLGetLastErrorType() == CE_Failure) {
    throw Error(field + ": cannot read " + Quote(path) + ": " + LastMessage());
  }
  std::vector<double> values(static_cast<std::size_t>(grid.cells) * grid.cells);
  if (out->GetRasterBand(1)->RasterIO(GF_Read, 0, 0, grid.cells, grid.cells,
                                      values.data(), grid.cells, grid.cells,
                                      GDT_Float64, 0, 0) != CE_None) {
    throw Error(field + ": cannot read the warped window of " + Quote(path) +
                ": " + LastMessage());
  }
  return values;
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

}  // namespace

Terrain Terrain::FromFile(const std::string& dem_path,
                          const TerrainFileOptions& options) {
  ValidateOptions(dem_path, options);
  gdal_support::EnsureRegistered();
  gdal_support::QuietErrors quiet;

  GDALDatasetUniquePtr dem = OpenRaster("dem_path", dem_path);
  if (options.band > dem->GetRasterCount()) {
    throw std::invalid_argument(
        "band: must be between 1 and " +
        std::to_string(dem->GetRasterCount()) + " for " + Quote(dem_path) +
        ", got " + std::to_string(options.band));
  }
  const OGRSpatialReference source_crs = RasterCrs(*dem, "dem_path", dem_path);
  const OGRSpatialReference wgs84 = Wgs84();

  // Centre of the raster in its own CRS; the target CRS; the window centre.
  const Extent source_extent =
      RasterExtent(*dem, ExportWkt(source_crs), "dem_path", dem_path);
  double raster_cx = 0.5 * (source_extent.min_x + source_extent.max_x);
  double raster_cy = 0.5 * (source_extent.min_y + source_extent.max_y);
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
  } else {
    throw Error("dem_path: " + Quote(dem_path) +
                " has a coordinate reference system that is neither projected"
                " nor geographic");
  }
  double cx = raster_cx, cy = raster_cy;
  if (!options.center) {
    TransformPoint(source_crs, target, cx, cy, "dem_path centre");
  } else {
    cx = (*options.center)[0];
    cy = (*options.center)[1];
    if (options.center_is_lonlat) {
      TransformPoint(wgs84, target, cx, cy, "center");
    }
  }

  // The window, in CRS units (metres for UTM and most projected CRSs).
  double metres_per_unit = target.GetLinearUnits();
  if (!(metres_per_unit > 0.0)) metres_per_unit = 1.0;
  const double half = 0.5 * options.size_m / metres_per_unit;
  Grid grid;
  grid.wkt = ExportWkt(target);
  grid.window = {cx - half, cy - half, cx + half, cy + half};
  grid.cells = options.cells;

  const auto require_overlap = [&](GDALDataset& ds, const std::string& field,
                                   const std::string& path) {
    const Extent e = RasterExtent(ds, grid.wkt, field, path);
    if (grid.window.min_x >= e.max_x || grid.window.max_x <= e.min_x ||
        grid.window.min_y >= e.max_y || grid.window.max_y <= e.min_y) {
      throw Error(field + ": window " + FormatExtent(grid.window) +
                  " (center (" + FormatValue(cx) + ", " + FormatValue(cy) +
                  "), size_m " + FormatValue(options.size_m) +
                  ") lies outside the raster " + Quote(path) + " (extent " +
                  FormatExtent(e) + " in the target CRS)");
    }
  };

  // Elevation: bilinear, float32, NaN nodata, filled from neighbours.
  require_overlap(*dem, "dem_path", dem_path);
  GDALDatasetUniquePtr dem_band = SelectBand(*dem, options.band, "dem_path",
                                             dem_path);
  const std::vector<double> warped = WarpToGrid(
      dem_band ? *dem_band : *dem, grid, "bilinear", "Float32",
      std::numeric_limits<double>::quiet_NaN(), "dem_path", dem_path);
  std::vector<float> elevation(warped.size());
  for (std::size_t k = 0; k < warped.size(); ++k) {
    elevation[k] = std::isfinite(warped[k])
                       ? static_cast<float>(warped[k])
                       : std::numeric_limits<float>::quiet_NaN();
  }
  if (!FillNodata(elevation, grid.cells)) {
    throw Error("dem_path: no valid elevation data in the window " +
                FormatExtent(grid.window) + " of " + Quote(dem_path));
  }

  // Forest: same grid, majority or nearest class; nodata is not forest.
  std::vector<std::uint8_t> forest;
  if (!options.forest_path.empty()) {
    const std::string& path = options.forest_path;
    GDALDatasetUniquePtr map = OpenRaster("forest_path", path);
    RasterCrs(*map, "forest_path", path);
    require_overlap(*map, "forest_path", path);
    GDALDatasetUniquePtr map_band = SelectBand(*map, 1, "forest_path", path);
    GDALDataset& source = map_band ? *map_band : *map;
    const bool is_float =
        IsFloatType(source.GetRasterBand(1)->GetRasterDataType());
    const double nodata =
        is_float ? std::numeric_limits<double>::quiet_NaN() : kInt32Nodata;
    const std::vector<double> classes = WarpToGrid(
        source, grid, options.forest_resampling == "mode" ? "mode" : "near",
        is_float ? "Float32" : "Int32", nodata, "forest_path", path);
    forest.resize(classes.size(), 0);
    for (std::size_t k = 0; k < classes.size(); ++k) {
      const double v = classes[k];
      if (std::isnan(v) || (!is_float && v == kInt32Nodata)) continue;
      if (options.forest_classes.empty()) {
        forest[k] = v != 0.0;
      } else {
        forest[k] = std::any_of(
            options.forest_classes.begin(), options.forest_classes.end(),
            [v](int c) { return v == static_cast<double>(c); });
      }
    }
  }

  Terrain terrain = FromArray(std::move(elevation), grid.cells, grid.cells,
                              options.size_m / grid.cells, std::move(forest));
  GeoReference georef;
  georef.known = true;
  georef.crs_wkt = grid.wkt;
  georef.origin_x = grid.window.min_x;
  georef.origin_y = grid.window.max_y;
  terrain.set_georeference(std::move(georef));
  return terrain;
}

}  // namespace uavrelay
