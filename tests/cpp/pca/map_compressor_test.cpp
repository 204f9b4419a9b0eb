// MapCompressor (map_compressor.hpp): image and stack shapes of both modes,
// round trips, the history stack, the fit strategy, freezing, state files
// and bad input, on real coverage maps.
#include "uavrelay/pca/map_compressor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "pca/coverage_maps_for_tests.hpp"
#include "test_messages.hpp"
#include "uavrelay/error.hpp"
#include "uavrelay/io/byte_stream.hpp"

namespace uavrelay {
namespace {

namespace fs = std::filesystem;
using testing_maps::CoverageMaps;

using uavrelay::test::MessageOf;

MapCompressorOptions Options(CompressionMode mode, std::optional<int> n,
                             std::optional<double> variance = std::nullopt, int depth = 4,
                             int batch = 100) {
  MapCompressorOptions o;
  o.mode = mode;
  o.pca = PcaOptions{};
  o.pca.n_components = n;
  o.pca.variance = variance;
  o.stack_depth = depth;
  o.fit_batch_maps = batch;
  return o;
}

double MaxAbs(const RowMatrixXf& a, const RowMatrixXf& b) { return (a - b).cwiseAbs().maxCoeff(); }

class TempDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("uavrelay_mc_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
void WriteAll(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

TEST(MapCompressorTest, ParsesModes) {
  EXPECT_EQ(ParseCompressionMode("rows"), CompressionMode::kRows);
  EXPECT_EQ(ParseCompressionMode("maps"), CompressionMode::kMaps);
  EXPECT_STREQ(CompressionModeName(CompressionMode::kMaps), "maps");
  EXPECT_NE(MessageOf<std::invalid_argument>([] {
              ParseCompressionMode("cols");
            }).find("mode: must be \"rows\" or \"maps\", got \"cols\""),
            std::string::npos);
}

TEST(MapCompressorTest, DefaultsAreThePapers) {
  const MapCompressor c(16);
  EXPECT_EQ(c.options().mode, CompressionMode::kRows);
  EXPECT_EQ(c.options().pca.variance, 0.995);
  EXPECT_EQ(c.options().stack_depth, 4);
  EXPECT_EQ(c.options().fit_batch_maps, 100);
  EXPECT_FALSE(c.fitted());
  EXPECT_EQ(c.samples_per_map(), 16);
  EXPECT_EQ(c.features(), 16);
}

TEST(MapCompressorTest, RowsModeShapesAndScores) {
  const auto maps = CoverageMaps(16, 30, 1);
  MapCompressor c(16, Options(CompressionMode::kRows, 5));
  c.FitBatch(maps);
  EXPECT_EQ(c.image_shape(), std::make_pair(16, 5));
  EXPECT_EQ(c.stack_shape(), std::make_pair(16, 20));
  const RowMatrixXf image = c.Compress(maps[3]);
  ASSERT_EQ(image.rows(), 16);
  ASSERT_EQ(image.cols(), 5);
  // The rows are samples: the scores are the PCA's transform of the rows.
  const RowMatrixXd expected = c.pca().Transform(maps[3].cast<double>());
  EXPECT_LT((image.cast<double>() - expected).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(MapCompressorTest, MapsModeLayoutIsColumnByColumnZeroPadded) {
  const auto maps = CoverageMaps(16, 40, 2);
  MapCompressor c(16, Options(CompressionMode::kMaps, 20, std::nullopt, 3, 40));
  c.FitBatch(maps);
  EXPECT_EQ(c.samples_per_map(), 1);
  EXPECT_EQ(c.features(), 256);
  EXPECT_EQ(c.image_shape(), std::make_pair(16, 2));  // ceil(20 / 16)
  EXPECT_EQ(c.stack_shape(), std::make_pair(16, 6));
  const RowMatrixXf image = c.Compress(maps[7]);
  const RowMatrixXd scores =
      c.pca().Transform(Eigen::Map<const RowMatrixXf>(maps[7].data(), 1, 256).cast<double>());
  for (int s = 0; s < 32; ++s) {
    const float value = image(s % 16, s / 16);
    if (s < 20) {
      EXPECT_NEAR(value, scores(0, s), 1e-3 * (1.0 + std::abs(scores(0, s)))) << s;
    } else {
      EXPECT_EQ(value, 0.0f) << s;
    }
  }
}

TEST(MapCompressorTest, RoundTripIsExactWithAllComponents) {
  const auto maps = CoverageMaps(16, 30, 3);
  // Rows mode, no selection: the basis spans all G features.
  MapCompressor rows(16, Options(CompressionMode::kRows, std::nullopt));
  rows.FitBatch(maps);
  EXPECT_EQ(rows.image_shape(), std::make_pair(16, 16));
  const auto unseen = CoverageMaps(16, 3, 99);
  for (const auto& m : unseen) EXPECT_LT(MaxAbs(rows.Decompress(rows.Compress(m)), m), 1e-3);
  // Maps mode, all min(30, 256) components: the fitted maps lie in the span.
  MapCompressor flat(16, Options(CompressionMode::kMaps, std::nullopt, std::nullopt, 4, 30));
  flat.FitBatch(maps);
  EXPECT_EQ(flat.pca().n_components(), 30);
  EXPECT_EQ(flat.image_shape(), std::make_pair(16, 2));
  for (int i : {0, 11, 29}) {
    EXPECT_LT(MaxAbs(flat.Decompress(flat.Compress(maps[i])), maps[i]), 1e-2);
  }
}

TEST(MapCompressorTest, RoundTripErrorIsSmallWithManyComponents) {
  const auto maps = CoverageMaps(32, 60, 4);
  MapCompressor c(32, Options(CompressionMode::kRows, std::nullopt, 0.99));
  c.FitBatch(maps);
  EXPECT_LT(c.pca().n_components(), 32);
  double mae = 0.0;
  for (const auto& m : maps) {
    mae += (c.Decompress(c.Compress(m)) - m).cwiseAbs().mean();
  }
  EXPECT_LT(mae / maps.size(), 2.0);  // dB; 1.4 measured, paper Fig. 5: ~3
}

TEST(MapCompressorTest, HistoryIsOldestLeftAndTheFirstPushFills) {
  const auto maps = CoverageMaps(16, 30, 5);
  MapCompressor c(16, Options(CompressionMode::kRows, 4, std::nullopt, /*depth=*/3));
  c.FitBatch(maps);
  EXPECT_EQ(c.stack().size(), 0);
  const int w = 4;
  auto block = [&](int i) { return RowMatrixXf(c.stack().middleCols(i * w, w)); };
  std::vector<RowMatrixXf> image;
  for (int i = 0; i < 5; ++i) image.push_back(c.Compress(maps[i]));

  const RowMatrixXf& s0 = c.Push(maps[0]);
  EXPECT_EQ(s0.rows(), 16);
  EXPECT_EQ(s0.cols(), 12);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(block(i), image[0]) << i;
  c.Push(maps[1]);
  EXPECT_EQ(block(0), image[0]);
  EXPECT_EQ(block(1), image[0]);
  EXPECT_EQ(block(2), image[1]);
  c.Push(maps[2]);
  c.Push(maps[3]);
  EXPECT_EQ(block(0), image[1]);
  EXPECT_EQ(block(1), image[2]);
  EXPECT_EQ(block(2), image[3]);

  c.ResetHistory();
  EXPECT_EQ(c.stack().size(), 0);
  c.Push(maps[4]);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(block(i), image[4]) << i;
}

TEST(MapCompressorTest, DepthOneStackIsTheCurrentImage) {
  const auto maps = CoverageMaps(16, 30, 6);
  MapCompressor c(16, Options(CompressionMode::kMaps, 20, std::nullopt, 1, 30));
  c.FitBatch(maps);
  c.Push(maps[0]);
  EXPECT_EQ(c.Push(maps[1]), c.Compress(maps[1]));
}

TEST(MapCompressorTest, HistoryIsRecompressedAfterABasisUpdate) {
  const auto maps = CoverageMaps(16, 60, 7);
  const std::vector<RowMatrixXf> first(maps.begin(), maps.begin() + 20);
  const std::vector<RowMatrixXf> second(maps.begin() + 20, maps.end());
  MapCompressor c(16, Options(CompressionMode::kRows, std::nullopt, 0.99, 3));
  c.FitBatch(first);
  c.Push(maps[50]);
  c.Push(maps[51]);
  const RowMatrixXf before = c.stack();
  c.FitBatch(second);
  const int w = c.image_shape().second;
  ASSERT_EQ(c.stack().cols(), 3 * w);
  EXPECT_EQ(RowMatrixXf(c.stack().middleCols(0, w)), c.Compress(maps[50]));
  EXPECT_EQ(RowMatrixXf(c.stack().middleCols(w, w)), c.Compress(maps[50]));
  EXPECT_EQ(RowMatrixXf(c.stack().middleCols(2 * w, w)), c.Compress(maps[51]));
  if (before.cols() == c.stack().cols()) {
    EXPECT_GT((before - c.stack()).cwiseAbs().maxCoeff(), 1e-6);
  }
  // Pushing continues in the new basis.
  c.Push(maps[52]);
  EXPECT_EQ(RowMatrixXf(c.stack().middleCols(2 * w, w)), c.Compress(maps[52]));
  EXPECT_EQ(RowMatrixXf(c.stack().middleCols(0, w)), c.Compress(maps[50]));
}

TEST(MapCompressorTest, ObserveFitsEveryFitBatchMaps) {
  const auto maps = CoverageMaps(16, 12, 8);
  MapCompressor c(16, Options(CompressionMode::kRows, 6, std::nullopt, 4, /*batch=*/5));
  IncrementalPCA reference(c.options().pca);
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(c.Observe(maps[i]));
  EXPECT_EQ(c.pending(), 4);
  EXPECT_FALSE(c.fitted());
  EXPECT_TRUE(c.Observe(maps[4]));
  EXPECT_EQ(c.pending(), 0);
  EXPECT_TRUE(c.fitted());
  EXPECT_EQ(c.pca().n_samples_seen(), 5 * 16);
  for (int i = 5; i < 9; ++i) EXPECT_FALSE(c.Observe(maps[i]));
  EXPECT_TRUE(c.Observe(maps[9]));
  EXPECT_EQ(c.pca().n_samples_seen(), 10 * 16);
  EXPECT_FALSE(c.Observe(maps[10]));
  EXPECT_FALSE(c.Observe(maps[11]));
  EXPECT_TRUE(c.FlushPending());
  EXPECT_FALSE(c.FlushPending());
  EXPECT_EQ(c.pca().n_samples_seen(), 12 * 16);

  // The same batches fed to an IncrementalPCA give the same basis.
  auto rows = [&](int from, int to) {
    RowMatrixXd x((to - from) * 16, 16);
    for (int i = from; i < to; ++i) x.middleRows((i - from) * 16, 16) = maps[i].cast<double>();
    return x;
  };
  reference.PartialFit(rows(0, 5));
  reference.PartialFit(rows(5, 10));
  reference.PartialFit(rows(10, 12));
  EXPECT_LT((reference.components() - c.pca().components()).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(MapCompressorTest, FreezeKeepsTheShapeWhileFittingContinues) {
  const auto maps = CoverageMaps(16, 40, 9);
  const auto other = CoverageMaps(16, 40, 10, 9000.0);
  MapCompressor c(16, Options(CompressionMode::kRows, std::nullopt, 0.995));
  c.FitBatch(maps);
  const auto shape = c.image_shape();
  const RowMatrixXd basis = c.pca().components();
  c.Freeze();
  EXPECT_TRUE(c.pca().frozen());
  c.FitBatch(other);
  c.FitBatch(std::vector<RowMatrixXf>(other.begin(), other.begin() + 3));
  EXPECT_EQ(c.image_shape(), shape);
  EXPECT_EQ(c.pca().n_samples_seen(), (40 + 40 + 3) * 16);
  EXPECT_GT((c.pca().components() - basis).cwiseAbs().maxCoeff(), 1e-6);
}

TEST_F(TempDir, SaveLoadRoundTripCompressesIdentically) {
  const auto maps = CoverageMaps(16, 30, 11);
  for (CompressionMode mode : {CompressionMode::kRows, CompressionMode::kMaps}) {
    MapCompressor c(16, Options(mode, std::nullopt, 0.99, 3, 30));
    c.FitBatch(maps);
    c.Freeze();
    const std::string path = Path(std::string(CompressionModeName(mode)) + ".uavrmc");
    c.Save(path);
    const MapCompressor back = MapCompressor::Load(path);
    EXPECT_EQ(back.grid(), 16);
    EXPECT_EQ(back.options().mode, mode);
    EXPECT_EQ(back.options().stack_depth, 3);
    EXPECT_EQ(back.options().fit_batch_maps, 30);
    EXPECT_EQ(back.options().pca.variance, 0.99);
    EXPECT_TRUE(back.pca().frozen());
    EXPECT_EQ(back.image_shape(), c.image_shape());
    EXPECT_EQ(back.stack_shape(), c.stack_shape());
    for (int i : {0, 13, 29}) {
      EXPECT_EQ(back.Compress(maps[i]), c.Compress(maps[i]));
      EXPECT_EQ(back.Decompress(c.Compress(maps[i])), c.Decompress(c.Compress(maps[i])));
    }
  }
  // An unfitted compressor round-trips too.
  const MapCompressor empty(8, Options(CompressionMode::kRows, 3, std::nullopt, 2, 7));
  empty.Save(Path("empty.uavrmc"));
  const MapCompressor empty_back = MapCompressor::Load(Path("empty.uavrmc"));
  EXPECT_FALSE(empty_back.fitted());
  EXPECT_EQ(empty_back.grid(), 8);
  EXPECT_EQ(empty_back.options().pca.n_components, 3);
  EXPECT_EQ(empty_back.options().fit_batch_maps, 7);
}

TEST_F(TempDir, BadFilesRaiseErrorNamingThePath) {
  const auto maps = CoverageMaps(16, 20, 12);
  MapCompressor c(16, Options(CompressionMode::kRows, 4));
  c.FitBatch(maps);
  const std::string good = Path("good.uavrmc");
  c.Save(good);
  const std::string bytes = ReadAll(good);

  auto expect_error = [&](const std::string& path, const std::string& what) {
    const std::string message = MessageOf<Error>([&] { MapCompressor::Load(path); });
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find(what), std::string::npos) << message;
  };
  expect_error(Path("missing.uavrmc"), "cannot open");
  WriteAll(Path("truncated"), bytes.substr(0, bytes.size() / 2));
  expect_error(Path("truncated"), "truncated");
  WriteAll(Path("tiny"), bytes.substr(0, 5));
  expect_error(Path("tiny"), "truncated");
  std::string corrupt = bytes;
  corrupt[corrupt.size() / 2] ^= 0x5a;
  WriteAll(Path("corrupt"), corrupt);
  expect_error(Path("corrupt"), "checksum");
  std::string magic = bytes;
  magic[0] = 'X';
  WriteAll(Path("magic"), magic);
  expect_error(Path("magic"), "magic");

  // A PCA file is not a compressor file, and vice versa.
  c.pca().Save(Path("pca.state"));
  expect_error(Path("pca.state"), "magic");
  EXPECT_THROW(IncrementalPCA::Load(good), Error);
}

TEST(MapCompressorTest, RejectsBadMaps) {
  const auto maps = CoverageMaps(16, 20, 13);
  MapCompressor c(16, Options(CompressionMode::kRows, 4));
  const RowMatrixXf small = RowMatrixXf::Constant(8, 8, -80.0f);
  EXPECT_NE(MessageOf<NotFittedError>([&] {
              c.Compress(maps[0]);
            }).find("MapCompressor.compress: not fitted yet; call fit_batch or observe first"),
            std::string::npos);
  EXPECT_THROW(c.Push(maps[0]), NotFittedError);
  EXPECT_THROW(c.image_shape(), std::logic_error);
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] { c.Observe(small); }),
            "map: expected 16 x 16, got 8 x 8");
  EXPECT_EQ(c.pending(), 0);
  std::vector<RowMatrixXf> batch(maps.begin(), maps.begin() + 3);
  batch[1] = small;
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] { c.FitBatch(batch); }),
            "maps[1]: expected 16 x 16, got 8 x 8");
  batch[1] = maps[1];
  batch[2](2, 3) = std::nanf("");
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] { c.FitBatch(batch); }),
            "maps[2]: must be finite, got nan at (2, 3)");
  EXPECT_FALSE(c.fitted());
  EXPECT_THROW(c.FitBatch({}), std::invalid_argument);

  c.FitBatch(maps);
  RowMatrixXf bad = maps[0];
  bad(0, 5) = INFINITY;
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] { c.Compress(bad); }),
            "map: must be finite, got inf at (0, 5)");
  EXPECT_THROW(c.Push(small), std::invalid_argument);
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] { c.Decompress(RowMatrixXf::Zero(16, 3)); }),
            "image: expected 16 x 4, got 16 x 3");
  RowMatrixXf image = c.Compress(maps[0]);
  image(1, 1) = std::nanf("");
  EXPECT_THROW(c.Decompress(image), std::invalid_argument);
}

TEST(MapCompressorTest, RejectsBadOptions) {
  EXPECT_NE(MessageOf<std::invalid_argument>([] { MapCompressor(1); }).find("grid"),
            std::string::npos);
  EXPECT_NE(MessageOf<std::invalid_argument>([] {
              MapCompressor(16, Options(CompressionMode::kRows, 4, std::nullopt, 0));
            }).find("stack_depth: must be >= 1, got 0"),
            std::string::npos);
  EXPECT_NE(MessageOf<std::invalid_argument>([] {
              MapCompressor(16, Options(CompressionMode::kRows, 4, std::nullopt, 4, 0));
            }).find("fit_batch_maps: must be >= 1, got 0"),
            std::string::npos);
  EXPECT_NE(MessageOf<std::invalid_argument>([] {
              MapCompressor(16, Options(CompressionMode::kRows, 17));
            }).find("n_components: 17 exceeds the 16 features"),
            std::string::npos);
  // Maps mode: one sample per map, so a batch must hold the components.
  EXPECT_NE(MessageOf<std::invalid_argument>([] {
              MapCompressor(16, Options(CompressionMode::kMaps, 50, std::nullopt, 4, 20));
            }).find("fit_batch_maps: must be >= 50"),
            std::string::npos);
  EXPECT_THROW(MapCompressor(16, Options(CompressionMode::kMaps, std::nullopt, 0.9, 4, 1)),
               std::invalid_argument);
  EXPECT_THROW(MapCompressor(16, Options(CompressionMode::kRows, 4, 0.9)),
               std::invalid_argument);  // two selections
  EXPECT_THROW(MapCompressor(16, Options(CompressionMode::kRows, std::nullopt, 1.5)),
               std::invalid_argument);
}

}  // namespace
// Regression (tests/fuzz/fuzz_pca_state, selector 2; the input is
// tests/fuzz/corpus/fuzz_pca_state/crash-pending-maps-huge-alloc.bin): a
// compressor state claiming 2^24 - 1 pending 1024 x 1024 maps (here 4096 x
// 4096) made ReadState allocate 2^44 (2^48) doubles before reading them
// (ASan: allocation-size-too-big;
// without ASan std::bad_alloc, not the documented uavrelay::Error).
TEST(MapCompressorTest, ReadStateChecksPendingMapsBeforeAllocating) {
  ByteWriter w("FUZZMCST", 1);
  w.U32(4096);            // grid
  w.U32(0);               // rows mode
  w.U32(4);               // stack depth
  w.U32(1u << 24);        // fit_batch_maps
  w.U32((1u << 24) - 1);  // pending maps, with no data after them
  ByteReader in(w.Finish(), "FUZZMCST", 1, "state.bin");
  try {
    MapCompressor::ReadState(in);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("pending maps"), std::string::npos) << e.what();
  }
}

}  // namespace uavrelay
