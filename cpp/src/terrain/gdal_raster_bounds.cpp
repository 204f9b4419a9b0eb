// The GDAL plug-in's Terrain::FileBounds (gdal_backend.hpp): the inner data
// box of a DEM in the CRS that Terrain::FromFile cuts its grids in when the
// centre is given in that CRS (gdal_terrain_reader.cpp): the raster's own
// CRS when projected, the WGS 84 / UTM zone of the raster's centre when
// geographic. The raster's four edges are sampled (21 points each) and
// reprojected; the box is bounded by the innermost sample of each edge, so
// it lies inside the footprint even when reprojection bends the edges.
#include <gdal_alg.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "terrain/gdal_backend.hpp"
#include "terrain/gdal_support.hpp"
#include "uavrelay/error.hpp"

namespace uavrelay {
namespace {

using gdal_support::ExportWkt;
using gdal_support::LastMessage;
using gdal_support::Quote;

constexpr int kEdgeSamples = 20;

// The grid CRS of a raster cut without a lon/lat centre.
OGRSpatialReference GridCrs(GDALDataset& dem, const OGRSpatialReference& source,
                            const std::string& path) {
  if (source.IsProjected() || source.IsLocal()) {
    OGRSpatialReference target = source;
    target.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    return target;
  }
  if (!source.IsGeographic()) {
    throw Error("dem_path: " + Quote(path) +
                " has a coordinate reference system that is neither projected nor geographic");
  }
  double gt[6];
  if (dem.GetGeoTransform(gt) != CE_None) {
    throw Error("dem_path: " + Quote(path) + " has no geotransform (its extent is unknown)");
  }
  OGRSpatialReference wgs84;
  wgs84.importFromEPSG(4326);
  wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  double lon = gt[0] + 0.5 * dem.GetRasterXSize() * gt[1] + 0.5 * dem.GetRasterYSize() * gt[2];
  double lat = gt[3] + 0.5 * dem.GetRasterXSize() * gt[4] + 0.5 * dem.GetRasterYSize() * gt[5];
  OGRSpatialReference source_gis = source;
  source_gis.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  gdal_support::TransformPoint(source_gis, wgs84, lon, lat, "dem_path centre");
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

}  // namespace

RasterBounds GdalReadBounds(const std::string& dem_path) {
  gdal_support::EnsureRegistered();
  gdal_support::QuietErrors quiet;
  GDALDatasetUniquePtr dem = gdal_support::OpenRaster("dem_path", dem_path);
  const OGRSpatialReference source = gdal_support::RasterCrs(*dem, "dem_path", dem_path);
  const OGRSpatialReference target = GridCrs(*dem, source, dem_path);
  const std::string wkt = ExportWkt(target);
  CPLStringList options;
  options.SetNameValue("DST_SRS", wkt.c_str());
  std::unique_ptr<void, void (*)(void*)> transformer(
      GDALCreateGenImgProjTransformer2(GDALDataset::ToHandle(dem.get()), nullptr, options.List()),
      GDALDestroyGenImgProjTransformer);
  if (!transformer) {
    throw Error("dem_path: cannot georeference " + Quote(dem_path) + ": " + LastMessage());
  }
  const double w = dem->GetRasterXSize(), h = dem->GetRasterYSize();
  // Edge k: 0 west (column 0), 1 east, 2 north (row 0), 3 south.
  double inner[4] = {
      -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
      std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (int edge = 0; edge < 4; ++edge) {
    std::vector<double> xs, ys, zs(kEdgeSamples + 1, 0.0);
    for (int s = 0; s <= kEdgeSamples; ++s) {
      const double t = static_cast<double>(s) / kEdgeSamples;
      xs.push_back(edge == 0 ? 0.0 : edge == 1 ? w : t * w);
      ys.push_back(edge == 2 ? 0.0 : edge == 3 ? h : t * h);
    }
    std::vector<int> ok(xs.size(), 0);
    GDALGenImgProjTransform(transformer.get(), FALSE, static_cast<int>(xs.size()), xs.data(),
                            ys.data(), zs.data(), ok.data());
    for (std::size_t k = 0; k < xs.size(); ++k) {
      if (!ok[k] || !std::isfinite(xs[k]) || !std::isfinite(ys[k])) {
        throw Error("dem_path: cannot transform the edges of " + Quote(dem_path) +
                    " to the grid's coordinate reference system: " + LastMessage());
      }
      if (edge == 0) inner[0] = std::max(inner[0], xs[k]);
      if (edge == 1) inner[1] = std::min(inner[1], xs[k]);
      if (edge == 2) inner[2] = std::min(inner[2], ys[k]);
      if (edge == 3) inner[3] = std::max(inner[3], ys[k]);
    }
  }
  RasterBounds b;
  // A south-up raster swaps north and south; the box is the same.
  b.min_x = std::min(inner[0], inner[1]);
  b.max_x = std::max(inner[0], inner[1]);
  b.min_y = std::min(inner[2], inner[3]);
  b.max_y = std::max(inner[2], inner[3]);
  const double unit = target.GetLinearUnits();
  b.metres_per_unit = unit > 0.0 ? unit : 1.0;
  return b;
}

}  // namespace uavrelay
