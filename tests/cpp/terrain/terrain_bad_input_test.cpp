// Bad rasters (truncated, text, no CRS, all no-data, headers claiming huge
// sizes) and bad terrain arrays raise uavrelay::Error or
// std::invalid_argument naming the problem, without allocating what a header
// claims.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "bad_input.hpp"
#include "terrain/gdal_test_rasters.hpp"
#include "test_messages.hpp"
#include "uavrelay/error.hpp"
#include "uavrelay/terrain/terrain.hpp"

namespace uavrelay {
namespace {

using test::Contains;
using test::kInf;
using test::kNaN;
using test::MessageOf;
using test::ReadFile;
using test::WriteFile;
using testing_gdal::TempDir;

std::string HugeTiff(std::uint32_t width, std::uint32_t height) {
  auto u16 = [](std::string& s, std::uint16_t v) { s.append(reinterpret_cast<char*>(&v), 2); };
  auto u32 = [](std::string& s, std::uint32_t v) { s.append(reinterpret_cast<char*>(&v), 4); };
  std::string s = "II*";
  s.push_back('\0');
  u32(s, 8 + 16);
  s.append(16, '\0');
  struct Entry {
    std::uint16_t tag, type;
    std::uint32_t value;
  };
  const Entry entries[] = {{256, 4, width}, {257, 4, height}, {258, 3, 32}, {259, 3, 1},
                           {262, 3, 1},     {273, 4, 8},      {277, 3, 1},  {278, 4, height},
                           {279, 4, 16},    {339, 3, 3}};
  u16(s, static_cast<std::uint16_t>(std::size(entries)));
  for (const Entry& e : entries) {
    u16(s, e.tag);
    u16(s, e.type);
    u32(s, 1);
    if (e.type == 3) {
      u16(s, static_cast<std::uint16_t>(e.value));
      u16(s, 0);
    } else {
      u32(s, e.value);
    }
  }
  u32(s, 0);
  return s;
}

TEST(TerrainBadInputTest, BadRasters) {
  TempDir dir;
  testing_gdal::RasterSpec spec;
  spec.cols = spec.rows = 64;
  spec.geotransform = {500000, 100, 0, 4000000, 0, -100};
  spec.epsg = 32633;
  const std::string good = dir.File("good.tif");
  testing_gdal::WriteRaster(good, spec, [](double, double, int r, int c) { return r + c; });
  TerrainFileOptions o;
  o.size_m = 3200.0;
  o.cells = 8;
  const std::string good_bytes = ReadFile(good);

  std::vector<std::string> paths;
  auto add = [&](const std::string& name, const std::string& bytes) {
    paths.push_back(dir.File(name));
    WriteFile(paths.back(), bytes);
  };
  add("empty.tif", "");
  add("truncated.tif", good_bytes.substr(0, good_bytes.size() / 2));
  add("truncated_header.tif", good_bytes.substr(0, 40));
  add("text.tif", "this is not a GeoTIFF\n");
  add("huge_dimensions.tif", HugeTiff(1000000, 1000000));
  std::string flipped = good_bytes;
  for (std::size_t i = 8; i < flipped.size(); i += 7) flipped[i] ^= 0x7F;
  add("flipped.tif", flipped);
  {
    testing_gdal::RasterSpec no_crs = spec;
    no_crs.epsg = 0;
    paths.push_back(dir.File("no_crs.tif"));
    testing_gdal::WriteRaster(paths.back(), no_crs, [](double, double, int, int) { return 1.0; });
    testing_gdal::RasterSpec nodata = spec;
    nodata.nodata = -9999.0;
    paths.push_back(dir.File("all_nodata.tif"));
    testing_gdal::WriteRaster(paths.back(), nodata,
                              [](double, double, int, int) { return -9999.0; });
    testing_gdal::RasterSpec single = spec;
    single.cols = single.rows = 1;
    paths.push_back(dir.File("single_cell.tif"));
    testing_gdal::WriteRaster(paths.back(), single, [](double, double, int, int) { return 5.0; });
  }
  paths.push_back(dir.File("folder.tif"));
  std::filesystem::create_directories(paths.back());
  paths.push_back(dir.File("missing.tif"));

  for (const std::string& path : paths) {
    SCOPED_TRACE(path);
    const std::string message = MessageOf<Error>([&] { Terrain::FromFile(path, o); });
    EXPECT_TRUE(Contains(message, std::filesystem::path(path).filename().string())) << message;
    EXPECT_EQ(Terrain::FromFile(good, o).cells(), 8);
  }
  // Bad options are std::invalid_argument naming the field.
  TerrainFileOptions bad = o;
  bad.cells = -3;
  EXPECT_TRUE(
      Contains(MessageOf<std::invalid_argument>([&] { Terrain::FromFile(good, bad); }), "cells"));
  bad = o;
  bad.size_m = kNaN;
  EXPECT_TRUE(
      Contains(MessageOf<std::invalid_argument>([&] { Terrain::FromFile(good, bad); }), "size_m"));
}

TEST(TerrainBadInputTest, BadArrays) {
  EXPECT_THROW(Terrain::FromArray({}, 0, 0, 50.0), std::invalid_argument);
  EXPECT_THROW(Terrain::FromArray(std::vector<float>(20, 0.0f), 4, 5, 50.0), std::invalid_argument);
  EXPECT_THROW(
      Terrain::FromArray(std::vector<float>(16, 0.0f), 4, 4, 50.0, std::vector<std::uint8_t>(3, 0)),
      std::invalid_argument);
  EXPECT_THROW(Terrain::FromArray(std::vector<float>(15, 0.0f), 4, 4, 50.0), std::invalid_argument);
  EXPECT_THROW(Terrain::FromArray(std::vector<float>(16, 0.0f), -4, -4, 50.0),
               std::invalid_argument);
  EXPECT_THROW(Terrain::FromArray(std::vector<float>(16, 0.0f), 65536, 65536, 50.0),
               std::invalid_argument);
  for (float bad :
       {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    std::vector<float> e(16, 0.0f);
    e[5] = bad;
    EXPECT_TRUE(Contains(
        MessageOf<std::invalid_argument>([&] { Terrain::FromArray(e, 4, 4, 50.0); }), "elevation"));
  }
  for (double cell : {0.0, -1.0, kNaN, kInf}) {
    EXPECT_TRUE(Contains(MessageOf<std::invalid_argument>(
                             [&] { Terrain::FromArray(std::vector<float>(16, 0.0f), 4, 4, cell); }),
                         "cell_size_m"));
  }
  const Terrain t = Terrain::FromArray(std::vector<float>(16, 0.0f), 4, 4, 50.0);
  EXPECT_THROW(t.ElevationAt(4, 0), std::out_of_range);
  EXPECT_THROW(t.ElevationAt(-1, 0), std::out_of_range);
  EXPECT_THROW(t.ForestAt(0, 1 << 30), std::out_of_range);
}

}  // namespace
}  // namespace uavrelay
