// Bad input never crashes, the C++ twin of
// tests/python/bad_input/: adversarial configuration text and files,
// rasters, coordinates, PCA / compressor state files and environment actions
// raise the documented exception (std::invalid_argument, std::out_of_range,
// uavrelay::Error) with a message naming the problem, and the objects stay
// usable afterwards.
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

#include "gdal_test_rasters.hpp"
#include "test_messages.hpp"
#include "uavrelay/config.hpp"
#include "uavrelay/coverage.hpp"
#include "uavrelay/env.hpp"
#include "uavrelay/error.hpp"
#include "uavrelay/map_compressor.hpp"
#include "uavrelay/oracle.hpp"
#include "uavrelay/pca.hpp"
#include "uavrelay/radio.hpp"
#include "uavrelay/raster_writer.hpp"
#include "uavrelay/terrain.hpp"

namespace uavrelay {
namespace {

using test::MessageOf;
using testing_gdal::TempDir;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

bool Contains(const std::string& text, const std::string& word) {
  return text.find(word) != std::string::npos;
}

void WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void ExpectGoodConfigLoads() {
  EXPECT_EQ(ConfigFromYaml("env:\n  grid:\n    cells: 8\n").env.cells, 8);
}

std::string Repeat(const std::string& s, int n) {
  std::string out;
  out.reserve(s.size() * n);
  for (int i = 0; i < n; ++i) out += s;
  return out;
}

std::string BillionLaughs() {
  std::string text = "a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol, lol]\n";
  for (int i = 1; i < 10; ++i) {
    text += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) text += (k ? ", *a" : "*a") + std::to_string(i - 1);
    text += "]\n";
  }
  return text + "env: {grid: {cells: *a9}}\n";
}

struct YamlCase {
  const char* name;
  std::string text;
  std::vector<std::string> words;
};

std::vector<YamlCase> BadYaml() {
  std::string junk;
  for (int i = 0; i < 1024; ++i) junk += static_cast<char>(i % 256);
  return {
      {"wrong_type", "env:\n  grid:\n    cells: abc\n", {"env.grid.cells", "abc"}},
      {"quoted_number", "env:\n  grid:\n    cells: '8'\n", {"env.grid.cells"}},
      {"mapping_for_number", "env:\n  area_m: {x: 1}\n", {"env.area_m", "mapping"}},
      {"unknown_key", "env:\n  grdi:\n    cells: 8\n", {"env.grdi", "unknown"}},
      {"huge_float", "env:\n  area_m: 1e400\n", {"env.area_m", "1e400"}},
      {"huge_int", "env:\n  grid:\n    cells: 1180591620717411303424\n", {"env.grid.cells"}},
      {"seed_overflow", "seed: 18446744073709551616\n", {"seed"}},
      {"nan", "env:\n  area_m: .nan\n", {"env.area_m"}},
      {"negative_cells", "env:\n  grid:\n    cells: -8\n", {"env.grid.cells"}},
      {"deep_lists",
       "env:\n  grid:\n    cells: " + Repeat("[", 10000) + Repeat("]", 10000) + "\n",
       {"deep"}},
      {"deep_maps", "env:\n  grid:\n    cells: " + Repeat("{a: ", 10000) + "1" + Repeat("}", 10000),
       {"deep"}},
      {"billion_laughs", BillionLaughs(), {"a0"}},
      {"self_merge", "env: &e\n  <<: *e\n", {"env"}},
      {"undefined_alias", "env: *nope\n", {"line 1"}},
      {"top_level_list", "- 1\n- 2\n", {"top level"}},
      {"two_documents", "seed: 1\n---\nseed: 2\n", {"document"}},
      {"duplicate_key", "seed: 1\nseed: 2\n", {"seed", "duplicate"}},
      {"stray_comma", ",\n", {"line 1"}},
      {"unclosed_flow", "env: {grid: {cells: 8\n", {"line"}},
      {"binary_junk", junk, {"config"}},
      {"invalid_utf8", "env:\n  observation:\n    mode: \xff\xfe\n", {"env.observation.mode"}},
  };
}

TEST(BadInputTest, MalformedYamlText) {
  for (const YamlCase& c : BadYaml()) {
    SCOPED_TRACE(c.name);
    const std::string message =
        MessageOf<std::invalid_argument>([&] { ConfigFromYaml(c.text); });
    for (const std::string& word : c.words) EXPECT_TRUE(Contains(message, word)) << message;
    EXPECT_LT(message.size(), 2000u);
    ExpectGoodConfigLoads();
  }
}

TEST(BadInputTest, MalformedYamlFilesNameTheFile) {
  TempDir dir;
  for (const YamlCase& c : BadYaml()) {
    SCOPED_TRACE(c.name);
    const std::string path = dir.File(std::string(c.name) + ".yaml");
    WriteFile(path, c.text);
    const std::string message = MessageOf<std::invalid_argument>([&] { LoadConfig(path); });
    // Parse errors name the file; range checks after parsing (Validate)
    // name the field.
    EXPECT_TRUE(Contains(message, c.name) || Contains(message, c.words[0])) << message;
    ExpectGoodConfigLoads();
  }
}

TEST(BadInputTest, ConfigPathsThatAreNotFiles) {
  TempDir dir;
  const std::string missing = dir.File("missing.yaml");
  EXPECT_TRUE(Contains(MessageOf<Error>([&] { LoadConfig(missing); }), "missing.yaml"));
  const std::string folder = dir.File("folder.yaml");
  std::filesystem::create_directories(folder);
  EXPECT_TRUE(Contains(MessageOf<Error>([&] { LoadConfig(folder); }), "folder.yaml"));
  const std::string empty = dir.File("empty.yaml");
  WriteFile(empty, "");
  EXPECT_EQ(LoadConfig(empty), Config());
}

TEST(BadInputTest, BadOverrides) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"env.grid.cells=abc", "env.grid.cells"},
      {"env.grid.cells=1180591620717411303424", "env.grid.cells"},
      {"env.area_m=1e400", "env.area_m"},
      {"env.area_m=.inf", "env.area_m"},
      {"env.nope=1", "env.nope"},
      {"env.grid.cells", "KEY=VALUE"},
      {"=5", "empty key"},
      {"env.grid.cells=" + Repeat("[", 10000), "env.grid.cells"},
  };
  for (const auto& [text, word] : cases) {
    SCOPED_TRACE(text.substr(0, 60));
    const std::string message = MessageOf<std::invalid_argument>([&] { DefaultConfig({text}); });
    EXPECT_TRUE(Contains(message, word)) << message;
  }
  ExpectGoodConfigLoads();
}

// -- rasters -----------------------------------------------------------------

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

TEST(BadInputTest, BadRasters) {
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
  EXPECT_TRUE(Contains(MessageOf<std::invalid_argument>([&] { Terrain::FromFile(good, bad); }),
                       "cells"));
  bad = o;
  bad.size_m = kNaN;
  EXPECT_TRUE(Contains(MessageOf<std::invalid_argument>([&] { Terrain::FromFile(good, bad); }),
                       "size_m"));
}

TEST(BadInputTest, BadArrays) {
  EXPECT_THROW(Terrain::FromArray({}, 0, 0, 50.0), std::invalid_argument);
  EXPECT_THROW(Terrain::FromArray(std::vector<float>(20, 0.0f), 4, 5, 50.0),
               std::invalid_argument);
  EXPECT_THROW(Terrain::FromArray(std::vector<float>(16, 0.0f), 4, 4, 50.0,
                                  std::vector<std::uint8_t>(3, 0)),
               std::invalid_argument);
  EXPECT_THROW(Terrain::FromArray(std::vector<float>(15, 0.0f), 4, 4, 50.0),
               std::invalid_argument);
  EXPECT_THROW(Terrain::FromArray(std::vector<float>(16, 0.0f), -4, -4, 50.0),
               std::invalid_argument);
  EXPECT_THROW(Terrain::FromArray(std::vector<float>(16, 0.0f), 65536, 65536, 50.0),
               std::invalid_argument);
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    std::vector<float> e(16, 0.0f);
    e[5] = bad;
    EXPECT_TRUE(Contains(
        MessageOf<std::invalid_argument>([&] { Terrain::FromArray(e, 4, 4, 50.0); }),
        "elevation"));
  }
  for (double cell : {0.0, -1.0, kNaN, kInf}) {
    EXPECT_TRUE(Contains(MessageOf<std::invalid_argument>([&] {
                           Terrain::FromArray(std::vector<float>(16, 0.0f), 4, 4, cell);
                         }),
                         "cell_size_m"));
  }
  const Terrain t = Terrain::FromArray(std::vector<float>(16, 0.0f), 4, 4, 50.0);
  EXPECT_THROW(t.ElevationAt(4, 0), std::out_of_range);
  EXPECT_THROW(t.ElevationAt(-1, 0), std::out_of_range);
  EXPECT_THROW(t.ForestAt(0, 1 << 30), std::out_of_range);
}

// -- coordinates -----------------------------------------------------------

TEST(BadInputTest, NonFiniteAndOutsideCoordinates) {
  const Terrain terrain = Terrain::Synthetic(4000.0, 16, 1);
  const RadioModel radio;
  const std::vector<Point3> bad = {{kNaN, 100, 50},  {kInf, 100, 50}, {100, -kInf, 50},
                                   {100, 100, kNaN}, {100, 100, kInf}, {1e30, 100, 50},
                                   {100, 100, -5}};
  for (const Point3& p : bad) {
    SCOPED_TRACE(FormatValue(p.x) + "," + FormatValue(p.y) + "," + FormatValue(p.z));
    EXPECT_FALSE(MessageOf<std::invalid_argument>([&] {
                   CoverageMap(terrain, radio, {p});
                 }).empty());
    EXPECT_FALSE(MessageOf<std::invalid_argument>([&] {
                   CoverageMap(terrain, radio, {{1000, 1000, 50}, p});
                 }).empty());
    EXPECT_FALSE(MessageOf<std::invalid_argument>([&] {
                   ChannelGainDb(terrain, radio, p, {2000, 2000, 1.5}, Link::kUav);
                 }).empty());
    EXPECT_FALSE(MessageOf<std::invalid_argument>([&] {
                   ChannelGainDb(terrain, radio, {2000, 2000, 50}, p, Link::kUav);
                 }).empty());
  }
  EXPECT_THROW(CoverageMap(terrain, radio, {}), std::invalid_argument);
  CoverageOptions o;
  o.tx_power_dbm = kNaN;
  EXPECT_TRUE(Contains(MessageOf<std::invalid_argument>([&] {
                         CoverageMap(terrain, radio, {{1000, 1000, 50}}, o);
                       }),
                       "tx_power_dbm"));
  o = CoverageOptions();
  o.rx_height_m = -kInf;
  EXPECT_TRUE(Contains(MessageOf<std::invalid_argument>([&] {
                         CoverageMap(terrain, radio, {{1000, 1000, 50}}, o);
                       }),
                       "rx_height_m"));
  // OpenMP aborted the process (out of memory) for 2^31 - 1 threads.
  o = CoverageOptions();
  o.num_threads = std::numeric_limits<int>::max();
  EXPECT_TRUE(Contains(MessageOf<std::invalid_argument>([&] {
                         CoverageMap(terrain, radio, {{1000, 1000, 50}}, o);
                       }),
                       "num_threads"));
  const std::vector<float> map = CoverageMap(terrain, radio, {{1000, 1000, 50}});
  EXPECT_EQ(map.size(), 16u * 16u);
  for (float v : map) EXPECT_TRUE(std::isfinite(v));
}

// -- PCA and compressor state files -----------------------------------------

std::vector<std::string> Corruptions(const std::string& good) {
  std::vector<std::string> out = {"", good.substr(0, 6), good.substr(0, good.size() / 2),
                                  good.substr(0, good.size() - 1), good + "junk",
                                  "hello, not a state file"};
  std::string s = good;
  s[0] ^= 0x7F;
  out.push_back(s);
  s = good;
  s[good.size() / 2] ^= 0x55;
  out.push_back(s);
  s = good;
  const std::uint32_t version = 999;
  std::memcpy(&s[8], &version, 4);
  out.push_back(s);
  s = good;
  const std::int64_t huge = std::int64_t{1} << 62;
  std::memcpy(&s[12], &huge, 8);
  out.push_back(s);
  return out;
}

RowMatrixXd RandomData(int rows, int cols) {
  std::mt19937 rng(4);
  std::normal_distribution<double> n;
  RowMatrixXd x(rows, cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) x(i, j) = n(rng);
  return x;
}

TEST(BadInputTest, CorruptPcaState) {
  TempDir dir;
  PcaOptions po;
  po.n_components = 3;
  IncrementalPCA pca(po);
  const RowMatrixXd x = RandomData(40, 12);
  pca.PartialFit(x);
  const std::string good = dir.File("good.pca");
  pca.Save(good);
  const std::string bytes = ReadFile(good);
  int k = 0;
  for (const std::string& bad : Corruptions(bytes)) {
    SCOPED_TRACE(k);
    const std::string path = dir.File("bad" + std::to_string(k++) + ".pca");
    WriteFile(path, bad);
    EXPECT_TRUE(Contains(MessageOf<Error>([&] { IncrementalPCA::Load(path); }), path));
    EXPECT_TRUE(Contains(MessageOf<Error>([&] { MapCompressor::Load(path); }), path));
  }
  EXPECT_EQ(IncrementalPCA::Load(good).Transform(x), pca.Transform(x));
  // The other kind of state file.
  EXPECT_THROW(MapCompressor::Load(good), Error);
  std::filesystem::create_directories(dir.File("folder.pca"));
  EXPECT_THROW(IncrementalPCA::Load(dir.File("folder.pca")), Error);
  EXPECT_THROW(IncrementalPCA::Load(dir.File("missing.pca")), Error);
}

TEST(BadInputTest, CorruptCompressorState) {
  TempDir dir;
  MapCompressorOptions mo;
  mo.pca = PcaOptions();
  mo.pca.n_components = 3;
  MapCompressor c(8, mo);
  std::vector<RowMatrixXf> maps;
  for (int i = 0; i < 12; ++i) maps.push_back(RandomData(8, 8).cast<float>().array() - 90.0f);
  c.FitBatch(maps);
  const std::string good = dir.File("good.mc");
  c.Save(good);
  const std::string bytes = ReadFile(good);
  int k = 0;
  for (const std::string& bad : Corruptions(bytes)) {
    SCOPED_TRACE(k);
    const std::string path = dir.File("bad" + std::to_string(k++) + ".mc");
    WriteFile(path, bad);
    EXPECT_TRUE(Contains(MessageOf<Error>([&] { MapCompressor::Load(path); }), path));
  }
  EXPECT_EQ(MapCompressor::Load(good).Compress(maps[0]), c.Compress(maps[0]));
  EXPECT_THROW(IncrementalPCA::Load(good), Error);
  // Bad maps.
  RowMatrixXf nan_map = maps[0];
  nan_map(3, 3) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(c.Compress(nan_map), std::invalid_argument);
  EXPECT_THROW(c.Compress(RowMatrixXf::Zero(7, 8)), std::invalid_argument);
  EXPECT_EQ(c.Compress(maps[1]).rows(), c.Compress(maps[0]).rows());
}

TEST(BadInputTest, AbsurdCompressorOptions) {
  // Both were std::bad_alloc.
  MapCompressorOptions o;
  o.stack_depth = 1000000000;
  EXPECT_TRUE(Contains(MessageOf<std::invalid_argument>([&] { MapCompressor(8, o); }),
                       "stack_depth"));
  o = MapCompressorOptions();
  o.fit_batch_maps = std::numeric_limits<int>::max();
  EXPECT_TRUE(Contains(MessageOf<std::invalid_argument>([&] { MapCompressor(8, o); }),
                       "fit_batch_maps"));
  // A large batch allocates as maps arrive, not 10^7 * 64^2 doubles up front.
  o = MapCompressorOptions();
  o.pca = PcaOptions();
  o.pca.n_components = 3;
  o.fit_batch_maps = 10000000;
  MapCompressor c(64, o);
  for (int i = 0; i < 5; ++i) {
    EXPECT_FALSE(c.Observe(RandomData(64, 64).cast<float>().array() - 90.0f));
  }
  EXPECT_TRUE(c.FlushPending());
  EXPECT_TRUE(c.fitted());
}

// -- environment actions -----------------------------------------------------

TEST(BadInputTest, BadActions) {
  Config config;
  config.env.area_m = 8000.0;
  config.env.cells = 8;
  config.env.users.count = 3;
  config.env.episode.steps = 100;
  config.env.observation.mode = "raw";
  Environment env(config);
  env.Reset(1);
  const int n = env.action_size();
  const std::vector<std::vector<float>> bad = {
      {std::numeric_limits<float>::quiet_NaN(), 0, 0},
      {std::numeric_limits<float>::infinity(), 0, 0},
      {0, -std::numeric_limits<float>::infinity(), 0},
  };
  for (const auto& a : bad) {
    EXPECT_TRUE(Contains(MessageOf<std::invalid_argument>([&] { env.Step(a.data(), n); }),
                         "action"));
    const std::vector<float> zero(n, 0.0f);
    EXPECT_TRUE(std::isfinite(env.Step(zero.data(), n).reward));
  }
  const std::vector<float> six(6, 0.0f);
  for (int size : {0, 2, 4, 6, -1, std::numeric_limits<int>::min()}) {
    SCOPED_TRACE(size);
    EXPECT_TRUE(Contains(MessageOf<std::invalid_argument>([&] { env.Step(six.data(), size); }),
                         "action"));
  }
  EXPECT_THROW(env.Step(nullptr, n), std::invalid_argument);
  const std::vector<float> big = {1e30f, -1e30f, 3e38f};
  EXPECT_TRUE(std::isfinite(env.Step(big.data(), n).reward));
  // The oracle's grids: 2^31 points per axis was std::bad_alloc, 2^31
  // refinements never ended.
  for (auto set : std::vector<void (*)(OracleOptions&)>{
           [](OracleOptions& o) { o.grid_xy = std::numeric_limits<int>::max(); },
           [](OracleOptions& o) { o.grid_xy = 1000; o.grid_z = 1000; },
           [](OracleOptions& o) { o.refinements = std::numeric_limits<int>::max(); },
           [](OracleOptions& o) { o.sweeps = std::numeric_limits<int>::max(); },
           [](OracleOptions& o) { o.num_threads = std::numeric_limits<int>::max(); }}) {
    OracleOptions o;
    set(o);
    EXPECT_THROW(BestPosition(env, o), std::invalid_argument);
  }
  OracleOptions small;
  small.grid_xy = 3;
  small.grid_z = 2;
  small.refinements = 0;
  EXPECT_TRUE(std::isfinite(BestPosition(env, small).objective));
  // State bytes of another kind or corrupt.
  EXPECT_THROW(env.LoadState("", "empty"), Error);
  EXPECT_THROW(env.LoadState("UAVRENV?junkjunkjunk", "junk"), Error);
}

}  // namespace
}  // namespace uavrelay
