#include "uavrelay/replay/replay.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "random_bits.hpp"
#include "uavrelay/env/env.hpp"
#include "uavrelay/error.hpp"

namespace uavrelay {
namespace {

constexpr int kMaxStackDepth = 64;
constexpr int kMaxDim = 1 << 16;
constexpr std::int64_t kMaxFloatsPerSlot = std::int64_t{1} << 24;
constexpr std::int64_t kMaxTotalBytes = std::int64_t{1} << 40;

void RequireRange(const char* field, std::int64_t value, std::int64_t lo, std::int64_t hi) {
  if (value < lo || value > hi) {
    throw std::invalid_argument(std::string(field) + ": must be in [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "], got " + std::to_string(value));
  }
}

// Throws std::invalid_argument naming `what` and the first non-finite
// element of data[0..n) (read with the given row layout).
void RequireFiniteArray(const char* what, const float* data, int rows, int cols, int stride) {
  if (data == nullptr && rows * cols > 0) {
    throw std::invalid_argument(std::string(what) + ": null pointer");
  }
  for (int r = 0; r < rows; ++r) {
    const float* row = data + static_cast<std::ptrdiff_t>(r) * stride;
    for (int c = 0; c < cols; ++c) {
      if (!std::isfinite(row[c])) {
        throw std::invalid_argument(std::string(what) + ": element " +
                                    std::to_string(r * cols + c) + " must be finite, got " +
                                    FormatValue(row[c]));
      }
    }
  }
}

}  // namespace

// ---- options and batch ----------------------------------------------------

void ReplayOptions::Validate() const {
  RequireRange("capacity", capacity, 2, kMaxTotalBytes);
  RequireRange("map_rows", map_rows, 1, kMaxDim);
  RequireRange("frame_cols", frame_cols, 1, kMaxDim);
  RequireRange("stack_depth", stack_depth, 1, kMaxStackDepth);
  RequireRange("vector_size", vector_size, 0, kMaxFloatsPerSlot);
  RequireRange("action_size", action_size, 1, kMaxFloatsPerSlot);
  const std::int64_t floats = std::int64_t{map_rows} * frame_cols;
  if (floats > kMaxFloatsPerSlot) {
    throw std::invalid_argument(
        "map_rows * frame_cols: must be <= " + std::to_string(kMaxFloatsPerSlot) + ", got " +
        std::to_string(floats));
  }
  const std::int64_t slot_bytes = 4 * (floats + vector_size + action_size + 1) + 2;
  if (capacity > kMaxTotalBytes / slot_bytes) {
    throw std::invalid_argument("capacity: " + std::to_string(capacity) + " slots of " +
                                std::to_string(slot_bytes) + " bytes exceed " +
                                std::to_string(kMaxTotalBytes) + " bytes");
  }
}

bool ReplayOptions::operator==(const ReplayOptions& o) const {
  return capacity == o.capacity && map_rows == o.map_rows && frame_cols == o.frame_cols &&
         stack_depth == o.stack_depth && vector_size == o.vector_size &&
         action_size == o.action_size;
}

void ReplayBatch::Resize(int batch, const ReplayOptions& o) {
  size = batch;
  const std::size_t b = static_cast<std::size_t>(batch);
  maps.resize(b * o.map_size());
  next_maps.resize(b * o.map_size());
  vectors.resize(b * o.vector_size);
  next_vectors.resize(b * o.vector_size);
  actions.resize(b * o.action_size);
  rewards.resize(b);
  dones.resize(b);
  weights.resize(b);
  indices.resize(b);
}

// ---- storage ----------------------------------------------------------------

ReplayMemory::ReplayMemory(const ReplayOptions& options) : options_(options) {
  options_.Validate();
  const std::size_t n = static_cast<std::size_t>(options_.capacity);
  frames_.assign(n * options_.frame_size(), 0.0f);
  vectors_.assign(n * options_.vector_size, 0.0f);
  actions_.assign(n * options_.action_size, 0.0f);
  rewards_.assign(n, 0.0f);
  terminal_.assign(n, 0);
  start_.assign(n, 0);
}

void ReplayMemory::AddFirst(const float* frame, const float* vector) {
  const ReplayOptions& o = options_;
  RequireFiniteArray("frame", frame, o.map_rows, o.frame_cols, o.frame_cols);
  RequireFiniteArray("vector", vector, 1, o.vector_size, o.vector_size);
  Write(frame, vector, nullptr, 0.0f, false, true, o.frame_cols);
}

void ReplayMemory::AddFirstObservation(const float* map, const float* vector) {
  const ReplayOptions& o = options_;
  if (map == nullptr) throw std::invalid_argument("map: null pointer");
  const float* newest = map + (o.stack_depth - 1) * o.frame_cols;
  RequireFiniteArray("map (newest frame)", newest, o.map_rows, o.frame_cols, o.map_cols());
  RequireFiniteArray("vector", vector, 1, o.vector_size, o.vector_size);
  Write(newest, vector, nullptr, 0.0f, false, true, o.map_cols());
}

void ReplayMemory::Add(const float* action, float reward, bool terminal, const float* next_frame,
                       const float* next_vector) {
  const ReplayOptions& o = options_;
  RequireOpenEpisode();
  RequireFiniteArray("action", action, 1, o.action_size, o.action_size);
  if (!std::isfinite(reward)) {
    throw std::invalid_argument("reward: must be finite, got " + FormatValue(reward));
  }
  RequireFiniteArray("next_frame", next_frame, o.map_rows, o.frame_cols, o.frame_cols);
  RequireFiniteArray("next_vector", next_vector, 1, o.vector_size, o.vector_size);
  Write(next_frame, next_vector, action, reward, terminal, false, o.frame_cols);
}

void ReplayMemory::AddObservation(const float* action, float reward, bool terminal,
                                  const float* next_map, const float* next_vector) {
  const ReplayOptions& o = options_;
  RequireOpenEpisode();
  if (next_map == nullptr) throw std::invalid_argument("next_map: null pointer");
  const float* newest = next_map + (o.stack_depth - 1) * o.frame_cols;
  RequireFiniteArray("action", action, 1, o.action_size, o.action_size);
  if (!std::isfinite(reward)) {
    throw std::invalid_argument("reward: must be finite, got " + FormatValue(reward));
  }
  RequireFiniteArray("next_map (newest frame)", newest, o.map_rows, o.frame_cols, o.map_cols());
  RequireFiniteArray("next_vector", next_vector, 1, o.vector_size, o.vector_size);
  Write(newest, next_vector, action, reward, terminal, false, o.map_cols());
}

void ReplayMemory::RequireShape(const Observation& obs, const char* name) const {
  const ReplayOptions& o = options_;
  if (obs.map.rows() != o.map_rows || obs.map.cols() != o.map_cols()) {
    throw std::invalid_argument(std::string(name) + ".map: shape " +
                                std::to_string(obs.map.rows()) + " x " +
                                std::to_string(obs.map.cols()) + ", expected " +
                                std::to_string(o.map_rows) + " x " + std::to_string(o.map_cols()));
  }
  if (obs.vector.size() != static_cast<std::size_t>(o.vector_size)) {
    throw std::invalid_argument(std::string(name) + ".vector: size " +
                                std::to_string(obs.vector.size()) + ", expected " +
                                std::to_string(o.vector_size));
  }
}

void ReplayMemory::AddFirst(const Observation& first) {
  RequireShape(first, "observation");
  AddFirstObservation(first.map.data(), first.vector.data());
}

void ReplayMemory::Add(const float* action, float reward, bool terminal, const Observation& next) {
  RequireOpenEpisode();
  RequireShape(next, "next observation");
  AddObservation(action, reward, terminal, next.map.data(), next.vector.data());
}

void ReplayMemory::RequireOpenEpisode() const {
  if (!can_add_) {
    throw std::logic_error(written_ == 0
                               ? "ReplayMemory::Add: no episode is open; call AddFirst with the "
                                 "reset observation first"
                               : "ReplayMemory::Add: the last step was terminal; call AddFirst "
                                 "to start the next episode");
  }
}

void ReplayMemory::Write(const float* frame, const float* vector, const float* action, float reward,
                         bool terminal, bool start, int frame_stride) {
  const ReplayOptions& o = options_;
  const std::int64_t slot = SlotOf(written_);
  if (held_ == o.capacity) {
    if (!start_[slot]) --non_start_;
  } else {
    ++held_;
  }
  float* dst = frames_.data() + slot * o.frame_size();
  for (int r = 0; r < o.map_rows; ++r) {
    std::memcpy(dst + r * o.frame_cols, frame + static_cast<std::ptrdiff_t>(r) * frame_stride,
                sizeof(float) * o.frame_cols);
  }
  if (o.vector_size > 0) {
    std::memcpy(vectors_.data() + slot * o.vector_size, vector, sizeof(float) * o.vector_size);
  }
  float* act = actions_.data() + slot * o.action_size;
  if (action != nullptr) {
    std::memcpy(act, action, sizeof(float) * o.action_size);
  } else {
    std::fill(act, act + o.action_size, 0.0f);
  }
  rewards_[slot] = reward;
  terminal_[slot] = terminal ? 1 : 0;
  start_[slot] = start ? 1 : 0;
  if (!start) ++non_start_;
  ++written_;
  can_add_ = start || !terminal;
  AfterWrite(written_ - 1);
}

// ---- indices and stacks -------------------------------------------------------

bool ReplayMemory::IsSampleable(std::int64_t a) const {
  const std::int64_t lo = oldest();
  if (a < lo || a >= written_ || start_[SlotOf(a)]) return false;
  for (int k = 1; k <= options_.stack_depth; ++k) {
    const std::int64_t b = a - k;
    if (b < lo) return false;
    if (start_[SlotOf(b)]) return true;
  }
  return true;
}

std::int64_t ReplayMemory::size() const {
  // Only the stack_depth oldest slots can have lost part of their history.
  const std::int64_t lo = oldest();
  const std::int64_t hi = std::min(lo + options_.stack_depth, written_);
  std::int64_t lost = 0;
  for (std::int64_t a = lo; a < hi; ++a) {
    if (!start_[SlotOf(a)] && !IsSampleable(a)) ++lost;
  }
  return non_start_ - lost;
}

std::int64_t ReplayMemory::AbsoluteOf(std::int64_t slot) const {
  const std::int64_t lo = oldest();
  const std::int64_t cap = options_.capacity;
  return lo + ((slot - SlotOf(lo)) % cap + cap) % cap;
}

void ReplayMemory::StackSources(std::int64_t o, std::int64_t* src) const {
  const int d = options_.stack_depth;
  src[d - 1] = o;
  for (int p = d - 2; p >= 0; --p) {
    const std::int64_t next = src[p + 1];
    src[p] = start_[SlotOf(next)] ? next : next - 1;
  }
}

void ReplayMemory::CopyStack(const std::int64_t* src, float* dst) const {
  const ReplayOptions& o = options_;
  const int d = o.stack_depth, fc = o.frame_cols, rows = o.map_rows;
  const float* frames[kMaxStackDepth];
  for (int p = 0; p < d; ++p) {
    frames[p] = frames_.data() + SlotOf(src[p]) * o.frame_size();
  }
  // Row by row, so the destination is written in order; frame rows are
  // short (k floats), a plain loop beats a memcpy call per row.
  for (int r = 0; r < rows; ++r) {
    for (int p = 0; p < d; ++p) {
      const float* from = frames[p] + r * fc;
      for (int c = 0; c < fc; ++c) dst[c] = from[c];
      dst += fc;
    }
  }
}

void ReplayMemory::Gather(std::int64_t a, int b, ReplayBatch& out) const {
  const ReplayOptions& o = options_;
  std::int64_t src[kMaxStackDepth];
  StackSources(a - 1, src);
  CopyStack(src, out.maps.data() + static_cast<std::size_t>(b) * o.map_size());
  StackSources(a, src);
  CopyStack(src, out.next_maps.data() + static_cast<std::size_t>(b) * o.map_size());
  const std::int64_t s = SlotOf(a - 1), n = SlotOf(a);
  if (o.vector_size > 0) {
    std::memcpy(out.vectors.data() + static_cast<std::size_t>(b) * o.vector_size,
                vectors_.data() + s * o.vector_size, sizeof(float) * o.vector_size);
    std::memcpy(out.next_vectors.data() + static_cast<std::size_t>(b) * o.vector_size,
                vectors_.data() + n * o.vector_size, sizeof(float) * o.vector_size);
  }
  std::memcpy(out.actions.data() + static_cast<std::size_t>(b) * o.action_size,
              actions_.data() + n * o.action_size, sizeof(float) * o.action_size);
  out.rewards[b] = rewards_[n];
  out.dones[b] = terminal_[n] ? 1.0f : 0.0f;
  out.indices[b] = a;
}

// ---- sampling -------------------------------------------------------------------

std::int64_t ReplayMemory::CheckBatch(int batch) const {
  const std::int64_t n = size();
  if (n == 0) {
    throw std::logic_error("ReplayMemory::Sample: the memory holds no transition to sample");
  }
  if (batch < 1 || batch > n) {
    throw std::invalid_argument("batch: must be in [1, size() = " + std::to_string(n) + "], got " +
                                std::to_string(batch));
  }
  return n;
}

void ReplayMemory::Sample(int batch, std::mt19937_64& rng, ReplayBatch& out) {
  CheckBatch(batch);
  out.Resize(batch, options_);
  const std::int64_t lo = oldest();
  for (int b = 0; b < batch; ++b) {
    std::int64_t a;
    do {  // rejection keeps the draw uniform over sampleable transitions
      a = lo +
          static_cast<std::int64_t>(internal::UniformIndex(rng, static_cast<std::uint64_t>(held_)));
    } while (!IsSampleable(a));
    Gather(a, b, out);
    out.weights[b] = 1.0f;
  }
}

bool ReplayMemory::CheckIndex(std::int64_t a) const {
  if (a < 0 || a >= written_) {
    throw std::out_of_range("index: must be in [0, steps_written() = " + std::to_string(written_) +
                            "), got " + std::to_string(a));
  }
  if (a < oldest()) return false;  // overwritten since it was sampled
  if (start_[SlotOf(a)]) {
    throw std::invalid_argument("index " + std::to_string(a) +
                                ": an episode start, not a transition");
  }
  return IsSampleable(a);  // false: its history was overwritten
}

void ReplayMemory::UpdatePriorities(const std::int64_t* indices, const float* td_errors,
                                    std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    CheckIndex(indices[i]);
    if (!std::isfinite(td_errors[i])) {
      throw std::invalid_argument("td_errors[" + std::to_string(i) + "]: must be finite, got " +
                                  FormatValue(td_errors[i]));
    }
  }
}

void ReplayMemory::UpdatePriorities(const std::vector<std::int64_t>& indices,
                                    const std::vector<float>& td_errors) {
  if (indices.size() != td_errors.size()) {
    throw std::invalid_argument("td_errors: size " + std::to_string(td_errors.size()) +
                                " differs from indices size " + std::to_string(indices.size()));
  }
  UpdatePriorities(indices.data(), td_errors.data(), indices.size());
}

// ---- sizes ----------------------------------------------------------------------

std::size_t ReplayMemory::BytesPerTransition() const { return options_.bytes_per_slot(); }

std::size_t ReplayMemory::NaiveBytesPerTransition() const {
  const ReplayOptions& o = options_;
  return 2 * sizeof(float) * (o.map_size() + o.vector_size) + sizeof(float) * (o.action_size + 1) +
         sizeof(std::uint8_t);
}

}  // namespace uavrelay
