// Corrupt PCA and compressor state files and absurd compressor options
// raise uavrelay::Error or std::invalid_argument naming the problem, and the
// objects stay usable.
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
#include "uavrelay/pca/map_compressor.hpp"
#include "uavrelay/pca/pca.hpp"

namespace uavrelay {
namespace {

using test::Contains;
using test::MessageOf;
using test::ReadFile;
using test::WriteFile;
using testing_gdal::TempDir;

std::vector<std::string> Corruptions(const std::string& good) {
  std::vector<std::string> out = {"",
                                  good.substr(0, 6),
                                  good.substr(0, good.size() / 2),
                                  good.substr(0, good.size() - 1),
                                  good + "junk",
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

TEST(PcaBadInputTest, CorruptPcaState) {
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

TEST(PcaBadInputTest, CorruptCompressorState) {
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

TEST(PcaBadInputTest, AbsurdCompressorOptions) {
  // Both were std::bad_alloc.
  MapCompressorOptions o;
  o.stack_depth = 1000000000;
  EXPECT_TRUE(
      Contains(MessageOf<std::invalid_argument>([&] { MapCompressor(8, o); }), "stack_depth"));
  o = MapCompressorOptions();
  o.fit_batch_maps = std::numeric_limits<int>::max();
  EXPECT_TRUE(
      Contains(MessageOf<std::invalid_argument>([&] { MapCompressor(8, o); }), "fit_batch_maps"));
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

}  // namespace
}  // namespace uavrelay
