// Implementation of the internal GDAL helpers (gdal_support.hpp).
#include "terrain/gdal_support.hpp"

#include <gdal_alg.h>
#include <gdal_utils.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "uavrelay/error.hpp"

namespace uavrelay {
namespace gdal_support {
namespace {

// Formats a coordinate for a GDAL command-line option, losslessly.
std::string Number(double value) {
  if (std::isnan(value)) return "nan";
  return CPLSPrintf("%.17g", value);
}

}  // namespace

std::string Quote(const std::string& path) { return "'" + path + "'"; }

std::string FormatExtent(const Extent& e) {
  return "[" + FormatValue(e.min_x) + ", " + FormatValue(e.max_x) + "] x [" + FormatValue(e.min_y) +
         ", " + FormatValue(e.max_y) + "]";
}

GDALDatasetUniquePtr OpenRaster(const std::string& field, const std::string& path) {
  CPLErrorReset();
  GDALDatasetUniquePtr ds(
      GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY | GDAL_OF_VERBOSE_ERROR));
  if (!ds) {
    throw Error(field + ": cannot open " + Quote(path) + " as a raster: " + LastMessage());
  }
  if (ds->GetRasterCount() < 1) {
    throw Error(field + ": " + Quote(path) + " has no raster bands");
  }
  return ds;
}

OGRSpatialReference RasterCrs(GDALDataset& ds, const std::string& field, const std::string& path) {
  const OGRSpatialReference* srs = ds.GetSpatialRef();
  if (srs == nullptr || srs->IsEmpty()) srs = ds.GetGCPSpatialRef();
  if (srs == nullptr || srs->IsEmpty()) {
    // A damaged header may have dropped the GeoTIFF keys: say so.
    const std::string detail =
        CPLGetLastErrorType() == CE_None ? "" : " (GDAL: " + LastMessage() + ")";
    throw Error(field + ": " + Quote(path) + " has no coordinate reference system" + detail);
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
    throw Error("crs: cannot export the coordinate reference system as WKT: " + LastMessage());
  }
  std::string result(wkt);
  CPLFree(wkt);
  return result;
}

Extent RasterExtent(GDALDataset& ds, const std::string& target_wkt, const std::string& field,
                    const std::string& path) {
  CPLStringList transformer_options;
  transformer_options.SetNameValue("DST_SRS", target_wkt.c_str());
  CPLErrorReset();
  std::unique_ptr<void, void (*)(void*)> transformer(
      GDALCreateGenImgProjTransformer2(GDALDataset::ToHandle(&ds), nullptr,
                                       transformer_options.List()),
      GDALDestroyGenImgProjTransformer);
  if (!transformer) {
    throw Error(field + ": cannot georeference " + Quote(path) + ": " + LastMessage());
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
  GDALGenImgProjTransform(transformer.get(), FALSE, static_cast<int>(xs.size()), xs.data(),
                          ys.data(), zs.data(), ok.data());
  Extent e{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
           -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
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
                " to the target coordinate reference system: " + LastMessage());
  }
  return e;
}

void TransformPoint(const OGRSpatialReference& from, const OGRSpatialReference& to, double& x,
                    double& y, const std::string& what) {
  std::unique_ptr<OGRCoordinateTransformation> ct(OGRCreateCoordinateTransformation(&from, &to));
  if (!ct || !ct->Transform(1, &x, &y)) {
    throw Error(what + ": cannot transform (" + FormatValue(x) + ", " + FormatValue(y) +
                ") between coordinate reference systems: " + LastMessage());
  }
}

GDALDatasetUniquePtr SelectBand(GDALDataset& ds, int band, const std::string& field,
                                const std::string& path) {
  if (ds.GetRasterCount() == 1) return nullptr;
  const std::string band_text = std::to_string(band);
  const char* argv[] = {"-of", "VRT", "-b", band_text.c_str(), nullptr};
  std::unique_ptr<GDALTranslateOptions, void (*)(GDALTranslateOptions*)> options(
      GDALTranslateOptionsNew(const_cast<char**>(argv), nullptr), GDALTranslateOptionsFree);
  if (!options) {
    throw Error(field + ": invalid band selection options for " + Quote(path) + ": " +
                LastMessage());
  }
  CPLErrorReset();
  GDALDatasetUniquePtr view(GDALDataset::FromHandle(
      GDALTranslate("", GDALDataset::ToHandle(&ds), options.get(), nullptr)));
  if (!view) {
    throw Error(field + ": cannot select band " + band_text + " of " + Quote(path) + ": " +
                LastMessage());
  }
  return view;
}

std::vector<double> WarpToGrid(GDALDataset& src, const Grid& grid, const char* resampling,
                               const char* type, double dst_nodata, const std::string& field,
                               const std::string& path) {
  const std::string cells = std::to_string(grid.cells);
  CPLStringList args;
  for (const char* arg : {"-of", "MEM", "-r", resampling, "-ot", type}) {
    args.AddString(arg);
  }
  args.AddString("-t_srs");
  args.AddString(grid.wkt.c_str());
  args.AddString("-te");
  for (double v : {grid.window.min_x, grid.window.min_y, grid.window.max_x, grid.window.max_y}) {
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
    throw Error(field + ": invalid warp options for " + Quote(path) + ": " + LastMessage());
  }
  CPLErrorReset();
  GDALDatasetH src_handle = GDALDataset::ToHandle(&src);
  int usage_error = FALSE;
  GDALDatasetUniquePtr out(
      GDALDataset::FromHandle(GDALWarp("", nullptr, 1, &src_handle, options.get(), &usage_error)));
  if (!out || CPLGetLastErrorType() == CE_Failure) {
    throw Error(field + ": cannot read " + Quote(path) + ": " + LastMessage());
  }
  std::vector<double> values(static_cast<std::size_t>(grid.cells) * grid.cells);
  if (out->GetRasterBand(1)->RasterIO(GF_Read, 0, 0, grid.cells, grid.cells, values.data(),
                                      grid.cells, grid.cells, GDT_Float64, 0, 0) != CE_None) {
    throw Error(field + ": cannot read the warped window of " + Quote(path) + ": " + LastMessage());
  }
  return values;
}

}  // namespace gdal_support
}  // namespace uavrelay
