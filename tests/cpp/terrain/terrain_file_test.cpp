// Tests of Terrain::FromFile (cpp/src/terrain/terrain_file.cpp): rasters written
// with GDAL into a temporary directory, in projected and geographic CRSs,
// with nodata holes, an SRTM-like int16 tile, forest class maps, and broken
// inputs that must raise uavrelay::Error or std::invalid_argument.
#include "terrain/gdal_test_rasters.hpp"

namespace uavrelay {
namespace {

using namespace testing_gdal;  // NOLINT: test helpers

TEST_F(TerrainFileTest, ProjectedPlaneIsReproducedByBilinearResampling) {
  const std::string path = dir_.File("plane.tif");
  WriteRaster(path, ProjectedSpec(), kPlane);
  TerrainFileOptions options;
  options.size_m = 6000.0;
  options.cells = 60;
  const Terrain t = Terrain::FromFile(path, options);
  ASSERT_EQ(t.cells(), 60);
  EXPECT_DOUBLE_EQ(t.cell_size_m(), 100.0);
  EXPECT_DOUBLE_EQ(t.size_m(), 6000.0);
  const GeoReference& g = t.georeference();
  ASSERT_TRUE(g.known);
  EXPECT_TRUE(SameCrs(g.crs_wkt, 32629)) << g.crs_wkt;
  // Default centre: the raster's centre.
  EXPECT_NEAR(g.origin_x, kX0 + 6000.0 - 3000.0, 1e-6);
  EXPECT_NEAR(g.origin_y, kY0 + 6000.0 + 3000.0, 1e-6);
  for (int i = 0; i < t.rows(); ++i) {
    for (int j = 0; j < t.cols(); ++j) {
      const auto [x, y] = CellCentre(t, i, j);
      ASSERT_NEAR(t.ElevationAt(i, j), Plane(x, y), 0.02) << "row " << i << " col " << j;
    }
  }
  // Row 0 is north: the plane rises northwards.
  EXPECT_GT(t.ElevationAt(0, 30), t.ElevationAt(59, 30));
  for (std::uint8_t f : t.forest()) EXPECT_EQ(f, 0);
}

TEST_F(TerrainFileTest, ProjectedCentreInCrsUnitsAndInLonLat) {
  const std::string path = dir_.File("plane.tif");
  WriteRaster(path, ProjectedSpec(), kPlane);
  TerrainFileOptions options;
  options.size_m = 2000.0;
  options.cells = 20;
  options.center = std::array<double, 2>{kX0 + 3000.0, kY0 + 8000.0};
  options.center_is_lonlat = false;
  const Terrain t = Terrain::FromFile(path, options);
  EXPECT_NEAR(t.georeference().origin_x, kX0 + 2000.0, 1e-6);
  EXPECT_NEAR(t.georeference().origin_y, kY0 + 9000.0, 1e-6);
  const auto [x, y] = CellCentre(t, 5, 7);
  EXPECT_NEAR(t.ElevationAt(5, 7), Plane(x, y), 0.02);

  // The same centre given as (lon, lat).
  double lon = kX0 + 3000.0, lat = kY0 + 8000.0;
  const auto ct = Transformer(32629, 4326);
  ASSERT_TRUE(ct && ct->Transform(1, &lon, &lat));
  options.center = std::array<double, 2>{lon, lat};
  options.center_is_lonlat = true;
  const Terrain u = Terrain::FromFile(path, options);
  EXPECT_NEAR(u.georeference().origin_x, kX0 + 2000.0, 1e-3);
  EXPECT_NEAR(u.georeference().origin_y, kY0 + 9000.0, 1e-3);
}

TEST_F(TerrainFileTest, GeographicRasterIsWarpedToLocalUtm) {
  const std::string path = dir_.File("geo.tif");
  WriteRaster(path, GeographicSpec(),
              [](double lon, double lat, int, int) { return GeoPlane(lon, lat); });
  TerrainFileOptions options;
  options.size_m = 20000.0;
  options.cells = 64;
  const Terrain t = Terrain::FromFile(path, options);
  const GeoReference& g = t.georeference();
  ASSERT_TRUE(g.known);
  EXPECT_NE(g.crs_wkt.find("UTM"), std::string::npos) << g.crs_wkt;
  EXPECT_TRUE(SameCrs(g.crs_wkt, 32632)) << g.crs_wkt;  // lon 9.25 E, north
  // The window is centred on (9.25 E, 45.25 N).
  double cx = 9.25, cy = 45.25;
  const auto to_utm = Transformer(4326, 32632);
  ASSERT_TRUE(to_utm && to_utm->Transform(1, &cx, &cy));
  EXPECT_NEAR(g.origin_x + 10000.0, cx, 1e-3);
  EXPECT_NEAR(g.origin_y - 10000.0, cy, 1e-3);
  // Near the centre the elevation is that of the centre, ~750 m.
  const double centre = 0.25 * (t.ElevationAt(31, 31) + t.ElevationAt(31, 32) +
                                t.ElevationAt(32, 31) + t.ElevationAt(32, 32));
  EXPECT_NEAR(centre, GeoPlane(9.25, 45.25), 1.0);
  // Every cell matches the lon/lat plane at its centre.
  const auto to_lonlat = Transformer(32632, 4326);
  ASSERT_TRUE(to_lonlat);
  for (int i = 0; i < t.rows(); i += 7) {
    for (int j = 0; j < t.cols(); j += 7) {
      auto [x, y] = CellCentre(t, i, j);
      ASSERT_TRUE(to_lonlat->Transform(1, &x, &y));
      EXPECT_NEAR(t.ElevationAt(i, j), GeoPlane(x, y), 0.5) << "row " << i << " col " << j;
    }
  }
}

TEST_F(TerrainFileTest, GeographicRasterWithLonLatCentre) {
  const std::string path = dir_.File("geo.tif");
  WriteRaster(path, GeographicSpec(),
              [](double lon, double lat, int, int) { return GeoPlane(lon, lat); });
  TerrainFileOptions options;
  options.size_m = 10000.0;
  options.cells = 32;
  options.center = std::array<double, 2>{9.1, 45.4};
  const Terrain t = Terrain::FromFile(path, options);
  EXPECT_TRUE(SameCrs(t.georeference().crs_wkt, 32632));
  const double centre = 0.25 * (t.ElevationAt(15, 15) + t.ElevationAt(15, 16) +
                                t.ElevationAt(16, 15) + t.ElevationAt(16, 16));
  EXPECT_NEAR(centre, GeoPlane(9.1, 45.4), 1.0);
}

TEST_F(TerrainFileTest, SouthernHemisphereUsesSouthUtmZone) {
  const std::string path = dir_.File("south.tif");
  RasterSpec spec = GeographicSpec();
  spec.geotransform = {-70.5, 0.5 / 600, 0.0, -33.0, 0.0, -0.5 / 600};
  WriteRaster(path, spec, [](double, double, int, int) { return 500.0; });
  TerrainFileOptions options;
  options.size_m = 5000.0;
  options.cells = 16;
  const Terrain t = Terrain::FromFile(path, options);
  EXPECT_TRUE(SameCrs(t.georeference().crs_wkt, 32719))  // -70.25 E, south
      << t.georeference().crs_wkt;
  EXPECT_NEAR(t.ElevationAt(8, 8), 500.0, 1e-3);
}

TEST_F(TerrainFileTest, NodataHolesAreFilledFromNeighbours) {
  const std::string path = dir_.File("holes.tif");
  RasterSpec spec = ProjectedSpec();
  spec.nodata = -9999.0;
  WriteRaster(path, spec, [](double x, double y, int r, int c) {
    const bool hole = (r >= 150 && r < 250 && c >= 150 && c < 250) || (r % 37 == 0 && c % 41 == 0);
    return hole ? -9999.0 : Plane(x, y);
  });
  TerrainFileOptions options;
  options.size_m = 9000.0;
  options.cells = 90;
  const Terrain t = Terrain::FromFile(path, options);
  const double lo = Plane(kX0 + 1500.0, kY0 + 1500.0);
  const double hi = Plane(kX0 + 10500.0, kY0 + 10500.0);
  for (float z : t.elevation()) {
    ASSERT_TRUE(std::isfinite(z));
    ASSERT_GE(z, lo - 1.0);
    ASSERT_LE(z, hi + 1.0);
  }
  // Cells far from holes keep the plane.
  const auto [x, y] = CellCentre(t, 5, 5);
  EXPECT_NEAR(t.ElevationAt(5, 5), Plane(x, y), 0.05);
}

TEST_F(TerrainFileTest, NanNodataAndWindowOverlappingTheEdgeAreFilled) {
  const std::string path = dir_.File("nan.tif");
  RasterSpec spec = ProjectedSpec();
  spec.nodata = std::nan("");
  WriteRaster(path, spec,
              [](double x, double y, int r, int) { return r < 100 ? std::nan("") : Plane(x, y); });
  TerrainFileOptions options;
  options.size_m = 8000.0;
  options.cells = 40;
  options.center = std::array<double, 2>{kX0 + 1000.0, kY0 + 6000.0};
  options.center_is_lonlat = false;  // half the window is west of the raster
  const Terrain t = Terrain::FromFile(path, options);
  for (float z : t.elevation()) ASSERT_TRUE(std::isfinite(z));
}

TEST_F(TerrainFileTest, WindowWithoutValidDataIsAnError) {
  const std::string path = dir_.File("void.tif");
  RasterSpec spec = ProjectedSpec();
  spec.nodata = -9999.0;
  WriteRaster(path, spec, [](double x, double y, int r, int c) {
    return (r < 200 && c < 200) ? -9999.0 : Plane(x, y);
  });
  TerrainFileOptions options;
  options.size_m = 2000.0;
  options.cells = 10;
  options.center = std::array<double, 2>{kX0 + 2000.0, kY0 + 10000.0};
  options.center_is_lonlat = false;
  const std::string message = MessageOf<Error>([&] { Terrain::FromFile(path, options); });
  EXPECT_NE(message.find("no valid elevation data"), std::string::npos) << message;
  EXPECT_NE(message.find(path), std::string::npos) << message;
}

TEST_F(TerrainFileTest, SrtmLikeInt16TileWithVoids) {
  const std::string path = dir_.File("N45E009.tif");
  RasterSpec spec;
  spec.cols = spec.rows = 601;  // 3 arc-second posts over 0.5 degrees
  spec.geotransform = {9.0 - 0.5 / 1200, 1.0 / 1200, 0.0, 45.5 + 0.5 / 1200, 0.0, -1.0 / 1200};
  spec.epsg = 4326;
  spec.type = GDT_Int16;
  spec.nodata = -32768.0;
  WriteRaster(path, spec, [](double lon, double lat, int r, int c) {
    if ((r > 280 && r < 320 && c > 290 && c < 330) || (r * 7 + c) % 97 == 0) {
      return -32768.0;  // voids: a lake and scattered posts
    }
    return std::round(200.0 + 150.0 * std::sin(lon * 20.0) * std::cos(lat * 15.0));
  });
  TerrainFileOptions options;
  options.size_m = 20000.0;
  options.cells = 100;
  const Terrain t = Terrain::FromFile(path, options);
  EXPECT_NE(t.georeference().crs_wkt.find("UTM"), std::string::npos);
  for (float z : t.elevation()) {
    ASSERT_TRUE(std::isfinite(z));
    ASSERT_GE(z, 49.0f);
    ASSERT_LE(z, 351.0f);
  }
}

TEST_F(TerrainFileTest, BandSelection) {
  const std::string path = dir_.File("bands.tif");
  RasterSpec spec = ProjectedSpec();
  spec.bands = 2;
  WriteRaster(path, spec, kPlane);
  TerrainFileOptions options;
  options.size_m = 3000.0;
  options.cells = 10;
  options.band = 2;
  const Terrain t = Terrain::FromFile(path, options);
  const auto [x, y] = CellCentre(t, 4, 4);
  EXPECT_NEAR(t.ElevationAt(4, 4), Plane(x, y) + 1000.0, 0.05);
  options.band = 3;
  const std::string message =
      MessageOf<std::invalid_argument>([&] { Terrain::FromFile(path, options); });
  EXPECT_NE(message.find("band"), std::string::npos) << message;
  EXPECT_NE(message.find("got 3"), std::string::npos) << message;
}

TEST_F(TerrainFileTest, GcpGeoreferencedRaster) {
  // No geotransform: four corner GCPs in EPSG:32629 (an exact affine fit).
  const std::string plain = dir_.File("plain.tif");
  RasterSpec spec = ProjectedSpec();
  spec.epsg = 0;
  WriteRaster(plain, spec, kPlane);
  const std::string path = dir_.File("gcps.tif");
  {
    GDALDatasetUniquePtr src(GDALDataset::Open(plain.c_str(), GDAL_OF_RASTER));
    ASSERT_TRUE(src);
    GDALDatasetUniquePtr ds(GetGDALDriverManager()->GetDriverByName("GTiff")->Create(
        path.c_str(), 400, 400, 1, GDT_Float32, nullptr));
    ASSERT_TRUE(ds);
    std::vector<float> values(400 * 400);
    ASSERT_EQ(src->GetRasterBand(1)->RasterIO(GF_Read, 0, 0, 400, 400, values.data(), 400, 400,
                                              GDT_Float32, 0, 0),
              CE_None);
    ASSERT_EQ(ds->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, 400, 400, values.data(), 400, 400,
                                             GDT_Float32, 0, 0),
              CE_None);
    std::vector<GDAL_GCP> gcps(4);
    GDALInitGCPs(4, gcps.data());
    const double corners[4][2] = {{0, 0}, {400, 0}, {0, 400}, {400, 400}};
    for (int k = 0; k < 4; ++k) {
      gcps[k].dfGCPPixel = corners[k][0];
      gcps[k].dfGCPLine = corners[k][1];
      gcps[k].dfGCPX = kX0 + 30.0 * corners[k][0];
      gcps[k].dfGCPY = kY0 + 12000.0 - 30.0 * corners[k][1];
    }
    const OGRSpatialReference srs = Srs(32629);
    ASSERT_EQ(ds->SetGCPs(4, gcps.data(), &srs), CE_None);
    GDALDeinitGCPs(4, gcps.data());
  }
  TerrainFileOptions options;
  options.size_m = 6000.0;
  options.cells = 30;
  const Terrain t = Terrain::FromFile(path, options);
  EXPECT_TRUE(SameCrs(t.georeference().crs_wkt, 32629));
  EXPECT_NEAR(t.georeference().origin_x, kX0 + 3000.0, 1e-3);
  for (int i = 0; i < t.rows(); i += 5) {
    for (int j = 0; j < t.cols(); j += 5) {
      const auto [x, y] = CellCentre(t, i, j);
      ASSERT_NEAR(t.ElevationAt(i, j), Plane(x, y), 0.05) << i << ", " << j;
    }
  }
}

TEST_F(TerrainFileTest, ProjectedCrsInFeetKeepsTheWindowInMetres) {
  // EPSG:2236, NAD83 / Florida East (ftUS): the window spans size_m metres,
  // i.e. size_m / 0.3048006 US survey feet.
  constexpr double kFoot = 1200.0 / 3937.0;
  const std::string path = dir_.File("feet.tif");
  RasterSpec spec;
  spec.cols = spec.rows = 300;
  spec.geotransform = {600000.0, 100.0, 0.0, 1030000.0, 0.0, -100.0};
  spec.epsg = 2236;
  WriteRaster(path, spec, [](double x, double, int, int) { return 0.001 * (x - 600000.0); });
  TerrainFileOptions options;
  options.size_m = 3000.0;
  options.cells = 30;
  const Terrain t = Terrain::FromFile(path, options);
  EXPECT_DOUBLE_EQ(t.cell_size_m(), 100.0);
  const double half_feet = 1500.0 / kFoot;
  EXPECT_NEAR(t.georeference().origin_x, 615000.0 - half_feet, 1e-6);
  EXPECT_NEAR(t.georeference().origin_y, 1015000.0 + half_feet, 1e-6);
  // West-east rise across the window: 3000 m = 9842.5 ft -> 9.84 m.
  EXPECT_NEAR(t.ElevationAt(15, 29) - t.ElevationAt(15, 0), 0.001 * 29 * 100.0 / kFoot, 0.01);
}

TEST_F(TerrainFileTest, RasterWithoutCrsIsAnError) {
  const std::string path = dir_.File("nocrs.tif");
  RasterSpec spec = ProjectedSpec();
  spec.epsg = 0;
  WriteRaster(path, spec, kPlane);
  const std::string message = MessageOf<Error>([&] { Terrain::FromFile(path); });
  EXPECT_NE(message.find("no coordinate reference system"), std::string::npos) << message;
  EXPECT_NE(message.find(path), std::string::npos) << message;
}

TEST_F(TerrainFileTest, UnreadableFilesAreErrorsNamingThePath) {
  const std::string missing = dir_.File("missing.tif");
  std::string message = MessageOf<Error>([&] { Terrain::FromFile(missing); });
  EXPECT_NE(message.find("dem_path: cannot open '" + missing + "'"), std::string::npos) << message;

  const std::string text = dir_.File("notes.txt");
  std::ofstream(text) << "this is not a raster\n";
  message = MessageOf<Error>([&] { Terrain::FromFile(text); });
  EXPECT_NE(message.find(text), std::string::npos) << message;

  // Truncated GeoTIFFs: header only, and half of the pixel data.
  const std::string good = dir_.File("good.tif");
  WriteRaster(good, ProjectedSpec(), kPlane);
  const auto size = fs::file_size(good);
  for (const auto keep : {static_cast<std::uintmax_t>(200), size / 2}) {
    const std::string cut = dir_.File("cut" + std::to_string(keep) + ".tif");
    fs::copy_file(good, cut);
    fs::resize_file(cut, keep);
    TerrainFileOptions options;
    options.size_m = 11000.0;
    options.cells = 50;
    message = MessageOf<Error>([&] { Terrain::FromFile(cut, options); });
    EXPECT_NE(message.find(cut), std::string::npos) << message;
    EXPECT_EQ(message.find("EXCEPTION"), std::string::npos) << message;
  }
}

TEST_F(TerrainFileTest, WindowOutsideTheRasterIsAnError) {
  const std::string path = dir_.File("plane.tif");
  WriteRaster(path, ProjectedSpec(), kPlane);
  TerrainFileOptions options;
  options.size_m = 5000.0;
  options.center = std::array<double, 2>{kX0 + 100000.0, kY0};
  options.center_is_lonlat = false;
  const std::string message = MessageOf<Error>([&] { Terrain::FromFile(path, options); });
  EXPECT_NE(message.find("outside"), std::string::npos) << message;
  EXPECT_NE(message.find(path), std::string::npos) << message;
}

TEST_F(TerrainFileTest, InvalidOptionsAreInvalidArguments) {
  const std::string path = dir_.File("plane.tif");
  WriteRaster(path, ProjectedSpec(), kPlane);
  const auto message_for = [&](const std::function<void(TerrainFileOptions&)>& change) {
    TerrainFileOptions options;
    change(options);
    return MessageOf<std::invalid_argument>([&] { Terrain::FromFile(path, options); });
  };
  EXPECT_EQ(message_for([](auto& o) { o.cells = 1; }), "cells: must be >= 2, got 1");
  EXPECT_NE(message_for([](auto& o) { o.size_m = 0.0; }).find("size_m"), std::string::npos);
  EXPECT_NE(message_for([](auto& o) { o.size_m = NAN; }).find("nan"), std::string::npos);
  EXPECT_EQ(message_for([](auto& o) { o.forest_resampling = "bilinear"; }),
            "forest_resampling: must be \"mode\" or \"nearest\", got "
            "\"bilinear\"");
  EXPECT_EQ(message_for([](auto& o) { o.band = 0; }), "band: must be >= 1, got 0");
  EXPECT_NE(message_for([](auto& o) {
              o.center = std::array<double, 2>{NAN, 45.0};
            }).find("center[0]"),
            std::string::npos);
  EXPECT_NE(message_for([](auto& o) {
              o.center = std::array<double, 2>{9.0, 95.0};
            }).find("latitude"),
            std::string::npos);
  EXPECT_NE(MessageOf<std::invalid_argument>([] { Terrain::FromFile(""); }).find("dem_path"),
            std::string::npos);
}

}  // namespace
}  // namespace uavrelay
