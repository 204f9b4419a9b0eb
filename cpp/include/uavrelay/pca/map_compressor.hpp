// Coverage-map compression with incremental PCA, and the E-TD3 map stack
// (paper section III, Fig. 3, Fig. 5, Algorithm 1 step 1).
//
// Modes:
//   kRows  a G x G map is G samples (its rows) of G features; the compressed
//          image is the G x k matrix of scores (paper: k ~ 22% of G).
//   kMaps  each map is one sample of G^2 features; its k scores are laid out
//          column by column in a G x ceil(k / G) image, zero-padded, so the
//          convolutions of Table 1 still apply.
// Compress maps a map (dBm) to its image; Decompress reconstructs the map in
// dBm from an image. Push compresses a map, appends it to a history of the
// last stack_depth images, and returns them concatenated side by side,
// oldest on the left and the current map on the right
// ([C_t-3 | C_t-2 | C_t-1 | C_t] for the default depth 4, the E-TD3 input;
// G x depth * W). After ResetHistory the first Push fills every slot with the
// first map. When the basis changes (a partial fit), the history is
// recompressed from the raw maps it keeps, so a stack never mixes bases.
//
// Fit strategy of Algorithm 1: Observe collects maps seen while acting and
// runs a partial fit every fit_batch_maps maps (100 by default); FitBatch
// fits a given batch at once (for the warm-up on maps from random positions
// before training). Freeze fixes the component count, hence the image shape,
// once an agent's networks depend on it.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "uavrelay/io/byte_stream.hpp"
#include "uavrelay/pca/pca.hpp"

namespace uavrelay {

enum class CompressionMode { kRows, kMaps };

// "rows" or "maps"; throws std::invalid_argument naming `mode` otherwise.
CompressionMode ParseCompressionMode(const std::string& name);
const char* CompressionModeName(CompressionMode mode);

struct MapCompressorOptions {
  CompressionMode mode = CompressionMode::kRows;
  PcaOptions pca = [] {
    PcaOptions o;
    o.variance = 0.995;  // the paper's 99.5%
    return o;
  }();
  int stack_depth = 4;       // current + 3 previous (>= 1)
  int fit_batch_maps = 100;  // maps per partial fit in Observe (>= 1)

  // Throws std::invalid_argument naming the field and value.
  void Validate() const;
};

class MapCompressor {
 public:
  // grid: cells per side G of the maps (>= 2).
  MapCompressor(int grid, MapCompressorOptions options = {});

  int grid() const { return grid_; }
  const MapCompressorOptions& options() const { return options_; }
  const IncrementalPCA& pca() const { return pca_; }
  bool fitted() const { return pca_.fitted(); }

  // Samples and features one map contributes in this mode.
  int samples_per_map() const;
  int features() const;

  // (rows, cols) of one compressed image and of the stack; throw
  // NotFittedError (a std::logic_error) before the first fit, as Compress,
  // Decompress and Push do.
  std::pair<int, int> image_shape() const;
  std::pair<int, int> stack_shape() const;

  // Collects a G x G map (row-major, dBm); partial-fits when fit_batch_maps
  // maps are pending. Returns true when it fitted.
  bool Observe(const Eigen::Ref<const RowMatrixXf>& map);
  // Partial-fits the pending maps now (no-op when none). Returns true when
  // it fitted.
  bool FlushPending();
  int pending() const { return pending_count_; }
  // Partial-fits a batch of maps at once (each G x G).
  void FitBatch(const std::vector<RowMatrixXf>& maps);

  RowMatrixXf Compress(const Eigen::Ref<const RowMatrixXf>& map) const;
  RowMatrixXf Decompress(const Eigen::Ref<const RowMatrixXf>& image) const;

  void ResetHistory();
  // Compresses map into the history and returns the stack (see above).
  const RowMatrixXf& Push(const Eigen::Ref<const RowMatrixXf>& map);
  // The last stack Push returned (recompressed after a basis change);
  // empty (0 x 0) after ResetHistory until the next Push.
  const RowMatrixXf& stack() const { return stack_; }

  void Freeze() { pca_.Freeze(); }

  // Options and PCA state in one versioned file (magic "UAVRMC01", version
  // 1; atomic write); pending maps and the history are not saved. Load
  // throws uavrelay::Error naming the path for bad files.
  void Save(const std::string& path) const;
  static MapCompressor Load(const std::string& path);

  // The state for checkpoints: what Save writes plus the maps collected by
  // Observe and not fitted yet (the history is not kept: ResetHistory
  // after reading). Errors as Load.
  void WriteState(ByteWriter& out) const;
  static MapCompressor ReadState(ByteReader& in);

 private:
  void WriteFields(ByteWriter& out, bool with_pending) const;
  static MapCompressor ReadFields(ByteReader& in, bool with_pending);
  void RequireFitted(const char* what) const;
  void RequireMap(const Eigen::Ref<const RowMatrixXf>& map, const char* name) const;
  // Writes the image of a validated map into `out` (image_shape()), using
  // `scratch` (G x G) and `scores` (maps mode) as work space.
  void CompressInto(const Eigen::Ref<const RowMatrixXf>& map, RowMatrixXf& scratch,
                    Eigen::VectorXf& scores, Eigen::Ref<RowMatrixXf> out) const;
  // Copies a validated map into rows [first, first + samples_per_map()) of
  // a PCA sample matrix.
  void MapToSamples(const Eigen::Ref<const RowMatrixXf>& map, RowMatrixXd& samples,
                    int first) const;
  // Partial-fits samples (rows mode: maps' rows; maps mode: flattened maps)
  // and recompresses the history with the new basis.
  void PartialFit(const Eigen::Ref<const RowMatrixXd>& samples);
  void RebuildStack();

  int grid_;
  MapCompressorOptions options_;
  IncrementalPCA pca_;
  // Maps collected by Observe, already laid out as PCA samples (grown as
  // maps arrive, up to fit_batch_maps * G^2 doubles).
  RowMatrixXd pending_;
  int pending_count_ = 0;
  // Ring buffer of the last stack_depth raw maps; slot history_head_ holds
  // the oldest. Empty (history_filled_ false) after ResetHistory.
  std::vector<RowMatrixXf> history_raw_;
  int history_head_ = 0;
  bool history_filled_ = false;
  int image_cols_ = 0;      // W of the current basis (0 before any fit)
  RowMatrixXf stack_;       // G x stack_depth * W, oldest image on the left
  RowMatrixXf scratch_;     // G x G work space of Push
  Eigen::VectorXf scores_;  // maps-mode work space of Push
};

}  // namespace uavrelay
