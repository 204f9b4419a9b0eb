// The trainer with many environments (train.num_envs, train.env_threads),
// a fractional update-to-data ratio (agent.updates_per_step) and
// fine-tuning from another run (RunOptions::init_from): trainer.hpp,
// trainer_round.cpp, trainer_init.cpp, update_ratio.hpp. No LibTorch here.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "rl/trainer_fixtures.hpp"
#include "rl/update_ratio.hpp"
#include "uavrelay/env/env.hpp"
#include "uavrelay/replay/replay.hpp"
#include "uavrelay/rl/checkpoint.hpp"
#include "uavrelay/rl/td3.hpp"
#include "uavrelay/rl/trained_agent.hpp"
#include "uavrelay/rl/trainer.hpp"

namespace uavrelay::rl {
namespace {

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The CSV text with one column (by header name) removed.
std::string WithoutColumn(const std::string& csv, const std::string& column) {
  std::istringstream in(csv);
  std::string line, out;
  int drop = -1;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    if (drop < 0) {
      for (std::size_t k = 0; k < cells.size(); ++k) {
        if (cells[k] == column) drop = static_cast<int>(k);
      }
      EXPECT_GE(drop, 0) << column << " not in " << line;
    }
    for (std::size_t k = 0; k < cells.size(); ++k) {
      if (static_cast<int>(k) != drop) out += cells[k] + ",";
    }
    out += "\n";
  }
  return out;
}

std::string Message(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no exception)";
}

TEST(UpdateRatioTest, CountsFloorOfTransitionsTimesRatio) {
  EXPECT_EQ(internal::UpdatesAfter(3, 0.25), 0);
  EXPECT_EQ(internal::UpdatesAfter(4, 0.25), 1);
  EXPECT_EQ(internal::UpdatesAfter(9, 0.1), 0);
  EXPECT_EQ(internal::UpdatesAfter(10, 0.1), 1);  // despite 10 * 0.1 rounding
  EXPECT_EQ(internal::UpdatesAfter(1000, 0.1), 100);
  EXPECT_EQ(internal::UpdatesAfter(7, 1.5), 10);
  EXPECT_TRUE(internal::WholeRatio(2.0));
  EXPECT_FALSE(internal::WholeRatio(0.125));
}

TEST(TrainerVectorTest, ARoundRecordsOneEpisodePerEnvironment) {
  Trainer t(TinyConfig({"train.num_envs=3", "train.eval_every=3"}), Quiet("etd3", 6));
  ASSERT_TRUE(t.Run());
  const auto& h = t.history();
  ASSERT_EQ(h.size(), 6u);
  for (std::size_t i = 0; i < h.size(); ++i) {
    EXPECT_EQ(h[i].episode, static_cast<std::int64_t>(i + 1));
    EXPECT_EQ(h[i].steps, 10);
    EXPECT_EQ(h[i].total_steps, i < 3 ? 30 : 60);  // counted at the round's end
  }
  EXPECT_EQ(t.total_steps(), 60);
  EXPECT_EQ(t.replay().steps_written(), 6 * 11);  // every episode, reset included
  // Environments differ (seeds run seed + i): so do their episodes.
  EXPECT_NE(h[0].episode_return, h[1].episode_return);
  EXPECT_NE(h[1].episode_return, h[2].episode_return);
  // The transitions of a round enter the replay at its end: round 1 (30
  // steps, 10 past the 20-step warm-up) finds the memory empty and makes no
  // update; round 2 makes one per transition.
  EXPECT_EQ(h[2].updates, 0);
  EXPECT_EQ(h.back().updates, 30);
  EXPECT_TRUE(std::isnan(h[1].eval_return));
  EXPECT_FALSE(std::isnan(h[2].eval_return));  // episode 3: train.eval_every
}

TEST(TrainerVectorTest, EpisodesMustBeAMultipleOfTheEnvironments) {
  EXPECT_EQ(Message([] { Trainer t(TinyConfig({"train.num_envs=3"}), Quiet("td3", 5)); }),
            "train.episodes: must be a multiple of train.num_envs (3), got 5");
  EXPECT_EQ(Message([] { Trainer t(TinyConfig({"train.num_envs=0"}), Quiet("td3", 5)); }),
            "train.num_envs: must be >= 1, got 0");
}

TEST(TrainerVectorTest, ThreadsDoNotChangeTheNumbers) {
  Trainer one(TinyConfig({"train.num_envs=2"}), Quiet("etd3", 4));
  Trainer two(TinyConfig({"train.num_envs=2", "train.env_threads=2"}), Quiet("etd3", 4));
  ASSERT_TRUE(one.Run());
  ASSERT_TRUE(two.Run());
  ExpectSameHistory(one.history(), two.history());
  EXPECT_EQ(one.agent().Parameters(NetworkRole::kActor),
            two.agent().Parameters(NetworkRole::kActor));
}

TEST(TrainerVectorTest, ResumedMidRunEqualsUninterrupted) {
  for (const std::string algo : {"td3", "etd3"}) {
    const std::vector<std::string> keys = {"train.num_envs=2", "train.checkpoint_every=2",
                                           "agent.updates_per_step=0.3"};
    TempDir full_dir, split_dir;
    Trainer full(TinyConfig(keys), Quiet(algo, 8, full_dir.path.string()));
    ASSERT_TRUE(full.Run());
    {
      // Stopped inside round 3 (group steps 21 ..): the checkpoint after
      // round 2 (4 episodes) stays.
      RunOptions o = Quiet(algo, 8, split_dir.path.string());
      int steps = 0;
      o.should_stop = [&steps] { return ++steps > 25; };
      Trainer first(TinyConfig(keys), o);
      EXPECT_FALSE(first.Run());
      EXPECT_EQ(LoadCheckpointFile(split_dir / kCheckpointFile).episodes_done, 4);
    }
    RunOptions o = Quiet(algo, 8, split_dir.path.string());
    o.resume = true;
    Trainer resumed(TinyConfig(keys), o);
    EXPECT_EQ(resumed.episodes_done(), 4);
    ASSERT_TRUE(resumed.Run());
    ExpectSameHistory(full.history(), resumed.history());
    EXPECT_EQ(full.agent().Parameters(NetworkRole::kActor),
              resumed.agent().Parameters(NetworkRole::kActor));
    // episodes.csv: the same text but for the wall time column.
    EXPECT_EQ(WithoutColumn(ReadText(full_dir / kEpisodesFile), "wall_time_s"),
              WithoutColumn(ReadText(split_dir / kEpisodesFile), "wall_time_s"));
    const Checkpoint c = LoadCheckpointFile(split_dir / kCheckpointFile);
    EXPECT_EQ(c.extra_env_states.size(), 1u);
    EXPECT_GT(c.update_transitions, 0);
  }
}

TEST(TrainerVectorTest, FractionalRatioUpdatesEveryFewTransitions) {
  // 40 transitions past the 20-step warm-up.
  const auto updates = [](const std::string& ratio) {
    Trainer t(TinyConfig({"agent.updates_per_step=" + ratio}), Quiet("td3", 6));
    t.Run();
    return t.history().back().updates;
  };
  EXPECT_EQ(updates("1"), 40);
  EXPECT_EQ(updates("2"), 80);
  EXPECT_EQ(updates("0.25"), 10);
  EXPECT_EQ(updates("0.1"), 4);
  EXPECT_EQ(Message([] { Trainer t(TinyConfig({"agent.updates_per_step=0"}), Quiet("td3", 1)); }),
            "agent.updates_per_step: must be > 0, got 0");
}

TEST(TrainerInitTest, AnInitialisedRunStartsWithTheSourcesNetworks) {
  TempDir source_dir, tuned_dir;
  Trainer source(TinyConfig(), Quiet("etd3", 3, source_dir.path.string()));
  ASSERT_TRUE(source.Run());
  RunOptions o = Quiet("etd3", 2, tuned_dir.path.string());
  o.seed = 11;  // another run seed: another network initialisation without init
  o.init_from = source_dir.path.string();
  Trainer tuned(TinyConfig(), o);
  const Td3Agent& a = source.agent();
  const Td3Agent& b = tuned.agent();
  for (NetworkRole role : {NetworkRole::kActor, NetworkRole::kCritics, NetworkRole::kActorTarget,
                           NetworkRole::kCriticTargets}) {
    EXPECT_EQ(a.Parameters(role), b.Parameters(role));
  }
  const ObservationShape& s = b.shape();
  const std::vector<float> map(static_cast<std::size_t>(s.map_rows) * s.map_cols, 0.25f);
  const std::vector<float> vector(static_cast<std::size_t>(s.vector_size), 0.5f);
  EXPECT_EQ(a.ActorOutput(map.data(), vector.data(), 1, false),
            b.ActorOutput(map.data(), vector.data(), 1, false));
  // Not its counters, replay or noise schedule.
  EXPECT_EQ(b.updates(), 0);
  EXPECT_EQ(b.episodes(), 0);
  EXPECT_EQ(tuned.replay().size(), 0);
  EXPECT_EQ(tuned.episodes_done(), 0);
  EXPECT_NE(ReadText(tuned_dir / kRunFile).find("\"init_from\""), std::string::npos);
  EXPECT_EQ(ReadText(source_dir / kRunFile).find("\"init_from\""), std::string::npos);
  ASSERT_TRUE(tuned.Run());
  // The record survives a resume.
  EXPECT_EQ(LoadCheckpointFile(tuned_dir / kCheckpointFile).init_from,
            fs::absolute(source_dir / kCheckpointFile).lexically_normal().string());
  // Without init the other seed starts elsewhere.
  RunOptions fresh = Quiet("etd3", 2);
  fresh.seed = 11;
  Trainer other(TinyConfig(), fresh);
  EXPECT_NE(other.agent().Parameters(NetworkRole::kActor), a.Parameters(NetworkRole::kActor));
}

TEST(TrainerInitTest, ShapesMustMatch) {
  TempDir source_dir;
  Trainer source(TinyConfig(), Quiet("td3", 1, source_dir.path.string()));
  ASSERT_TRUE(source.Run());
  RunOptions o = Quiet("etd3", 1);
  o.init_from = source_dir.path.string();
  const std::string m = Message([&] { Trainer t(TinyConfig(), o); });
  EXPECT_NE(m.find("init: "), std::string::npos) << m;
  EXPECT_NE(m.find("its observation and action shapes (map 8 x 8 (1 channel)"), std::string::npos)
      << m;
  EXPECT_NE(m.find("differ from this run's (map"), std::string::npos) << m;
  o.init_from = (source_dir.path / "nothing").string();
  EXPECT_NE(Message([&] { Trainer t(TinyConfig(), o); }).find("no such run folder"),
            std::string::npos);
}

TEST(CheckpointExtensionTest, ChannelsEnvironmentsRatioAndInitRoundTrip) {
  Checkpoint c;
  c.library_version = "x";
  c.algorithm = "etd3";
  c.config_yaml = "seed: 0\n";
  c.shape = ObservationShape{16, 4, 5, 3, 2};
  c.update_transitions = 17;
  c.extra_env_states = {"a", "bc"};
  c.init_from = "/runs/generalist/checkpoint.bin";
  const Checkpoint r = ReadCheckpointBytes(WriteCheckpointBytes(c), "mem");
  EXPECT_EQ(r.shape, c.shape);
  EXPECT_EQ(r.update_transitions, 17);
  EXPECT_EQ(r.extra_env_states, c.extra_env_states);
  EXPECT_EQ(r.init_from, c.init_from);
  // The defaults add nothing to the file.
  Checkpoint d = c;
  d.shape.map_channels = 1;
  d.update_transitions = 0;
  d.extra_env_states.clear();
  d.init_from.clear();
  EXPECT_EQ(WriteCheckpointBytes(c).size(),
            WriteCheckpointBytes(d).size() + 3 * 8 + 4 + 1 + 4 + 2 + 4 + c.init_from.size());
}

}  // namespace
}  // namespace uavrelay::rl
