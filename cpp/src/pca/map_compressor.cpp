#include "uavrelay/pca/map_compressor.hpp"

#include <cblas.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "pca/pca_state.hpp"
#include "uavrelay/error.hpp"
#include "uavrelay/io/file.hpp"

namespace uavrelay {
namespace {

constexpr char kCompressorMagic[8] = {'U', 'A', 'V', 'R', 'M', 'C', '0', '1'};
constexpr std::uint32_t kCompressorVersion = 1;
constexpr int kMaxGrid = 4096;  // G^2 features must fit an int

std::string Shape(Eigen::Index rows, Eigen::Index cols) {
  return std::to_string(rows) + " x " + std::to_string(cols);
}

// Throws std::invalid_argument("<name>: must be finite, got nan at (r, c)").
void RequireFiniteImage(const Eigen::Ref<const RowMatrixXf>& m, const char* name) {
  if (m.allFinite()) return;
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) {
      if (!std::isfinite(m(r, c))) {
        throw std::invalid_argument(std::string(name) + ": must be finite, got " +
                                    FormatValue(m(r, c)) + " at (" + std::to_string(r) + ", " +
                                    std::to_string(c) + ")");
      }
    }
  }
}

}  // namespace

CompressionMode ParseCompressionMode(const std::string& name) {
  if (name == "rows") return CompressionMode::kRows;
  if (name == "maps") return CompressionMode::kMaps;
  throw std::invalid_argument("mode: must be \"rows\" or \"maps\", got \"" + name + "\"");
}

const char* CompressionModeName(CompressionMode mode) {
  return mode == CompressionMode::kRows ? "rows" : "maps";
}

void MapCompressorOptions::Validate() const {
  if (mode != CompressionMode::kRows && mode != CompressionMode::kMaps) {
    throw std::invalid_argument("mode: unknown value " + std::to_string(static_cast<int>(mode)));
  }
  pca.Validate();
  // Upper bounds as for env.pca in config.cpp: a stack of 10^9 maps is a
  // typo, not a plan (it was std::bad_alloc).
  if (stack_depth < 1) {
    throw std::invalid_argument("stack_depth: must be >= 1, got " + std::to_string(stack_depth));
  }
  if (stack_depth > 64) {
    throw std::invalid_argument("stack_depth: must be <= 64, got " + std::to_string(stack_depth));
  }
  if (fit_batch_maps < 1) {
    throw std::invalid_argument("fit_batch_maps: must be >= 1, got " +
                                std::to_string(fit_batch_maps));
  }
  if (fit_batch_maps > 10000000) {
    throw std::invalid_argument("fit_batch_maps: must be <= 10000000, got " +
                                std::to_string(fit_batch_maps));
  }
}

MapCompressor::MapCompressor(int grid, MapCompressorOptions options)
    : grid_(grid), options_(std::move(options)), pca_(options_.pca) {
  if (grid < 2 || grid > kMaxGrid) {
    throw std::invalid_argument("grid: must be in [2, " + std::to_string(kMaxGrid) + "], got " +
                                std::to_string(grid));
  }
  options_.Validate();
  if (options_.pca.n_components && *options_.pca.n_components > features()) {
    throw std::invalid_argument("n_components: " + std::to_string(*options_.pca.n_components) +
                                " exceeds the " + std::to_string(features()) + " features of a " +
                                Shape(grid, grid) + " map in " +
                                CompressionModeName(options_.mode) + " mode");
  }
  if (options_.mode == CompressionMode::kMaps) {
    // Every partial fit of Observe sees fit_batch_maps samples; a fixed
    // count needs at least as many, and the first fit needs two.
    int needed = 2;
    std::string why = "a first fit needs 2 samples";
    if (options_.pca.n_components && *options_.pca.n_components > needed) {
      needed = *options_.pca.n_components;
      why = "n_components " + std::to_string(needed) + " needs " + std::to_string(needed) +
            " samples per fit";
    } else if (options_.pca.fraction) {
      const int k = static_cast<int>(std::ceil(*options_.pca.fraction * features() - 1e-9));
      if (k > needed) {
        needed = k;
        why = "fraction " + FormatValue(*options_.pca.fraction) + " keeps " + std::to_string(k) +
              " components, which need as many samples "
              "per fit";
      }
    }
    if (options_.fit_batch_maps < needed) {
      throw std::invalid_argument("fit_batch_maps: must be >= " + std::to_string(needed) +
                                  " in maps mode (one sample per map; " + why + "), got " +
                                  std::to_string(options_.fit_batch_maps));
    }
  }
  history_raw_.assign(options_.stack_depth, RowMatrixXf(grid_, grid_));
  scratch_.resize(grid_, grid_);
}

int MapCompressor::samples_per_map() const {
  return options_.mode == CompressionMode::kRows ? grid_ : 1;
}

int MapCompressor::features() const {
  return options_.mode == CompressionMode::kRows ? grid_ : grid_ * grid_;
}

void MapCompressor::RequireFitted(const char* what) const {
  if (!fitted()) {
    throw NotFittedError(std::string("MapCompressor.") + what +
                         ": not fitted yet; call fit_batch or observe first");
  }
}

void MapCompressor::RequireMap(const Eigen::Ref<const RowMatrixXf>& map, const char* name) const {
  if (map.rows() != grid_ || map.cols() != grid_) {
    throw std::invalid_argument(std::string(name) + ": expected " + Shape(grid_, grid_) + ", got " +
                                Shape(map.rows(), map.cols()));
  }
  RequireFiniteImage(map, name);
}

std::pair<int, int> MapCompressor::image_shape() const {
  RequireFitted("image_shape");
  return {grid_, image_cols_};
}

std::pair<int, int> MapCompressor::stack_shape() const {
  RequireFitted("stack_shape");
  return {grid_, options_.stack_depth * image_cols_};
}

// ---- fitting ----------------------------------------------------------------

void MapCompressor::MapToSamples(const Eigen::Ref<const RowMatrixXf>& map, RowMatrixXd& samples,
                                 int first) const {
  if (options_.mode == CompressionMode::kRows) {
    samples.middleRows(first, grid_) = map.cast<double>();
  } else {
    for (int r = 0; r < grid_; ++r) {
      samples.block(first, static_cast<Eigen::Index>(r) * grid_, 1, grid_) =
          map.row(r).cast<double>();
    }
  }
}

void MapCompressor::PartialFit(const Eigen::Ref<const RowMatrixXd>& samples) {
  pca_.PartialFit(samples);
  const int k = pca_.n_components();
  image_cols_ = options_.mode == CompressionMode::kRows ? k : (k + grid_ - 1) / grid_;
  scores_.resize(k);
  RebuildStack();
}

bool MapCompressor::Observe(const Eigen::Ref<const RowMatrixXf>& map) {
  RequireMap(map, "map");
  // A full buffer means the last fit threw; retry it before collecting more.
  bool fitted_now = false;
  if (pending_count_ == options_.fit_batch_maps) fitted_now = FlushPending();
  const int spm = samples_per_map();
  const Eigen::Index needed = static_cast<Eigen::Index>(pending_count_ + 1) * spm;
  if (pending_.rows() < needed) {
    // Grow geometrically up to the batch, so that a large fit_batch_maps
    // allocates as maps arrive instead of fit_batch_maps * G^2 doubles up
    // front (std::bad_alloc on the first map).
    const Eigen::Index full = static_cast<Eigen::Index>(options_.fit_batch_maps) * spm;
    pending_.conservativeResize(std::min(full, std::max(needed, 2 * pending_.rows())), features());
  }
  MapToSamples(map, pending_, pending_count_ * spm);
  ++pending_count_;
  if (pending_count_ < options_.fit_batch_maps) return fitted_now;
  return FlushPending();
}

bool MapCompressor::FlushPending() {
  if (pending_count_ == 0) return false;
  // The pending maps stay pending when the fit throws.
  PartialFit(pending_.topRows(static_cast<Eigen::Index>(pending_count_) * samples_per_map()));
  pending_count_ = 0;
  return true;
}

void MapCompressor::FitBatch(const std::vector<RowMatrixXf>& maps) {
  if (maps.empty()) {
    throw std::invalid_argument("maps: must hold at least one map, got 0");
  }
  for (std::size_t i = 0; i < maps.size(); ++i) {
    RequireMap(maps[i], ("maps[" + std::to_string(i) + "]").c_str());
  }
  const int spm = samples_per_map();
  RowMatrixXd samples(static_cast<Eigen::Index>(maps.size()) * spm, features());
  for (std::size_t i = 0; i < maps.size(); ++i) {
    MapToSamples(maps[i], samples, static_cast<int>(i) * spm);
  }
  PartialFit(samples);
}

// ---- compression ------------------------------------------------------------

// The products call OpenBLAS directly: it runs these small products on the
// calling thread with its AVX kernels, where Eigen's OpenMP-parallel GEMM
// (enabled by the library's OpenMP flag) spent 10-20x longer on thread
// hand-offs than on arithmetic for a 64 x 64 map.
void MapCompressor::CompressInto(const Eigen::Ref<const RowMatrixXf>& map, RowMatrixXf& scratch,
                                 Eigen::VectorXf& scores, Eigen::Ref<RowMatrixXf> out) const {
  const RowMatrixXf& components = pca_.components_f();  // k x features
  const Eigen::VectorXf& mean = pca_.mean_f();
  const int g = grid_;
  const int k = static_cast<int>(components.rows());
  if (options_.mode == CompressionMode::kRows) {
    // Rows are samples: (map - 1 mean^T) V_k^T, G x k.
    scratch.noalias() = map.rowwise() - mean.transpose();
    cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, g, k, g, 1.0f, scratch.data(), g,
                components.data(), g, 0.0f, out.data(), static_cast<int>(out.outerStride()));
    return;
  }
  // One sample of G^2 features: scores V_k (x - mean), laid out column by
  // column (score s at row s % G, column s / G), zero-padded.
  scratch.noalias() = map - Eigen::Map<const RowMatrixXf>(mean.data(), g, g);
  cblas_sgemv(CblasRowMajor, CblasNoTrans, k, g * g, 1.0f, components.data(), g * g, scratch.data(),
              1, 0.0f, scores.data(), 1);
  out.setZero();
  for (int s = 0; s < k; ++s) out(s % g, s / g) = scores(s);
}

RowMatrixXf MapCompressor::Compress(const Eigen::Ref<const RowMatrixXf>& map) const {
  RequireFitted("compress");
  RequireMap(map, "map");
  RowMatrixXf out(grid_, image_cols_);
  RowMatrixXf scratch(grid_, grid_);
  Eigen::VectorXf scores(pca_.n_components());
  CompressInto(map, scratch, scores, out);
  return out;
}

RowMatrixXf MapCompressor::Decompress(const Eigen::Ref<const RowMatrixXf>& image) const {
  RequireFitted("decompress");
  if (image.rows() != grid_ || image.cols() != image_cols_) {
    throw std::invalid_argument("image: expected " + Shape(grid_, image_cols_) + ", got " +
                                Shape(image.rows(), image.cols()));
  }
  RequireFiniteImage(image, "image");
  const RowMatrixXf& components = pca_.components_f();
  const Eigen::VectorXf& mean = pca_.mean_f();
  const int g = grid_;
  const int k = static_cast<int>(components.rows());
  RowMatrixXf out(g, g);
  if (options_.mode == CompressionMode::kRows) {
    // image V_k + 1 mean^T.
    out.rowwise() = mean.transpose();
    cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, g, g, k, 1.0f, image.data(),
                static_cast<int>(image.outerStride()), components.data(), g, 1.0f, out.data(), g);
    return out;
  }
  Eigen::VectorXf scores(k);
  for (int s = 0; s < k; ++s) scores(s) = image(s % g, s / g);
  Eigen::Map<Eigen::VectorXf>(out.data(), out.size()) = mean;
  cblas_sgemv(CblasRowMajor, CblasTrans, k, g * g, 1.0f, components.data(), g * g, scores.data(), 1,
              1.0f, out.data(), 1);
  return out;
}

// ---- history ----------------------------------------------------------------

void MapCompressor::ResetHistory() {
  history_filled_ = false;
  history_head_ = 0;
  stack_.resize(0, 0);
}

const RowMatrixXf& MapCompressor::Push(const Eigen::Ref<const RowMatrixXf>& map) {
  RequireFitted("push");
  RequireMap(map, "map");
  const int depth = options_.stack_depth;
  const int w = image_cols_;
  if (!history_filled_) {
    // First map after a reset: every slot holds it.
    for (RowMatrixXf& slot : history_raw_) slot = map;
    history_head_ = 0;
    history_filled_ = true;
    stack_.resize(grid_, static_cast<Eigen::Index>(depth) * w);
    CompressInto(map, scratch_, scores_, stack_.rightCols(w));
    for (int i = 0; i + 1 < depth; ++i) {
      stack_.middleCols(static_cast<Eigen::Index>(i) * w, w) = stack_.rightCols(w);
    }
    return stack_;
  }
  // The oldest slot takes the new map; the images shift left by one.
  history_raw_[history_head_] = map;
  history_head_ = (history_head_ + 1) % depth;
  if (depth > 1) {
    const std::size_t keep = static_cast<std::size_t>(depth - 1) * w;
    for (int r = 0; r < grid_; ++r) {
      float* row = stack_.row(r).data();
      std::memmove(row, row + w, keep * sizeof(float));
    }
  }
  CompressInto(map, scratch_, scores_, stack_.rightCols(w));
  return stack_;
}

void MapCompressor::RebuildStack() {
  if (!history_filled_) {
    stack_.resize(0, 0);
    return;
  }
  const int depth = options_.stack_depth;
  const int w = image_cols_;
  stack_.resize(grid_, static_cast<Eigen::Index>(depth) * w);
  for (int i = 0; i < depth; ++i) {
    CompressInto(history_raw_[(history_head_ + i) % depth], scratch_, scores_,
                 stack_.middleCols(static_cast<Eigen::Index>(i) * w, w));
  }
}

// ---- files ------------------------------------------------------------------

void MapCompressor::WriteFields(ByteWriter& out, bool with_pending) const {
  out.U32(static_cast<std::uint32_t>(grid_));
  out.U32(options_.mode == CompressionMode::kRows ? 0 : 1);
  out.U32(static_cast<std::uint32_t>(options_.stack_depth));
  out.U32(static_cast<std::uint32_t>(options_.fit_batch_maps));
  if (with_pending) {
    const std::size_t n = static_cast<std::size_t>(pending_count_) * samples_per_map() * features();
    out.U32(static_cast<std::uint32_t>(pending_count_));
    out.F64Array(pending_.data(), n);
  }
  PcaStateIo::Write(pca_, out);  // last: its reader checks the end
}

void MapCompressor::Save(const std::string& path) const {
  ByteWriter out(kCompressorMagic, kCompressorVersion);
  WriteFields(out, /*with_pending=*/false);
  WriteFileAtomically(path, out.Finish());
}

void MapCompressor::WriteState(ByteWriter& out) const { WriteFields(out, /*with_pending=*/true); }

MapCompressor MapCompressor::Load(const std::string& path) {
  ByteReader in(ReadFileBytes(path), kCompressorMagic, kCompressorVersion, path);
  return ReadFields(in, /*with_pending=*/false);
}

MapCompressor MapCompressor::ReadState(ByteReader& in) {
  return ReadFields(in, /*with_pending=*/true);
}

MapCompressor MapCompressor::ReadFields(ByteReader& in, bool with_pending) {
  const std::uint32_t grid = in.U32("grid");
  const std::uint32_t mode = in.U32("mode");
  const std::uint32_t depth = in.U32("stack_depth");
  const std::uint32_t batch = in.U32("fit_batch_maps");
  if (grid < 2 || grid > static_cast<std::uint32_t>(kMaxGrid)) {
    in.Fail("bad grid " + std::to_string(grid));
  }
  if (mode > 1) in.Fail("bad mode " + std::to_string(mode));
  if (depth < 1 || depth > (1u << 16)) {
    in.Fail("bad stack_depth " + std::to_string(depth));
  }
  if (batch < 1 || batch > (1u << 24)) {
    in.Fail("bad fit_batch_maps " + std::to_string(batch));
  }
  std::uint32_t pending_maps = 0;
  std::vector<double> pending;
  if (with_pending) {
    pending_maps = in.U32("pending maps");
    if (pending_maps >= batch) in.Fail("bad pending count " + std::to_string(pending_maps));
    const std::size_t per_map = static_cast<std::size_t>(grid) * grid;
    // Check the length before allocating (pending_maps * G^2 doubles).
    if (pending_maps * per_map > in.remaining() / sizeof(double)) {
      in.Fail("truncated at field pending maps (" + std::to_string(pending_maps) + " maps of " +
              Shape(grid, grid) + ")");
    }
    pending.resize(pending_maps * per_map);
    in.F64Array(pending.data(), pending.size(), "pending maps");
  }
  IncrementalPCA pca = PcaStateIo::Read(in);  // checks the end of the state
  MapCompressorOptions options;
  options.mode = mode == 0 ? CompressionMode::kRows : CompressionMode::kMaps;
  options.pca = pca.options();
  options.stack_depth = static_cast<int>(depth);
  options.fit_batch_maps = static_cast<int>(batch);
  std::optional<MapCompressor> out;
  try {
    out.emplace(static_cast<int>(grid), options);
  } catch (const std::invalid_argument& e) {
    in.Fail(std::string("bad options: ") + e.what());
  }
  if (pca.fitted() && pca.n_features() != out->features()) {
    in.Fail("the PCA has " + std::to_string(pca.n_features()) + " features, a " +
            Shape(grid, grid) + " map has " + std::to_string(out->features()) + " in " +
            CompressionModeName(options.mode) + " mode");
  }
  out->pca_ = std::move(pca);
  if (pending_maps > 0) {
    const int spm = out->samples_per_map();
    out->pending_.resize(static_cast<Eigen::Index>(pending_maps) * spm, out->features());
    std::copy(pending.begin(), pending.end(), out->pending_.data());
    out->pending_count_ = static_cast<int>(pending_maps);
  }
  if (out->fitted()) {
    const int k = out->pca_.n_components();
    out->image_cols_ =
        out->options_.mode == CompressionMode::kRows ? k : (k + out->grid_ - 1) / out->grid_;
    out->scores_.resize(k);
  }
  return std::move(*out);
}

}  // namespace uavrelay
