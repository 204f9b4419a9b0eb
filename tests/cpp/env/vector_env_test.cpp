// VectorEnvironment (vector_env.hpp): bitwise equal to N environments
// stepped one after another (seeds config.seed + i), autoreset with the final
// observation kept, independence from the thread count, and bad input.
#include "uavrelay/env/vector_env.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "env/env_test_config.hpp"

namespace uavrelay {
namespace {

using testing_env::Actions;
using testing_env::MessageOf;
using testing_env::SameObservation;
using testing_env::SmallConfig;

Config VectorConfig(const std::string& mode) {
  Config c = SmallConfig(mode);
  c.env.episode.steps = 3;
  c.env.uavs.start = "random";
  c.env.users.mobility = "random_walk";
  c.env.users.speed_m_per_step = 30.0;
  return c;
}

TEST(VectorEnvironment, EqualsSerialEnvironmentsWithAutoreset) {
  for (const std::string mode : {"raw", "pca_stack"}) {
    const Config c = VectorConfig(mode);
    const int n = 3;
    VectorEnvironment vec(c, n, /*num_threads=*/2);
    std::vector<Environment> serial;
    serial.reserve(n);
    for (int i = 0; i < n; ++i) {
      Config ci = c;
      ci.seed = c.seed + i;
      ci.env.terrain.seed = c.env.terrain.seed.value_or(c.seed);
      serial.emplace_back(ci, static_cast<std::uint64_t>(c.seed));
    }
    vec.Reset();
    for (int i = 0; i < n; ++i) {
      ASSERT_TRUE(SameObservation(vec.observation(i), serial[i].Reset()));
    }
    const int as = vec.env(0).action_size();
    for (int t = 0; t < 8; ++t) {
      std::vector<float> block;
      for (int i = 0; i < n; ++i) {
        const std::vector<float> a = Actions(as, 10 * t + i);
        block.insert(block.end(), a.begin(), a.end());
      }
      vec.Step(block.data(), block.size());
      for (int i = 0; i < n; ++i) {
        const auto r = serial[i].Step(block.data() + i * as, as);
        ASSERT_EQ(vec.rewards()[i], r.reward) << mode << " t " << t;
        ASSERT_EQ(vec.truncated()[i], r.truncated);
        ASSERT_EQ(vec.terminated()[i], 0);
        ASSERT_EQ(vec.info(i).step, r.info.step);
        ASSERT_EQ(vec.info(i).reward.total, r.reward);
        if (r.truncated) {
          ASSERT_TRUE(SameObservation(vec.final_observation(i), r.observation));
          serial[i].Reset();
        }
        ASSERT_TRUE(SameObservation(vec.observation(i), serial[i].observation()));
      }
      // Episodes of 3 steps: truncated at t = 2, 5, then reset in the call.
      EXPECT_EQ(vec.truncated()[0], t % 3 == 2);
      EXPECT_FALSE(vec.env(0).needs_reset());
    }
  }
}

TEST(VectorEnvironment, ResultsDoNotDependOnTheThreadCount) {
  const Config c = VectorConfig("pca_stack");
  VectorEnvironment one(c, 4, 1), two(c, 4, 2);
  one.Reset(11);
  two.Reset(11);
  const int as = one.env(0).action_size();
  for (int t = 0; t < 7; ++t) {
    const std::vector<float> block = Actions(4 * as, t);
    one.Step(block.data(), block.size());
    two.Step(block.data(), block.size());
    ASSERT_EQ(one.rewards(), two.rewards());
    for (int i = 0; i < 4; ++i) {
      ASSERT_TRUE(SameObservation(one.observation(i), two.observation(i)));
    }
  }
}

TEST(VectorEnvironment, ResetSeedGivesEnvironmentISeedPlusI) {
  const Config c = VectorConfig("raw");
  VectorEnvironment vec(c, 2);
  vec.Reset(100);
  for (int i = 0; i < 2; ++i) {
    Config ci = c;
    ci.seed = c.seed + i;
    ci.env.terrain.seed = c.env.terrain.seed.value_or(c.seed);
    Environment env(ci, static_cast<std::uint64_t>(c.seed));
    EXPECT_TRUE(SameObservation(vec.observation(i), env.Reset(100 + i)));
    EXPECT_EQ(vec.info(i).step, 0);
  }
  EXPECT_EQ(vec.rewards(), std::vector<double>(2, 0.0));
  // Different environments differ.
  EXPECT_FALSE(SameObservation(vec.observation(0), vec.observation(1)));
}

TEST(VectorEnvironment, SharesTerrainAndCompressorShape) {
  Config c = VectorConfig("pca_stack");
  c.env.pca.variance = 0.999;  // a count that would differ between bases
  VectorEnvironment vec(c, 3);
  for (int i = 1; i < 3; ++i) {
    EXPECT_EQ(vec.env(i).map_shape(), vec.env(0).map_shape());
    EXPECT_EQ(vec.env(i).terrain().elevation(), vec.env(0).terrain().elevation());
  }
}

TEST(VectorEnvironment, BadInputStepsNoEnvironment) {
  const Config c = VectorConfig("raw");
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] { VectorEnvironment v(c, 0); }),
            "num_envs: must be >= 1, got 0");
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] { VectorEnvironment v(c, 2, -1); }),
            "num_threads: must be >= 0, got -1");
  VectorEnvironment vec(c, 2);
  std::vector<float> block(6, 0.1f);
  EXPECT_EQ(MessageOf<std::logic_error>([&] { vec.Step(block.data(), block.size()); }),
            "VectorEnvironment.step: call reset() first");
  vec.Reset();
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] { vec.Step(block.data(), 5); }),
            "actions: must have 6 values (2 environments x 3), got 5");
  block[4] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] { vec.Step(block.data(), block.size()); }),
            "actions[1][1]: must be finite, got nan");
  EXPECT_EQ(vec.env(0).info().step, 0);
  EXPECT_EQ(vec.env(1).info().step, 0);
  block[4] = 0.0f;
  vec.Step(block.data(), block.size());
  EXPECT_EQ(vec.info(0).step, 1);
  EXPECT_EQ(vec.info(1).step, 1);
}

}  // namespace
}  // namespace uavrelay
