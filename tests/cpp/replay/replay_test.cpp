// ReplayMemory (replay/replay.hpp): stacks and next states rebuilt by index
// equal the naive per-transition copies across episode boundaries, terminal
// flags and ring wrap-around; uniform sampling covers exactly the
// sampleable transitions; bytes per transition against the naive layout;
// save/load round trips; bad input.
#include "uavrelay/replay/replay.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <stdexcept>
#include <string>

#include "replay/replay_reference.hpp"
#include "test_messages.hpp"
#include "uavrelay/error.hpp"
#include "uavrelay/io/byte_stream.hpp"

namespace uavrelay {
namespace {

using testing_replay::EpisodeDriver;
using testing_replay::ExpectRowMatches;

const char kMagic[8] = {'T', 'E', 'S', 'T', 'R', 'P', 'L', '1'};

ReplayOptions Small(std::int64_t capacity, int depth) {
  return testing_replay::SmallOptions(capacity, depth, 3, 2, 4, 3);
}

using uavrelay::test::MessageOf;

std::string Saved(const ReplayMemory& m) { return testing_replay::SavedBytes(m, kMagic); }

// Stacks rebuilt by index equal the naive ones: several depths, capacities
// small enough to wrap many times, episodes of 1..6 steps, terminal and
// truncated endings; size() equals the count the reference gives.
TEST(ReplayMemoryTest, RebuiltStacksEqualNaiveOnesAcrossWrapsAndEpisodes) {
  for (int depth : {1, 2, 4}) {
    for (std::int64_t capacity : {2, 3, 7, 40}) {
      ReplayMemory memory(Small(capacity, depth));
      EpisodeDriver driver(memory, 100 + depth * 10 + capacity);
      std::mt19937_64 rng(5);
      ReplayBatch batch;
      for (std::int64_t slots = 5; slots <= 400; slots += 13) {
        driver.Run(slots, /*max_len=*/6);
        const auto valid = driver.SampleableIndices();
        ASSERT_EQ(memory.size(), static_cast<std::int64_t>(valid.size()))
            << "depth " << depth << " capacity " << capacity << " slots " << slots;
        if (valid.empty()) continue;
        const int b = static_cast<int>(std::min<std::size_t>(valid.size(), 16));
        memory.Sample(b, rng, batch);
        for (int i = 0; i < b; ++i) {
          ExpectRowMatches(batch, i, driver, memory.options());
          EXPECT_EQ(batch.weights[i], 1.0f);
        }
      }
    }
  }
}

// A reset fills the stack with the first frame, as MapCompressor does.
TEST(ReplayMemoryTest, FirstStepsRepeatTheResetFrame) {
  ReplayOptions o = Small(10, 3);
  o.map_rows = 1;
  o.frame_cols = 1;
  o.vector_size = 0;
  o.action_size = 1;
  ReplayMemory memory(o);
  const float a = 0.5f;
  float f0 = 10, f1 = 11, f2 = 12;
  memory.AddFirst(&f0, nullptr);
  memory.Add(&a, 1.0f, false, &f1, nullptr);
  memory.Add(&a, 2.0f, true, &f2, nullptr);
  std::mt19937_64 rng(0);
  ReplayBatch batch;
  std::set<std::int64_t> seen;
  for (int k = 0; k < 50; ++k) {
    memory.Sample(1, rng, batch);
    seen.insert(batch.indices[0]);
    if (batch.indices[0] == 1) {
      EXPECT_EQ(batch.maps, (std::vector<float>{10, 10, 10}));
      EXPECT_EQ(batch.next_maps, (std::vector<float>{10, 10, 11}));
      EXPECT_EQ(batch.dones[0], 0.0f);
    } else {
      EXPECT_EQ(batch.maps, (std::vector<float>{10, 10, 11}));
      EXPECT_EQ(batch.next_maps, (std::vector<float>{10, 11, 12}));
      EXPECT_EQ(batch.rewards[0], 2.0f);
      EXPECT_EQ(batch.dones[0], 1.0f);
    }
  }
  EXPECT_EQ(seen, (std::set<std::int64_t>{1, 2}));
  // A truncated episode is not terminal: the next one starts with AddFirst
  // and its stacks never show the old episode's frames.
  EXPECT_THROW(memory.Add(&a, 0.0f, false, &f0, nullptr), std::logic_error);
  float g0 = 20, g1 = 21;
  memory.AddFirst(&g0, nullptr);
  memory.Add(&a, 3.0f, false, &g1, nullptr);
  for (int k = 0; k < 50; ++k) {
    memory.Sample(1, rng, batch);
    if (batch.indices[0] == 4) {
      EXPECT_EQ(batch.maps, (std::vector<float>{20, 20, 20}));
      EXPECT_EQ(batch.next_maps, (std::vector<float>{20, 20, 21}));
      EXPECT_EQ(batch.dones[0], 0.0f);
    }
  }
}

// The observation-map API stores the newest frame and gives the same
// memory as the frame API.
TEST(ReplayMemoryTest, ObservationApiEqualsFrameApi) {
  const ReplayOptions o = Small(30, 4);
  ReplayMemory by_frame(o), by_map(o);
  EpisodeDriver d1(by_frame, 3), d2(by_map, 3);
  d1.Run(100, 5, /*observation_api=*/false);
  d2.Run(100, 5, /*observation_api=*/true);
  EXPECT_EQ(Saved(by_frame), Saved(by_map));
}

// Uniform sampling reaches every sampleable transition, nothing else, with
// frequencies near uniform.
TEST(ReplayMemoryTest, UniformSamplingCoversAllSampleableIndices) {
  ReplayMemory memory(Small(60, 4));
  EpisodeDriver driver(memory, 9);
  driver.Run(200, 7);
  const auto valid = driver.SampleableIndices();
  ASSERT_EQ(memory.size(), static_cast<std::int64_t>(valid.size()));
  std::map<std::int64_t, int> counts;
  std::mt19937_64 rng(1);
  ReplayBatch batch;
  const int batches = 2000, b = 25;
  for (int k = 0; k < batches; ++k) {
    memory.Sample(b, rng, batch);
    for (int i = 0; i < b; ++i) ++counts[batch.indices[i]];
  }
  ASSERT_EQ(counts.size(), valid.size());
  const double expected = static_cast<double>(batches) * b / valid.size();
  double chi2 = 0.0;
  for (std::int64_t a : valid) {
    ASSERT_EQ(counts.count(a), 1u) << a;
    chi2 += std::pow(counts[a] - expected, 2) / expected;
  }
  // dof = |valid| - 1 (about 45): mean 45, sd ~9.5; 120 is far out.
  EXPECT_LT(chi2, 120.0) << "chi-square over " << valid.size() << " cells";
}

// Same seed, same batches; a batch object is reused without reallocation.
TEST(ReplayMemoryTest, SamplingIsDeterministicPerSeed) {
  ReplayMemory memory(Small(50, 2));
  EpisodeDriver driver(memory, 4);
  driver.Run(120, 8);
  std::mt19937_64 r1(77), r2(77);
  ReplayBatch b1, b2;
  memory.Sample(32, r1, b1);
  const float* data = b1.maps.data();
  memory.Sample(32, r2, b2);
  EXPECT_EQ(b1.indices, b2.indices);
  EXPECT_EQ(b1.maps, b2.maps);
  memory.Sample(32, r1, b1);
  EXPECT_EQ(b1.maps.data(), data);
}

// The target of docs/performance.md: at most 30% of the naive layout for E-TD3 (stack 4).
TEST(ReplayMemoryTest, BytesPerTransitionAgainstNaiveLayout) {
  auto report = [](int rows, int k, int depth, int episode_steps) {
    ReplayOptions o;
    o.capacity = 2;
    o.map_rows = rows;
    o.frame_cols = k;
    o.stack_depth = depth;
    o.vector_size = 51;  // 3 * (1 BS + 1 UAV + 15 users)
    o.action_size = 3;
    ReplayMemory m(o);
    const double with_starts = m.BytesPerTransition() * (episode_steps + 1.0) / episode_steps;
    std::cout << "[ bytes    ] " << rows << "x" << rows << " maps, k = " << k << ", stack " << depth
              << ": " << m.BytesPerTransition() << " B/transition (" << with_starts
              << " with the start slots of " << episode_steps << "-step episodes) vs naive "
              << m.NaiveBytesPerTransition() << " B: ratio " << m.BytesRatio() << " ("
              << with_starts / m.NaiveBytesPerTransition() << ")\n";
    return std::pair<ReplayMemory, double>(m, with_starts / m.NaiveBytesPerTransition());
  };
  auto [etd3_16, ratio_16] = report(16, 4, 4, 50);
  EXPECT_EQ(etd3_16.BytesPerTransition(), 16u * 4 * 4 + 51 * 4 + 3 * 4 + 4 + 2);
  EXPECT_EQ(etd3_16.NaiveBytesPerTransition(), 2u * (16 * 16 * 4 + 51 * 4) + 3 * 4 + 4 + 1);
  EXPECT_LE(etd3_16.BytesRatio(), 0.3);
  EXPECT_LE(ratio_16, 0.3);
  auto [etd3_32, ratio_32] = report(32, 8, 4, 100);
  EXPECT_LE(etd3_32.BytesRatio(), 0.3);
  EXPECT_LE(ratio_32, 0.3);
  // Without stacking the saving is only the shared next state (about half).
  auto [td3_pca, ratio_pca] = report(16, 4, 1, 50);
  EXPECT_LT(td3_pca.BytesRatio(), 0.6);
  (void)ratio_pca;
}

TEST(ReplayMemoryTest, SaveLoadRoundTripsExactly) {
  const ReplayOptions o = Small(25, 4);
  for (std::int64_t slots : {0, 1, 7, 25, 26, 93}) {
    ReplayMemory memory(o);
    EpisodeDriver driver(memory, 21);
    driver.Run(slots, 6);
    const std::string bytes = Saved(memory);
    ByteReader in(bytes, kMagic, 1, "test.bin");
    ReplayMemory loaded = ReplayMemory::Load(in);
    in.ExpectEnd();
    EXPECT_EQ(Saved(loaded), bytes) << slots;
    EXPECT_EQ(loaded.options(), o);
    EXPECT_EQ(loaded.size(), memory.size());
    EXPECT_EQ(loaded.steps_written(), memory.steps_written());
    EXPECT_EQ(loaded.can_add(), memory.can_add());
    if (memory.size() > 0) {
      std::mt19937_64 r1(3), r2(3);
      ReplayBatch b1, b2;
      memory.Sample(8 < memory.size() ? 8 : 1, r1, b1);
      loaded.Sample(8 < memory.size() ? 8 : 1, r2, b2);
      EXPECT_EQ(b1.maps, b2.maps);
      EXPECT_EQ(b1.next_maps, b2.next_maps);
      EXPECT_EQ(b1.indices, b2.indices);
    }
    // Both continue identically.
    EpisodeDriver d1(memory, 5), d2(loaded, 5);
    d1.Run(slots + 30, 6);
    d2.Run(slots + 30, 6);
    EXPECT_EQ(Saved(loaded), Saved(memory));
  }
}

TEST(ReplayMemoryTest, LoadRejectsBadStates) {
  // Corrupt bytes: the checksum catches them.
  ReplayMemory memory(Small(10, 2));
  EpisodeDriver driver(memory, 1);
  driver.Run(12, 4);
  std::string bytes = Saved(memory);
  bytes[bytes.size() / 2] ^= 0x5a;
  EXPECT_THROW(ByteReader(bytes, kMagic, 1, "x.bin"), Error);
  // Another section.
  {
    ByteWriter w(kMagic, 1);
    w.Str("something.else");
    const std::string s = w.Finish();
    ByteReader in(s, kMagic, 1, "other.bin");
    EXPECT_NE(MessageOf<Error>([&] {
                ReplayMemory::Load(in);
              }).find("other.bin: expected a replay memory section"),
              std::string::npos);
  }
  // Consistent checksum, bad options.
  {
    ByteWriter w(kMagic, 1);
    w.Str("uavrelay.rl.ReplayMemory");
    w.U32(1);
    w.U32(0);
    for (std::int64_t v : {1, 3, 2, 2, 4, 3, 0}) w.I64(v);  // capacity 1
    const std::string s = w.Finish();
    ByteReader in(s, kMagic, 1, "opts.bin");
    EXPECT_NE(
        MessageOf<Error>([&] { ReplayMemory::Load(in); }).find("bad replay options: capacity"),
        std::string::npos);
  }
  // Truncated arrays.
  {
    ByteWriter w(kMagic, 1);
    w.Str("uavrelay.rl.ReplayMemory");
    w.U32(1);
    w.U32(0);
    for (std::int64_t v : {10, 3, 2, 2, 4, 3, 5}) w.I64(v);
    const std::string s = w.Finish();
    ByteReader in(s, kMagic, 1, "short.bin");
    EXPECT_NE(
        MessageOf<Error>([&] { ReplayMemory::Load(in); }).find("truncated at field replay frames"),
        std::string::npos);
  }
}

TEST(ReplayMemoryTest, BadInputThrowsWithClearMessages) {
  EXPECT_NE(MessageOf<std::invalid_argument>([] {
              ReplayMemory m(Small(0, 4));
            }).find("capacity: must be in [2, "),
            std::string::npos);
  EXPECT_THROW(ReplayMemory(Small(1, 4)), std::invalid_argument);
  {
    ReplayOptions o = Small(10, 0);
    EXPECT_NE(MessageOf<std::invalid_argument>([&] {
                ReplayMemory m(o);
              }).find("stack_depth: must be in [1, 64], got 0"),
              std::string::npos);
    o = Small(10, 2);
    o.action_size = 0;
    EXPECT_THROW(ReplayMemory{o}, std::invalid_argument);
    o = Small(10, 2);
    o.vector_size = -1;
    EXPECT_THROW(ReplayMemory{o}, std::invalid_argument);
  }
  ReplayMemory memory(Small(10, 2));
  std::mt19937_64 rng(0);
  ReplayBatch batch;
  EXPECT_NE(MessageOf<std::logic_error>([&] {
              memory.Sample(1, rng, batch);
            }).find("holds no transition"),
            std::string::npos);
  const std::vector<float> frame(6, 1.0f), vec(4, 0.0f), act(3, 0.0f);
  EXPECT_NE(MessageOf<std::logic_error>([&] {
              memory.Add(act.data(), 0.0f, false, frame.data(), vec.data());
            }).find("call AddFirst"),
            std::string::npos);
  memory.AddFirst(frame.data(), vec.data());
  // An episode start alone is no transition.
  EXPECT_THROW(memory.Sample(1, rng, batch), std::logic_error);
  EXPECT_NE(MessageOf<std::invalid_argument>([&] {
              memory.Add(act.data(), std::nanf(""), false, frame.data(), vec.data());
            }).find("reward: must be finite, got nan"),
            std::string::npos);
  std::vector<float> bad = frame;
  bad[3] = std::numeric_limits<float>::infinity();
  EXPECT_NE(MessageOf<std::invalid_argument>([&] {
              memory.Add(act.data(), 0.0f, false, bad.data(), vec.data());
            }).find("next_frame: element 3 must be finite, got inf"),
            std::string::npos);
  EXPECT_THROW(memory.AddFirst(bad.data(), vec.data()), std::invalid_argument);
  EXPECT_EQ(memory.steps_written(), 1);  // nothing stored by failed calls
  memory.Add(act.data(), 0.0f, false, frame.data(), vec.data());
  memory.Add(act.data(), 0.0f, true, frame.data(), vec.data());
  EXPECT_NE(MessageOf<std::logic_error>([&] {
              memory.Add(act.data(), 0.0f, false, frame.data(), vec.data());
            }).find("the last step was terminal"),
            std::string::npos);
  EXPECT_EQ(memory.size(), 2);
  EXPECT_NE(MessageOf<std::invalid_argument>([&] {
              memory.Sample(3, rng, batch);
            }).find("batch: must be in [1, size() = 2], got 3"),
            std::string::npos);
  EXPECT_THROW(memory.Sample(0, rng, batch), std::invalid_argument);
  // UpdatePriorities checks indices even in the uniform memory.
  EXPECT_THROW(memory.UpdatePriorities({7}, {0.0f}), std::out_of_range);
  EXPECT_NE(MessageOf<std::invalid_argument>([&] {
              memory.UpdatePriorities({0}, {0.0f});
            }).find("index 0: an episode start"),
            std::string::npos);
  EXPECT_THROW(memory.UpdatePriorities({1}, {std::nanf("")}), std::invalid_argument);
  EXPECT_THROW(memory.UpdatePriorities({1, 2}, {0.0f}), std::invalid_argument);
  memory.UpdatePriorities({1, 2}, {0.5f, -1.0f});
}

}  // namespace
}  // namespace uavrelay
