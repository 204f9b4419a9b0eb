// The training-memory estimate and the refusal of runs that cannot fit
// (uavrelay/replay/memory_estimate.hpp).
#include "uavrelay/replay/memory_estimate.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "uavrelay/replay/replay.hpp"

namespace uavrelay {
namespace {

ReplayOptions Options(std::int64_t capacity) {
  ReplayOptions o;
  o.capacity = capacity;
  o.map_rows = 16;
  o.stack_depth = 4;
  o.frame_cols = 4;
  o.vector_size = 51;
  o.action_size = 3;
  return o;
}

TEST(MemoryEstimateTest, ReplayPartEqualsTheReplaysOwnBytesPerTransition) {
  const ReplayOptions o = Options(1000);
  const ReplayMemory replay(o);
  const MemoryEstimate e = EstimateTrainingMemory(o, /*prioritized=*/false, 0);
  EXPECT_EQ(e.bytes_per_transition, replay.BytesPerTransition());
  EXPECT_EQ(e.replay_bytes, 1000u * replay.BytesPerTransition());
  EXPECT_EQ(e.network_bytes, 0u);
}

TEST(MemoryEstimateTest, PrioritizedAddsTheSumTreeAndNetworksCountFiveCopies) {
  const MemoryEstimate plain = EstimateTrainingMemory(Options(1000), false, 10);
  const MemoryEstimate per = EstimateTrainingMemory(Options(1000), true, 10);
  EXPECT_EQ(per.replay_bytes - plain.replay_bytes, 1024u * 32u);  // leaves: next 2^k
  EXPECT_EQ(plain.network_bytes, 10u * 4u * 5u);
  EXPECT_EQ(plain.total_bytes(), plain.replay_bytes + plain.network_bytes);
}

TEST(MemoryEstimateTest, RefusesARunThatDoesNotFitAndNamesTheField) {
  const MemoryEstimate e = EstimateTrainingMemory(Options(100000), true, 1000000);
  EXPECT_NO_THROW(RequireMemoryFits(e, 100000, e.total_bytes()));
  EXPECT_NO_THROW(RequireMemoryFits(e, 100000, 0));  // unknown: not checked
  try {
    RequireMemoryFits(e, 100000, e.total_bytes() / 2);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& err) {
    const std::string m = err.what();
    EXPECT_NE(m.find("agent.replay_capacity: 100000 transitions"), std::string::npos) << m;
    EXPECT_NE(m.find("of memory available"), std::string::npos) << m;
    EXPECT_NE(m.find("transitions fit"), std::string::npos) << m;
  }
}

TEST(MemoryEstimateTest, AvailableMemoryIsKnownHereAndFormatted) {
  EXPECT_GT(AvailableMemoryBytes(), 1u << 20);
  EXPECT_EQ(FormatBytes(512), "512 B");
  EXPECT_EQ(FormatBytes(1536), "1.5 KiB");
  EXPECT_EQ(FormatBytes(3ull << 30), "3.0 GiB");
}

}  // namespace
}  // namespace uavrelay
