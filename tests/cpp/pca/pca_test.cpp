// IncrementalPCA (pca.hpp): exactness against a batch PCA, selection modes,
// freezing, state files. The comparison with scikit-learn is in
// tests/python/test_pca.py.
#include "uavrelay/pca/pca.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "uavrelay/error.hpp"
#include "uavrelay/io/byte_stream.hpp"
#include "uavrelay/io/checksum.hpp"
#include "uavrelay/io/file.hpp"

namespace uavrelay {
namespace {

RowMatrixXd Data(int n, int f, int rank, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  RowMatrixXd a(n, rank), b(rank, f), noise(n, f);
  for (int i = 0; i < a.size(); ++i) a.data()[i] = normal(rng) * (10.0 / (1 + i % rank));
  for (int i = 0; i < b.size(); ++i) b.data()[i] = normal(rng);
  for (int i = 0; i < noise.size(); ++i) noise.data()[i] = 0.01 * normal(rng);
  RowMatrixXd x = a * b + noise;
  x.rowwise() += Eigen::RowVectorXd::LinSpaced(f, -50.0, 50.0);
  return x;
}

// Eigen-decomposition of the sample covariance of all the data at once.
Eigen::VectorXd BatchVariances(const RowMatrixXd& x) {
  const RowMatrixXd c = x.rowwise() - x.colwise().mean();
  const Eigen::MatrixXd cov = c.transpose() * c / (x.rows() - 1.0);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cov);
  return eig.eigenvalues().reverse();
}

TEST(PcaTest, FullBasisEqualsBatchPca) {
  const RowMatrixXd x = Data(400, 12, 12, 1);
  IncrementalPCA pca;
  for (int i = 0; i < 400; i += 100) pca.PartialFit(x.middleRows(i, 100));
  EXPECT_EQ(pca.n_components(), 12);
  EXPECT_EQ(pca.n_samples_seen(), 400);
  const Eigen::VectorXd expected = BatchVariances(x);
  for (int k = 0; k < 12; ++k) {
    EXPECT_NEAR(pca.explained_variance()(k), expected(k), 1e-8 * expected(0)) << k;
  }
  EXPECT_NEAR(pca.explained_variance_ratio().sum(), 1.0, 1e-9);
  EXPECT_TRUE(pca.mean().isApprox(x.colwise().mean().transpose(), 1e-12));
  // Components are orthonormal, with the largest entry positive.
  const RowMatrixXd v = pca.components();
  EXPECT_TRUE((v * v.transpose()).isApprox(Eigen::MatrixXd::Identity(12, 12), 1e-9));
  for (int k = 0; k < 12; ++k) {
    Eigen::Index arg;
    v.row(k).cwiseAbs().maxCoeff(&arg);
    EXPECT_GT(v(k, arg), 0.0);
  }
  // Lossless round trip.
  EXPECT_TRUE(pca.InverseTransform(pca.Transform(x)).isApprox(x, 1e-10));
}

TEST(PcaTest, WideBatchesGiveOrthonormalComponents) {
  const RowMatrixXd x = Data(60, 300, 5, 2);  // fewer samples than features
  IncrementalPCA pca;
  for (int i = 0; i < 60; i += 20) pca.PartialFit(x.middleRows(i, 20));
  EXPECT_EQ(pca.n_components(), 20);
  const RowMatrixXd v = pca.components();
  EXPECT_TRUE((v * v.transpose()).isApprox(Eigen::MatrixXd::Identity(20, 20), 1e-8));
  // Rank 5 + noise: the first five variances carry nearly everything.
  EXPECT_GT(pca.explained_variance_ratio().head(5).sum(), 0.999);
}

TEST(PcaTest, VarianceTargetSelectsFewestComponents) {
  const RowMatrixXd x = Data(500, 16, 4, 3);
  PcaOptions o;
  o.variance = 0.99;
  IncrementalPCA pca(o);
  pca.PartialFit(x);
  const Eigen::VectorXd& all = pca.all_explained_variance_ratio();
  const int k = pca.n_components();
  EXPECT_GE(all.head(k).sum(), 0.99);
  EXPECT_LT(all.head(k - 1).sum(), 0.99);
  EXPECT_LE(k, 4);
  EXPECT_EQ(pca.basis().rows(), 16);  // the basis keeps every component
}

TEST(PcaTest, FractionOfFeatures) {
  PcaOptions o;
  o.fraction = 0.22;
  IncrementalPCA pca(o);
  pca.PartialFit(Data(100, 64, 64, 4));
  EXPECT_EQ(pca.n_components(), 15);  // ceil(0.22 * 64)
}

TEST(PcaTest, FreezeKeepsTheCount) {
  PcaOptions o;
  o.variance = 0.999;
  IncrementalPCA pca(o);
  EXPECT_THROW(pca.Freeze(), NotFittedError);
  pca.PartialFit(Data(300, 20, 2, 5));
  const int k = pca.n_components();
  pca.Freeze();
  pca.PartialFit(Data(300, 20, 20, 6));
  EXPECT_EQ(pca.n_components(), k);
  EXPECT_EQ(pca.components().rows(), k);
}

TEST(PcaTest, FitMergesASmallLastBatch) {
  const RowMatrixXd x = Data(105, 8, 8, 7);
  PcaOptions o;
  o.n_components = 6;
  IncrementalPCA a(o), b(o);
  a.Fit(x, 50);  // batches 50 and 55 (a last batch of 5 < 6 merges)
  b.PartialFit(x.topRows(50));
  b.PartialFit(x.bottomRows(55));
  EXPECT_TRUE(a.components().isApprox(b.components(), 1e-12));
  EXPECT_EQ(a.n_samples_seen(), 105);
}

TEST(PcaTest, BadInputIsRejected) {
  PcaOptions two;
  two.n_components = 2;
  two.variance = 0.5;
  EXPECT_THROW(IncrementalPCA{two}, std::invalid_argument);
  PcaOptions bad_target;
  bad_target.variance = 1.5;
  EXPECT_THROW(IncrementalPCA{bad_target}, std::invalid_argument);
  PcaOptions count;
  count.n_components = 4;
  IncrementalPCA pca(count);
  EXPECT_THROW(pca.Transform(RowMatrixXd::Zero(2, 3)), NotFittedError);
  EXPECT_THROW(pca.PartialFit(RowMatrixXd::Zero(3, 5)), std::invalid_argument);   // 3 < 4 samples
  EXPECT_THROW(pca.PartialFit(RowMatrixXd::Zero(10, 3)), std::invalid_argument);  // 4 > 3 features
  RowMatrixXd nan = RowMatrixXd::Zero(10, 5);
  nan(2, 1) = std::nan("");
  try {
    pca.PartialFit(nan);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "X: must be finite, got nan at row 2, column 1");
  }
  pca.PartialFit(Data(10, 5, 5, 8));
  EXPECT_THROW(pca.PartialFit(RowMatrixXd::Zero(10, 6)), std::invalid_argument);
  EXPECT_THROW(pca.Transform(RowMatrixXd::Zero(1, 6)), std::invalid_argument);
  EXPECT_THROW(pca.InverseTransform(RowMatrixXd::Zero(1, 5)), std::invalid_argument);
  EXPECT_EQ(pca.Transform(RowMatrixXd::Zero(1, 5)).cols(), 4);
}

TEST(PcaTest, SaveLoadAndCorruptFiles) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "uavrelay_pca_test.pca").string();
  PcaOptions o;
  o.variance = 0.95;
  IncrementalPCA pca(o);
  const RowMatrixXd x = Data(200, 10, 10, 9);
  pca.PartialFit(x);
  pca.Freeze();
  pca.Save(path);
  const IncrementalPCA loaded = IncrementalPCA::Load(path);
  EXPECT_TRUE(loaded.frozen());
  EXPECT_EQ(loaded.n_components(), pca.n_components());
  EXPECT_EQ(loaded.Transform(x), pca.Transform(x));

  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto write = [&](const std::string& b) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << b;
  };
  write(bytes.substr(0, bytes.size() - 9));
  EXPECT_THROW(IncrementalPCA::Load(path), Error);
  std::string flipped = bytes;
  flipped[40] ^= 0x5A;
  write(flipped);
  try {
    IncrementalPCA::Load(path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
  write("not a pca file at all, just text");
  EXPECT_THROW(IncrementalPCA::Load(path), Error);
  std::remove(path.c_str());
  EXPECT_THROW(IncrementalPCA::Load(path), Error);
}

}  // namespace
// Regression, found by tests/fuzz/fuzz_pca_state (the input is
// tests/fuzz/corpus/fuzz_pca_state/crash-mean-beyond-float32.bin): a state
// whose mean held a finite double beyond the float32 range (-3.4e195) loaded,
// and its float copy made every compressed image -inf (Decompress then threw
// std::invalid_argument). Load now rejects it.
TEST(PcaTest, LoadRejectsValuesBeyondTheFloatRange) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "uavrelay_pca_float_range.pca").string();
  PcaOptions o;
  o.n_components = 2;
  IncrementalPCA pca(o);
  pca.Fit(Data(20, 4, 4, 5));
  pca.Save(path);
  // Rewrite the file with mean[0] = -3.4e195 and a correct checksum:
  // header 12, selection 4 + 8, frozen 4, four counters 32, noise 8, count 8.
  std::string body = ReadFileBytes(path);
  body.resize(body.size() - 8);
  const double big = -3.4e195;
  std::memcpy(&body[76], &big, 8);
  WriteFileAtomically(path, WithChecksum(body));
  try {
    IncrementalPCA::Load(path);
    FAIL() << "loaded a mean beyond the float32 range";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("float32"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

// Hardening found reviewing the fuzzed reader: sizes are checked against the
// bytes left before anything is allocated (a 1 MB file with 65536 features
// and a 32768-row basis used to reserve 16 GB for the basis first).
TEST(PcaTest, LoadChecksSizesAgainstTheFileBeforeAllocating) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "uavrelay_pca_sizes.pca").string();
  const std::int64_t f = 1 << 16;
  ByteWriter w("UAVRPCA1", 1);
  w.U32(1);  // n_components selection
  w.F64(1.0);
  w.U32(0);        // not frozen
  w.I64(f);        // n_features
  w.I64(1 << 15);  // n_internal
  w.I64(1);        // n_components
  w.I64(1);        // n_samples_seen
  w.F64(0.0);      // noise variance
  const std::vector<double> zeros(static_cast<std::size_t>(f), 0.0);
  w.F64Array(zeros.data(), zeros.size());  // mean
  w.F64Array(zeros.data(), zeros.size());  // var; no basis follows
  WriteFileAtomically(path, w.Finish());
  try {
    IncrementalPCA::Load(path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("truncated: sizes"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

}  // namespace uavrelay
