// ReplayMemory with a real Environment (replay/replay.hpp + env/env.hpp): storing
// only the newest frame of each observation and rebuilding by index gives
// back exactly the observation maps the environment returned (s and s'),
// for the E-TD3 stack, the single PCA map and the raw map.
#include <gtest/gtest.h>

#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "env/env_test_config.hpp"
#include "uavrelay/env/env.hpp"
#include "uavrelay/replay/replay.hpp"

namespace uavrelay {
namespace {

struct Recorded {
  std::vector<float> map, next_map, vector, next_vector;
  bool terminal = false;
};

std::vector<float> Flat(const RowMatrixXf& m) {
  return std::vector<float>(m.data(), m.data() + m.size());
}

void CheckMode(const std::string& mode) {
  SCOPED_TRACE(mode);
  Config c = testing_env::SmallConfig(mode);
  // Frozen basis: stored frames and the environment's stacks share it (with
  // partial fits while acting, the environment recompresses its history and
  // stacks straddling a refit differ; see replay.hpp).
  c.env.pca.fit_while_acting = false;
  Environment env(c);
  const auto [rows, cols] = env.map_shape();
  ReplayOptions o;
  o.capacity = 1000;
  o.stack_depth = mode == "pca_stack" ? c.env.pca.stack_depth : 1;
  o.map_rows = rows;
  o.frame_cols = cols / o.stack_depth;
  o.vector_size = env.vector_size();
  o.action_size = env.action_size();
  ReplayMemory memory(o);
  std::map<std::int64_t, Recorded> reference;
  int step = 0;
  for (int episode = 0; episode < 4; ++episode) {
    const Observation& first = env.Reset();
    memory.AddFirst(first);
    std::vector<float> map = Flat(first.map), vec = first.vector;
    for (;;) {
      const std::vector<float> a = testing_env::Actions(env.action_size(), step++);
      const auto r = env.Step(a.data(), static_cast<int>(a.size()));
      memory.Add(a.data(), static_cast<float>(r.reward), r.terminated, r.observation);
      Recorded rec{map, Flat(r.observation.map), vec, r.observation.vector, r.terminated};
      reference[memory.steps_written() - 1] = rec;
      map = rec.next_map;
      vec = rec.next_vector;
      if (r.terminated || r.truncated) break;
    }
  }
  ASSERT_EQ(memory.size(), static_cast<std::int64_t>(reference.size()));
  std::mt19937_64 rng(0);
  ReplayBatch batch;
  const int b = static_cast<int>(memory.size());
  std::map<std::int64_t, int> seen;
  for (int k = 0; k < 20; ++k) {
    memory.Sample(b, rng, batch);
    for (int i = 0; i < b; ++i) {
      const Recorded& rec = reference.at(batch.indices[i]);
      ++seen[batch.indices[i]];
      auto row = [i](const std::vector<float>& v, int n) {
        return std::vector<float>(v.begin() + i * n, v.begin() + (i + 1) * n);
      };
      ASSERT_EQ(row(batch.maps, o.map_size()), rec.map) << batch.indices[i];
      ASSERT_EQ(row(batch.next_maps, o.map_size()), rec.next_map);
      ASSERT_EQ(row(batch.vectors, o.vector_size), rec.vector);
      ASSERT_EQ(row(batch.next_vectors, o.vector_size), rec.next_vector);
      ASSERT_EQ(batch.dones[i], rec.terminal ? 1.0f : 0.0f);
    }
  }
  EXPECT_EQ(seen.size(), reference.size());
}

TEST(ReplayEnvTest, RebuiltObservationsEqualTheEnvironments) {
  CheckMode("pca_stack");
  CheckMode("pca");
  CheckMode("raw");
}

TEST(ReplayEnvTest, ObservationShapesAreChecked) {
  Config c = testing_env::SmallConfig("pca_stack");
  Environment env(c);
  const auto [rows, cols] = env.map_shape();
  ReplayOptions o;
  o.capacity = 10;
  o.map_rows = rows;
  o.stack_depth = 2;  // the environment stacks 4
  o.frame_cols = cols / 4;
  o.vector_size = env.vector_size();
  o.action_size = env.action_size();
  ReplayMemory memory(o);
  const std::string msg =
      testing_env::MessageOf<std::invalid_argument>([&] { memory.AddFirst(env.Reset()); });
  EXPECT_NE(msg.find("observation.map: shape"), std::string::npos) << msg;
}

}  // namespace
}  // namespace uavrelay
