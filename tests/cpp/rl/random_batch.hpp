// Mini-batches of uniform random observations for the agent's tests
// (td3_*_test.cpp) and the agent-state fuzz corpus (tests/fuzz/): one Batch
// owns the arrays a BatchView points into. Every third sample is terminal;
// weights are in [0.5, 1].
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include "uavrelay/rl/td3.hpp"

namespace uavrelay::rl {

struct Batch {
  std::vector<float> maps, vectors, actions, rewards, dones, next_maps, next_vectors, weights;
  BatchView view(bool with_weights = false) const {
    BatchView v;
    v.size = static_cast<int>(rewards.size());
    v.maps = maps.data();
    v.vectors = vectors.data();
    v.actions = actions.data();
    v.rewards = rewards.data();
    v.dones = dones.data();
    v.next_maps = next_maps.data();
    v.next_vectors = next_vectors.data();
    v.weights = with_weights ? weights.data() : nullptr;
    return v;
  }
  const float* map(int i, const ObservationShape& s, bool next = false) const {
    return (next ? next_maps : maps).data() + std::size_t(i) * s.map_rows * s.map_cols;
  }
  const float* vec(int i, const ObservationShape& s, bool next = false) const {
    return (next ? next_vectors : vectors).data() + std::size_t(i) * s.vector_size;
  }
};

inline Batch RandomBatch(int n, const ObservationShape& s, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  auto fill = [&](std::size_t count) {
    std::vector<float> v(count);
    for (float& x : v) x = u(rng);
    return v;
  };
  Batch b;
  const std::size_t map = std::size_t(s.map_rows) * s.map_cols;
  b.maps = fill(n * map);
  b.vectors = fill(std::size_t(n) * s.vector_size);
  b.actions = fill(std::size_t(n) * s.action_size);
  b.rewards = fill(n);
  b.dones.resize(n);
  for (int i = 0; i < n; ++i) b.dones[i] = i % 3 == 0 ? 1.0f : 0.0f;
  b.next_maps = fill(n * map);
  b.next_vectors = fill(std::size_t(n) * s.vector_size);
  b.weights = fill(n);
  for (float& w : b.weights) w = 0.5f + 0.5f * std::abs(w);
  return b;
}

}  // namespace uavrelay::rl
