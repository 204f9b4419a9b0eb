// Uniform experience replay with frame-deduplicated storage (to store
// each compressed frame once per environment step and rebuild stacks and
// next states by index).
//
// The environment's observation is {map image, vector}: the map is the
// stack of the last `stack_depth` frames side by side, oldest on the left
// (map_rows x stack_depth * frame_cols; MapCompressor::Push), or the single
// raw or compressed map when stack_depth is 1. Instead of storing s and s'
// (two full stacks) per transition, the memory keeps one ring of slots, one
// per stored observation:
//     frame       map_rows x frame_cols float32, the observation's newest frame
//     vector      vector_size float32
//     action      action_size float32 \  of the transition that led to
//     reward      float32              }  this observation (unused in an
//     terminal    uint8                /  episode-start slot)
//     start       uint8, 1 for an episode's first (reset) observation
// AddFirst writes an episode-start slot; Add writes the next observation
// with the action, reward and terminal flag of the step. The transition of a
// non-start slot a is (s_{a-1}, action_a, reward_a, terminal_a, s_a), and the
// stack of observation o holds frames o - stack_depth + 1 .. o, where frames
// before the episode's first observation are replaced by that first frame:
// the same fill MapCompressor gives after ResetHistory (after a reset its
// first Push fills every slot with the first map).
//
// PCA basis: a stored frame keeps the basis it was compressed with. With
// env.pca.fit_while_acting the environment recompresses its own history after
// each partial fit, so for the stack_depth - 1 steps after a refit a rebuilt
// stack mixes frames of the old and new basis where the environment's stack
// did not (the naive layout would have stored the environment's stacks).
// With a frozen basis the rebuilt maps equal the environment's exactly
// (tests/cpp/replay/replay_env_test.cpp).
//
// terminal is true only for a true terminal state (the TD target does not
// bootstrap); a time-limit truncation is not terminal: end the episode by
// calling AddFirst for the next one. After a terminal Add, the next call must
// be AddFirst (std::logic_error otherwise).
//
// Capacity counts slots (stored observations): every AddFirst and Add uses
// one, so a full memory holds capacity minus (episode starts in it) minus
// (at most stack_depth) transitions. When full, the oldest slot is
// overwritten; a transition whose s stack needs a frame that is gone (up to
// stack_depth frames back, within its episode) is no longer sampled.
//
// Indices: each slot has an absolute step number (0, 1, ... over the
// memory's life); Sample returns the absolute numbers of the sampled
// transitions' slots, so an index outlives the slot it named and
// UpdatePriorities can tell a transition overwritten since sampling.
//
// Randomness: the caller owns the std::mt19937_64 (checkpointed with the
// rest of the run); draws use its raw 64-bit outputs only, so a seed gives
// the same batches with any standard library. Not thread-safe.
//
// Serialisation: Save/Load write and read the whole state (options, ring
// position, counters, contents of the slots in use) through the internal
// ByteWriter/ByteReader (io/byte_stream.hpp), for checkpoints.
#pragma once

#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include "uavrelay/io/byte_stream.hpp"

namespace uavrelay {
struct Observation;  // env/env.hpp
}  // namespace uavrelay

namespace uavrelay {

struct ReplayOptions {
  std::int64_t capacity = 100000;  // slots (stored observations), >= 2
  int map_rows = 16;               // rows of a frame (the grid G), >= 1
  int frame_cols = 4;              // columns of one frame (k, or G for raw), >= 1
  int stack_depth = 4;             // frames per observation map, >= 1
  int vector_size = 51;            // 3 * (1 + uavs + users), >= 0
  int action_size = 3;             // 3 * uavs, >= 1

  int frame_size() const { return map_rows * frame_cols; }
  // Columns and floats of an observation map (the network input).
  int map_cols() const { return stack_depth * frame_cols; }
  int map_size() const { return map_rows * map_cols(); }
  // Bytes one slot stores: its frame, vector, action, reward and the
  // terminal and episode-start flags (ReplayMemory::BytesPerTransition).
  std::size_t bytes_per_slot() const {
    return sizeof(float) *
               (static_cast<std::size_t>(frame_size()) + vector_size + action_size + 1) +
           2 * sizeof(std::uint8_t);
  }

  // Throws std::invalid_argument naming the field and value.
  void Validate() const;
  bool operator==(const ReplayOptions& other) const;
  bool operator!=(const ReplayOptions& other) const { return !(*this == other); }
};

// A sampled batch, row-major contiguous arrays (torch::from_blob-ready):
//   maps, next_maps        (B, map_rows, stack_depth * frame_cols)
//   vectors, next_vectors  (B, vector_size)
//   actions                (B, action_size)
//   rewards, dones, weights (B); dones 1 for a terminal transition else 0;
//                          weights are the importance weights (all 1 for
//                          uniform sampling)
//   indices                (B) absolute slot numbers, for UpdatePriorities
// Sample resizes the arrays when the batch size or shapes change, so a
// batch reused across calls allocates once.
struct ReplayBatch {
  int size = 0;
  std::vector<float> maps, vectors, actions, rewards, dones, next_maps, next_vectors, weights;
  std::vector<std::int64_t> indices;

  void Resize(int batch, const ReplayOptions& options);
};

class ReplayMemory {
 public:
  // Allocates every slot (BytesPerTransition() * capacity bytes); throws
  // std::invalid_argument for invalid options.
  explicit ReplayMemory(const ReplayOptions& options);
  virtual ~ReplayMemory() = default;
  ReplayMemory(const ReplayMemory&) = default;
  ReplayMemory(ReplayMemory&&) = default;
  ReplayMemory& operator=(const ReplayMemory&) = default;
  ReplayMemory& operator=(ReplayMemory&&) = default;

  const ReplayOptions& options() const { return options_; }
  virtual bool prioritized() const { return false; }

  // Starts an episode with its reset observation: frame map_rows x
  // frame_cols (row-major), vector vector_size values. All values must be
  // finite (std::invalid_argument naming the field and element).
  void AddFirst(const float* frame, const float* vector);
  // Stores one step: the action taken, its reward, whether the new state is
  // terminal, and the new observation. std::logic_error before the first
  // AddFirst or right after a terminal step; std::invalid_argument for a
  // non-finite value.
  void Add(const float* action, float reward, bool terminal, const float* next_frame,
           const float* next_vector);
  // The same, taking the full observation map (map_rows x map_cols(),
  // row-major, as Observation::map) and storing its newest (rightmost)
  // frame.
  void AddFirstObservation(const float* map, const float* vector);
  void AddObservation(const float* action, float reward, bool terminal, const float* next_map,
                      const float* next_vector);
  // The same from an Environment observation, checking its shapes
  // (observation.map map_rows x map_cols(), observation.vector vector_size;
  // std::invalid_argument naming the field and shape otherwise):
  //   memory.AddFirst(env.Reset());
  //   memory.Add(action, step.reward, step.terminated, step.observation);
  void AddFirst(const Observation& first);
  void Add(const float* action, float reward, bool terminal, const Observation& next);

  // Transitions that can be sampled now.
  std::int64_t size() const;
  // Slots written over the memory's life (the next absolute slot number).
  std::int64_t steps_written() const { return written_; }
  // True when an episode is open and the last step was not terminal.
  bool can_add() const { return can_add_; }

  // Draws `batch` transitions (with replacement) and fills `out`. Uniform
  // here: every sampleable transition equally likely, weights 1.
  // std::logic_error when nothing can be sampled, std::invalid_argument
  // when batch < 1 or batch > size().
  virtual void Sample(int batch, std::mt19937_64& rng, ReplayBatch& out);

  // New priorities from TD errors; the uniform memory checks the indices
  // and ignores the errors (so an agent can call it either way). Indices of
  // transitions overwritten since sampling are skipped; an index that never
  // named a transition throws std::invalid_argument (std::out_of_range past
  // steps_written()), a non-finite error std::invalid_argument.
  virtual void UpdatePriorities(const std::int64_t* indices, const float* td_errors, std::size_t n);
  void UpdatePriorities(const std::vector<std::int64_t>& indices,
                        const std::vector<float>& td_errors);

  // Bytes one slot of this layout stores (frame, vector, action, reward,
  // terminal and start flags); per transition add 1 / (episode length) of
  // it for the episode-start slots.
  std::size_t BytesPerTransition() const;
  // The naive layout: s and s' as full stacks plus both vectors, action,
  // reward and terminal flag per transition.
  std::size_t NaiveBytesPerTransition() const;
  double BytesRatio() const {
    return static_cast<double>(BytesPerTransition()) /
           static_cast<double>(NaiveBytesPerTransition());
  }

  // Writes / reads the whole state. Load throws uavrelay::Error (through
  // ByteReader::Fail, naming the reader's path) for malformed or
  // inconsistent data, including a prioritized memory's state.
  virtual void Save(ByteWriter& out) const;
  static ReplayMemory Load(ByteReader& in);

 protected:
  // Called after slot `absolute` was written (and the oldest one possibly
  // overwritten); the prioritized memory updates its priorities here.
  virtual void AfterWrite(std::int64_t absolute) { (void)absolute; }

  // Whether absolute slot a holds a transition that can be sampled: inside
  // the window, not an episode start, and every frame its s stack needs
  // (back to stack_depth steps, within its episode) still stored.
  bool IsSampleable(std::int64_t a) const;
  std::int64_t oldest() const { return written_ - held_; }
  std::int64_t SlotOf(std::int64_t a) const { return a % options_.capacity; }
  // The absolute number of the slot now at ring position `slot` (< held_).
  std::int64_t AbsoluteOf(std::int64_t slot) const;
  // Checks an index for UpdatePriorities: false when it was overwritten
  // since sampling, throws when it never named a transition.
  bool CheckIndex(std::int64_t a) const;
  // Throws as Sample does for a bad batch size; returns size().
  std::int64_t CheckBatch(int batch) const;
  // Copies transition a (sampleable) into row b of `out` (weights not set).
  void Gather(std::int64_t a, int b, ReplayBatch& out) const;

  // Format tag of the subclass, and the shared part of Save/Load.
  static constexpr std::uint32_t kUniformKind = 0;
  static constexpr std::uint32_t kPrioritizedKind = 1;
  void SaveStorage(ByteWriter& out, std::uint32_t kind) const;
  // Reads what SaveStorage wrote after the kind tag.
  static ReplayMemory LoadStorage(ByteReader& in);
  static std::uint32_t ReadKind(ByteReader& in);

 private:
  void RequireOpenEpisode() const;
  void RequireShape(const Observation& obs, const char* name) const;
  void Write(const float* frame, const float* vector, const float* action, float reward,
             bool terminal, bool start, int frame_stride);
  // Fills src[0..stack_depth) with the absolute slots of observation o's
  // stack, oldest first.
  void StackSources(std::int64_t o, std::int64_t* src) const;
  void CopyStack(const std::int64_t* src, float* dst) const;

  ReplayOptions options_;
  std::int64_t written_ = 0;    // slots written so far
  std::int64_t held_ = 0;       // slots in use, min(written_, capacity)
  std::int64_t non_start_ = 0;  // slots in use that are not episode starts
  bool can_add_ = false;
  std::vector<float> frames_, vectors_, actions_, rewards_;
  std::vector<std::uint8_t> terminal_, start_;
};

}  // namespace uavrelay
