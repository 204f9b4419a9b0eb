// The checkpoint file (cpp/include/uavrelay/rl/checkpoint.hpp): exact round
// trip of every field, and clear errors for damaged or foreign bytes.
#include "uavrelay/rl/checkpoint.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>

#include "uavrelay/error.hpp"
#include "uavrelay/io/byte_stream.hpp"

namespace uavrelay::rl {
namespace {

Checkpoint Sample() {
  Checkpoint c;
  c.library_version = "0.1.0";
  c.algorithm = "etd3";
  c.seed = 42;
  c.config_yaml = "seed: 42\n";
  c.shape = ObservationShape{16, 16, 51, 3};
  c.episodes_done = 2;
  c.total_steps = 200;
  c.wall_time_s = 1.25;
  c.agent_state = std::string("agent\0bytes", 11);
  c.replay_state = "replay";
  c.env_state = "env";
  c.action_rng = "1 2 3";
  c.replay_rng = "4 5 6";
  for (int i = 1; i <= 2; ++i) {
    EpisodeRecord r;
    r.episode = i;
    r.steps = 100;
    r.episode_return = 10.5 * i;
    r.critic_loss = NAN;
    r.eval_return = i == 2 ? 3.0 : NAN;
    r.updates = 50 * i;
    c.history.push_back(r);
  }
  return c;
}

TEST(CheckpointTest, RoundTripsEveryField) {
  const Checkpoint c = Sample();
  const std::string bytes = WriteCheckpointBytes(c);
  const Checkpoint d = ReadCheckpointBytes(bytes, "x.bin");
  EXPECT_EQ(d.library_version, c.library_version);
  EXPECT_EQ(d.algorithm, c.algorithm);
  EXPECT_EQ(d.seed, c.seed);
  EXPECT_EQ(d.config_yaml, c.config_yaml);
  EXPECT_TRUE(d.shape == c.shape);
  EXPECT_EQ(d.episodes_done, 2);
  EXPECT_EQ(d.total_steps, 200);
  EXPECT_EQ(d.wall_time_s, 1.25);
  EXPECT_EQ(d.agent_state, c.agent_state);
  EXPECT_EQ(d.replay_state, "replay");
  EXPECT_EQ(d.env_state, "env");
  EXPECT_EQ(d.action_rng, "1 2 3");
  EXPECT_EQ(d.replay_rng, "4 5 6");
  ASSERT_EQ(d.history.size(), 2u);
  EXPECT_EQ(d.history[1].episode_return, 21.0);
  EXPECT_TRUE(std::isnan(d.history[0].critic_loss));
  EXPECT_EQ(d.history[1].eval_return, 3.0);
  EXPECT_EQ(d.history[1].updates, 100);
  EXPECT_EQ(WriteCheckpointBytes(d), bytes);
}

TEST(CheckpointTest, DamagedBytesNameTheSource) {
  const std::string bytes = WriteCheckpointBytes(Sample());
  for (std::size_t cut : {std::size_t{0}, std::size_t{7}, bytes.size() / 2, bytes.size() - 1}) {
    try {
      ReadCheckpointBytes(bytes.substr(0, cut), "runs/a/checkpoint.bin");
      FAIL() << cut;
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("runs/a/checkpoint.bin: ", 0), 0u) << e.what();
    }
  }
  for (std::size_t at = 0; at < bytes.size(); at += 7) {
    std::string b = bytes;
    b[at] ^= 0x01;
    EXPECT_THROW(ReadCheckpointBytes(b, "c.bin"), Error) << at;
  }
  // Inconsistent history count.
  Checkpoint c = Sample();
  c.history.pop_back();
  EXPECT_THROW(ReadCheckpointBytes(WriteCheckpointBytes(c), "c.bin"), Error);
}

TEST(CheckpointTest, RunFolderOrFile) {
  EXPECT_THROW(ResolveCheckpointPath("/nonexistent/run"), Error);
  const std::string tmp = ::testing::TempDir();
  try {
    ResolveCheckpointPath(tmp);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no checkpoint.bin"), std::string::npos) << e.what();
  }
}

}  // namespace
// A checkpoint's bytes up to the history, written field by field, so a test
// can put any value in the counters and records.
ByteWriter CheckpointHead(std::int64_t episodes, std::int64_t history_size) {
  ByteWriter w("UAVRCKPT", 1);
  for (const char* s : {"0.1.0", "etd3"}) w.Str(s);
  w.I64(7);  // seed
  w.Str("seed: 7\n");
  for (std::int64_t d : {4, 4, 6, 2}) w.I64(d);  // shape
  w.I64(episodes);
  w.I64(0);  // total steps
  w.F64(0.0);
  for (int i = 0; i < 5; ++i) w.Str("");  // agent, replay, env, two RNGs
  w.I64(history_size);
  return w;
}

// Regression (tests/fuzz/fuzz_checkpoint; the input is
// tests/fuzz/corpus/fuzz_checkpoint/crash-history-huge-alloc.bin): a
// checkpoint claiming 2^40 episodes made ReadCheckpointBytes allocate the
// whole history before reading it (ASan: allocation-size-too-big; without
// ASan std::bad_alloc, not uavrelay::Error).
TEST(CheckpointTest, HugeHistoryIsAnErrorNotAnAllocation) {
  const std::int64_t n = std::int64_t{1} << 40;
  try {
    ReadCheckpointBytes(CheckpointHead(n, n).Finish(), "ckpt.bin");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("history of"), std::string::npos) << e.what();
  }
}

// Regression, found by tests/fuzz/fuzz_checkpoint (its check that a read
// checkpoint writes back to the same bytes; the input is
// tests/fuzz/corpus/fuzz_checkpoint/crash-steps-out-of-int-range.bin): a
// record's steps (an int) of 2^47 was silently truncated to 0. Now an error.
TEST(CheckpointTest, RecordIntegersOutOfRangeAreErrors) {
  for (std::int64_t steps : {std::int64_t{1} << 47, -(std::int64_t{1} << 40)}) {
    ByteWriter w = CheckpointHead(1, 1);
    w.I64(1);                                 // episode
    w.I64(steps);                             // steps
    for (int i = 0; i < 11; ++i) w.F64(0.0);  // return .. actor_loss
    w.I64(0);                                 // updates
    w.I64(0);                                 // total_steps
    for (int i = 0; i < 4; ++i) w.F64(0.0);   // sigma .. eval_min_user_power_dbm
    try {
      ReadCheckpointBytes(w.Finish(), "ckpt.bin");
      FAIL() << steps;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
    }
  }
  // In range it reads back exactly.
  ByteWriter w = CheckpointHead(1, 1);
  w.I64(1);
  w.I64(123);
  for (int i = 0; i < 11; ++i) w.F64(0.5);
  w.I64(2);
  w.I64(3);
  for (int i = 0; i < 4; ++i) w.F64(0.25);
  const std::string bytes = w.Finish();
  const Checkpoint c = ReadCheckpointBytes(bytes, "ckpt.bin");
  ASSERT_EQ(c.history.size(), 1u);
  EXPECT_EQ(c.history[0].steps, 123);
  EXPECT_EQ(WriteCheckpointBytes(c), bytes);
}

}  // namespace uavrelay::rl
