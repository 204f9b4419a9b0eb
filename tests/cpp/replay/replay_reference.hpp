// Test helper: a naive replay reference that keeps, per transition, the full
// s and s' observation maps (built the way MapCompressor::Push stacks
// frames: after a reset every slot holds the first frame) and vectors, and a
// random episode driver that feeds a ReplayMemory and the reference alike.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <deque>
#include <map>
#include <random>
#include <vector>

#include "uavrelay/io/byte_stream.hpp"
#include "uavrelay/replay/replay.hpp"

namespace uavrelay::testing_replay {

// Small memories for the tests: frames rows x cols, `depth` frames a stack.
inline ReplayOptions SmallOptions(std::int64_t capacity, int depth, int rows, int cols,
                                  int vector_size, int action_size) {
  ReplayOptions o;
  o.capacity = capacity;
  o.map_rows = rows;
  o.frame_cols = cols;
  o.stack_depth = depth;
  o.vector_size = vector_size;
  o.action_size = action_size;
  return o;
}

// Save's bytes in a writer of the tests' own magic `magic` (version 1).
inline std::string SavedBytes(const ReplayMemory& m, const char magic[8]) {
  ByteWriter w(magic, 1);
  m.Save(w);
  return w.Finish();
}

struct NaiveTransition {
  std::vector<float> map, vector, action, next_map, next_vector;
  float reward = 0.0f;
  bool terminal = false;
  std::int64_t episode_first = 0;  // absolute slot of the episode's start
};

// Drives a memory through random episodes; remembers every transition by
// the absolute slot number of its next observation.
class EpisodeDriver {
 public:
  EpisodeDriver(ReplayMemory& memory, std::uint64_t seed)
      : memory_(memory), rng_(seed), o_(memory.options()) {}

  // Distinct values per slot and element, so a misplaced frame shows.
  std::vector<float> Frame(std::int64_t slot) const {
    std::vector<float> f(o_.frame_size());
    for (int i = 0; i < o_.frame_size(); ++i) f[i] = slot * 1000.0f + i;
    return f;
  }
  std::vector<float> Vector(std::int64_t slot) const {
    std::vector<float> v(o_.vector_size);
    for (int i = 0; i < o_.vector_size; ++i) v[i] = -slot * 100.0f - i;
    return v;
  }
  // The observation map of the current stack (rows x D * cols).
  std::vector<float> StackMap() const {
    std::vector<float> m(o_.map_size());
    for (int p = 0; p < o_.stack_depth; ++p) {
      const std::vector<float>& f = stack_[p];
      for (int r = 0; r < o_.map_rows; ++r) {
        for (int c = 0; c < o_.frame_cols; ++c) {
          m[r * o_.map_cols() + p * o_.frame_cols + c] = f[r * o_.frame_cols + c];
        }
      }
    }
    return m;
  }

  void Reset(bool use_observation_api = false) {
    const std::int64_t slot = memory_.steps_written();
    const std::vector<float> f = Frame(slot), v = Vector(slot);
    stack_.assign(o_.stack_depth, f);
    if (use_observation_api) {
      memory_.AddFirstObservation(StackMap().data(), v.data());
    } else {
      memory_.AddFirst(f.data(), v.data());
    }
    episode_first_ = slot;
    vector_ = v;
  }

  void Step(bool terminal, bool use_observation_api = false) {
    const std::int64_t slot = memory_.steps_written();
    NaiveTransition t;
    t.map = StackMap();
    t.vector = vector_;
    t.action.resize(o_.action_size);
    for (int i = 0; i < o_.action_size; ++i) {
      t.action[i] = std::uniform_real_distribution<float>(-1, 1)(rng_);
    }
    t.reward = std::uniform_real_distribution<float>(-5, 5)(rng_);
    t.terminal = terminal;
    const std::vector<float> f = Frame(slot), v = Vector(slot);
    stack_.pop_front();
    stack_.push_back(f);
    t.next_map = StackMap();
    t.next_vector = v;
    t.episode_first = episode_first_;
    if (use_observation_api) {
      memory_.AddObservation(t.action.data(), t.reward, terminal, t.next_map.data(), v.data());
    } else {
      memory_.Add(t.action.data(), t.reward, terminal, f.data(), v.data());
    }
    vector_ = v;
    transitions_[slot] = std::move(t);
  }

  // Random episodes of 1..max_len steps, a third of them ending terminal,
  // the others truncated (the next Reset ends them), until `slots` slots
  // were written in total.
  void Run(std::int64_t slots, int max_len, bool observation_api = false) {
    while (memory_.steps_written() < slots) {
      Reset(observation_api);
      const int len = std::uniform_int_distribution<int>(1, max_len)(rng_);
      const bool terminal = std::uniform_int_distribution<int>(0, 2)(rng_) == 0;
      for (int s = 0; s < len && memory_.steps_written() < slots; ++s) {
        Step(terminal && s == len - 1, observation_api);
      }
    }
  }

  // Sampleable per the definition, computed from the reference alone: the
  // oldest frame s's stack needs, max(a - D, episode start), still held.
  bool Sampleable(std::int64_t a) const {
    auto it = transitions_.find(a);
    if (it == transitions_.end()) return false;
    const std::int64_t oldest =
        memory_.steps_written() - std::min<std::int64_t>(memory_.steps_written(), o_.capacity);
    const std::int64_t need = std::max<std::int64_t>(a - o_.stack_depth, it->second.episode_first);
    return a >= oldest && need >= oldest;
  }
  std::vector<std::int64_t> SampleableIndices() const {
    std::vector<std::int64_t> out;
    for (const auto& [a, t] : transitions_) {
      if (Sampleable(a)) out.push_back(a);
    }
    return out;
  }
  const NaiveTransition& At(std::int64_t a) const { return transitions_.at(a); }
  std::mt19937_64& rng() { return rng_; }

 private:
  ReplayMemory& memory_;
  std::mt19937_64 rng_;
  ReplayOptions o_;
  std::deque<std::vector<float>> stack_;
  std::vector<float> vector_;
  std::int64_t episode_first_ = 0;
  std::map<std::int64_t, NaiveTransition> transitions_;
};

// Checks row b of a batch against the reference transition it names.
inline void ExpectRowMatches(const ReplayBatch& batch, int b, const EpisodeDriver& driver,
                             const ReplayOptions& o) {
  const std::int64_t a = batch.indices[b];
  ASSERT_TRUE(driver.Sampleable(a)) << "index " << a;
  const NaiveTransition& t = driver.At(a);
  auto row = [b](const std::vector<float>& v, int n) {
    return std::vector<float>(v.begin() + b * n, v.begin() + (b + 1) * n);
  };
  EXPECT_EQ(row(batch.maps, o.map_size()), t.map) << "s of index " << a;
  EXPECT_EQ(row(batch.next_maps, o.map_size()), t.next_map) << "s' of " << a;
  EXPECT_EQ(row(batch.vectors, o.vector_size), t.vector) << "index " << a;
  EXPECT_EQ(row(batch.next_vectors, o.vector_size), t.next_vector) << a;
  EXPECT_EQ(row(batch.actions, o.action_size), t.action) << "index " << a;
  EXPECT_EQ(batch.rewards[b], t.reward) << "index " << a;
  EXPECT_EQ(batch.dones[b], t.terminal ? 1.0f : 0.0f) << "index " << a;
}

}  // namespace uavrelay::testing_replay
