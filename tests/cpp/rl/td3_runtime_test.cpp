// Td3Agent around the update: small maps with Table 1's networks, the
// process-wide settings (allocator, compute threads) an agent leaves alone,
// the parameter count, NaN detection and malformed input, exploration noise
// and its decay, and reproducibility from the seed.
#include <gtest/gtest.h>

#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <cmath>
#include <cstdlib>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "rl/caching_allocator.hpp"
#include "rl/random_batch.hpp"
#include "rl/td3_test_agent.hpp"
#include "test_messages.hpp"
#include "uavrelay/error.hpp"
#include "uavrelay/rl/runtime.hpp"
#include "uavrelay/rl/td3.hpp"
#include "uavrelay/runtime.hpp"

namespace uavrelay::rl {
namespace {

using test::MessageOf;
using testing_td3::kShape;
using testing_td3::Tiny;

TEST(Td3Test, SmallMapsWorkWithTable1Networks) {
  for (const ObservationShape shape : {ObservationShape{16, 4, 51, 3}, ObservationShape{3, 2, 4, 3},
                                       ObservationShape{1, 1, 0, 2}}) {
    AgentOptions o = DefaultsFor("td3_pca");  // Table 1 widths
    o.batch_size = 16;
    Td3Agent agent(o, shape);
    Batch b = RandomBatch(16, shape, 4);
    for (int i = 0; i < 2; ++i) {
      const UpdateStats s = agent.Update(b.view());
      EXPECT_TRUE(std::isfinite(s.critic_loss));
    }
    std::mt19937_64 rng(1);
    const auto a = agent.Act(b.maps.data(), b.vectors.data(), true, rng);
    ASSERT_EQ(a.size(), std::size_t(shape.action_size));
    for (float x : a) EXPECT_TRUE(x >= -1.0f && x <= 1.0f);
  }
}

// TuneAllocator (rl/runtime.hpp) fixes glibc malloc's thresholds and installs
// the caching allocator, once, unless UAVRELAY_MALLOC=default or mallopt
// refuses (a sanitizer's allocator).
TEST(Td3Test, TuneAllocatorTunesOnce) {
#ifdef __GLIBC__
  const char* setting = std::getenv("UAVRELAY_MALLOC");
  const bool wanted = setting == nullptr || std::string(setting) != "default";
  const bool mallopt_works = mallopt(M_TRIM_THRESHOLD, 1 << 30) == 1;  // the value it sets
  EXPECT_EQ(TuneAllocator(), wanted && mallopt_works);
#else
  EXPECT_FALSE(TuneAllocator());
#endif
  EXPECT_EQ(TuneAllocator(), TuneAllocator());  // once: the same answer
  EXPECT_EQ(AllocatorTuned(), TuneAllocator());
}

// SetComputeThreads (rl/runtime.hpp) sets LibTorch's and OpenBLAS's pools;
// 0 is the measured default.
TEST(Td3Test, ComputeThreadsSetBothPools) {
  SetComputeThreads(2);
  EXPECT_EQ(ComputeThreads(), 2);
  EXPECT_EQ(BlasThreads(), 2);
  SetComputeThreads(0);
  EXPECT_EQ(ComputeThreads(), kDefaultComputeThreads);
  EXPECT_EQ(BlasThreads(), kDefaultComputeThreads);
  EXPECT_EQ(MessageOf<std::invalid_argument>([] { SetComputeThreads(-1); }),
            "threads: must be >= 0, got -1");
}

// Building and updating an agent leaves the process's allocators as they are
// (the Trainer or the caller tunes them). In a fresh process: the death test
// runs this test alone in a new copy of the binary, so no earlier test has
// tuned.
TEST(Td3Test, AnAgentLeavesTheAllocatorAlone) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        const bool before = AllocatorTuned() || internal::CachingCpuAllocatorInstalled();
        Td3Agent agent(Tiny(), kShape);
        Batch b = RandomBatch(8, kShape, 1);
        agent.Update(b.view());
        const bool after = AllocatorTuned() || internal::CachingCpuAllocatorInstalled();
        std::exit(!before && !after ? 0 : 1);
      },
      testing::ExitedWithCode(0), "");
}

TEST(Td3Test, Table1ParameterCount) {
  Td3Agent agent(DefaultsFor("etd3"), ObservationShape{16, 16, 51, 3});
  const std::int64_t conv = (16 * 32 + 32) + (128 * 64 + 64) + (64 * 64 + 64);
  const std::int64_t tail = (512 * 256 + 256) + (256 * 256 + 256);
  const std::int64_t actor = conv + (2355 * 512 + 512) + tail + (256 * 3 + 3);
  const std::int64_t critic = conv + (2358 * 512 + 512) + tail + (256 + 1);
  EXPECT_EQ(agent.parameter_count(), actor + 2 * critic);
  EXPECT_NE(agent.Describe().find("conv 1->32 k4 s2"), std::string::npos) << agent.Describe();
}

TEST(Td3Test, NanInTheBatchIsAClearErrorAndChangesNothing) {
  Td3Agent agent(Tiny(), kShape);
  Batch b = RandomBatch(8, kShape, 2);
  agent.Update(b.view());
  const auto critics = agent.Parameters(NetworkRole::kCritics);
  b.rewards[2] = std::nanf("");
  try {
    agent.Update(b.view());
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "critic loss is nan at update 2: non-finite batch input rewards[2] = nan");
  }
  EXPECT_EQ(agent.Parameters(NetworkRole::kCritics), critics);
  EXPECT_EQ(agent.updates(), 1);
  b = RandomBatch(8, kShape, 2);
  b.next_maps[40] = INFINITY;
  try {
    agent.Update(b.view());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("next_maps[40] = inf"), std::string::npos) << e.what();
  }
}

TEST(Td3Test, MalformedBatchesAndOptionsAreInvalidArguments) {
  Td3Agent agent(Tiny(), kShape);
  Batch b = RandomBatch(8, kShape, 2);
  BatchView v = b.view();
  v.rewards = nullptr;
  EXPECT_THROW(agent.Update(v), std::invalid_argument);
  v = b.view();
  v.size = 0;
  EXPECT_THROW(agent.Update(v), std::invalid_argument);
  AgentOptions bad = Tiny();
  bad.tau = 0.0;
  EXPECT_THROW(Td3Agent(bad, kShape), std::invalid_argument);
  EXPECT_THROW(Td3Agent(Tiny(), ObservationShape{6, 5, 2, 0}), std::invalid_argument);
}

TEST(Td3Test, ExplorationNoiseAndItsDecay) {
  Td3Agent td3(Tiny("td3"), kShape);
  Td3Agent etd3(Tiny("etd3"), kShape);
  EXPECT_DOUBLE_EQ(td3.exploration_sigma(), 0.1);
  EXPECT_DOUBLE_EQ(etd3.exploration_sigma(), 0.1);
  td3.EndEpisode();
  etd3.EndEpisode();
  EXPECT_DOUBLE_EQ(td3.exploration_sigma(), 0.1);
  EXPECT_DOUBLE_EQ(etd3.exploration_sigma(), 0.1 * 0.99);
  for (int i = 0; i < 1000; ++i) etd3.EndEpisode();
  EXPECT_DOUBLE_EQ(etd3.exploration_sigma(), 0.01);  // the floor
  const Batch s = RandomBatch(1, kShape, 3);
  std::mt19937_64 rng(1);
  const auto greedy = td3.Act(s.maps.data(), s.vectors.data(), false, rng);
  EXPECT_EQ(greedy, td3.ActorOutput(s.maps.data(), s.vectors.data(), 1, false));
  double spread = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const auto a = td3.Act(s.maps.data(), s.vectors.data(), true, rng);
    spread += (a[0] - greedy[0]) * (a[0] - greedy[0]) / 2000;
  }
  EXPECT_NEAR(std::sqrt(spread), 0.1, 0.01);
  const auto r = td3.RandomAction(rng);
  for (float x : r) EXPECT_TRUE(x >= -1.0f && x <= 1.0f);
}

TEST(Td3Test, SameSeedSameNumbers) {
  Td3Agent a(Tiny("etd3"), kShape), b(Tiny("etd3"), kShape);
  for (int i = 0; i < 4; ++i) {
    const Batch batch = RandomBatch(8, kShape, i);
    EXPECT_EQ(a.Update(batch.view(true)).critic_loss, b.Update(batch.view(true)).critic_loss);
  }
  EXPECT_EQ(a.Parameters(NetworkRole::kActor), b.Parameters(NetworkRole::kActor));
}
}  // namespace
}  // namespace uavrelay::rl
