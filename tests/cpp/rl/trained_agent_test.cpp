// TrainedAgent and Evaluate (cpp/include/uavrelay/rl/trained_agent.hpp): a
// loaded checkpoint acts as the trainer's agent did, on an environment in
// the checkpoint's state, and the evaluation's oracle comparison holds its
// invariants (the oracle starts from the final positions, so it is never
// worse). No LibTorch here.
#include "uavrelay/rl/trained_agent.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "uavrelay/error.hpp"
#include "uavrelay/rl/checkpoint.hpp"
#include "uavrelay/rl/trainer.hpp"

namespace uavrelay::rl {
namespace {

namespace fs = std::filesystem;

struct TinyRun {
  fs::path dir;
  explicit TinyRun(const std::string& algo) {
    static std::atomic<int> counter{0};
    dir = fs::temp_directory_path() / ("uavrelay_trained_agent_test_" + std::to_string(::getpid()) +
                                       "_" + std::to_string(counter++));
    fs::remove_all(dir);
    const Config config = DefaultConfig(
        {"env.grid.cells=8", "env.users.count=3", "env.episode.steps=6", "env.pca.warmup_maps=8",
         "env.pca.fit_batch_maps=4", "env.reward.r3=normalised_min",
         "agent.conv_channels=[4, 4, 4]", "agent.dense=[16, 16]", "agent.warmup_steps=6",
         "agent.batch_size=8", "agent.replay_capacity=500", "train.eval_every=0"});
    RunOptions o;
    o.algorithm = algo;
    o.seed = 5;
    o.episodes = 4;
    o.out_dir = dir.string();
    o.progress = ProgressMode::kNone;
    trainer = std::make_unique<Trainer>(config, o);
    trainer->Run();
  }
  ~TinyRun() { fs::remove_all(dir); }
  std::unique_ptr<Trainer> trainer;
};

TEST(TrainedAgentTest, LoadsWhatTheTrainerHad) {
  for (const std::string algo : {"td3", "td3_pca", "etd3"}) {
    TinyRun run(algo);
    TrainedAgent a = TrainedAgent::Load(run.dir.string());
    EXPECT_EQ(a.algorithm(), algo);
    EXPECT_EQ(a.seed(), 5u);
    EXPECT_EQ(a.episodes_trained(), 4);
    EXPECT_EQ(a.source(), (run.dir / kCheckpointFile).string());
    EXPECT_TRUE(a.config() == run.trainer->config());
    EXPECT_EQ(a.agent().Parameters(NetworkRole::kActor),
              run.trainer->agent().Parameters(NetworkRole::kActor));
    // The environment in the checkpoint's state gives the observation the
    // trainer's environment gives next (same episode stream and PCA basis).
    std::unique_ptr<Environment> env = a.MakeEnvironment();
    Environment copy(run.trainer->config());
    copy.LoadState(run.trainer->environment().SaveState(), "trainer");
    const Observation& o1 = env->Reset();
    const Observation& o2 = copy.Reset();
    EXPECT_TRUE(o1.map == o2.map) << algo;
    EXPECT_EQ(o1.vector, o2.vector);
    std::mt19937_64 rng(0);
    const std::vector<float> act = a.Act(o1, false, rng);
    EXPECT_EQ(act, a.Act(o1, false, rng));  // greedy: deterministic
    EXPECT_EQ(act.size(), 3u);
    for (float v : act) EXPECT_LE(std::abs(v), 1.0f);
    // A second load acts the same.
    TrainedAgent b = TrainedAgent::Load((run.dir / kCheckpointFile).string());
    EXPECT_EQ(b.Act(o1, false, rng), act);
  }
}

TEST(TrainedAgentTest, WrongObservationsAreClearErrors) {
  TinyRun run("etd3");
  TrainedAgent a = TrainedAgent::Load(run.dir.string());
  std::mt19937_64 rng(0);
  const ObservationShape s = a.shape();
  std::vector<float> map(static_cast<std::size_t>(s.map_rows * s.map_cols), 0.0f);
  std::vector<float> vec(static_cast<std::size_t>(s.vector_size), 0.5f);
  EXPECT_NO_THROW(a.Act(map.data(), s.map_rows, s.map_cols, vec.data(), s.vector_size, false, rng));
  try {
    a.Act(map.data(), s.map_rows, s.map_cols - 1, vec.data(), s.vector_size, false, rng);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("as in training"), std::string::npos) << e.what();
  }
  map[3] = NAN;
  try {
    a.Act(map.data(), s.map_rows, s.map_cols, vec.data(), s.vector_size, false, rng);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "observation map[3]: must be finite, got nan");
  }
  EXPECT_THROW(TrainedAgent::Load((run.dir / "missing").string()), Error);
  EXPECT_THROW(TrainedAgent::Load((run.dir / kEpisodesFile).string()), Error);
}

TEST(TrainedAgentTest, EvaluationAgainstTheOracle) {
  TinyRun run("etd3");
  TrainedAgent a = TrainedAgent::Load(run.dir.string());
  EvaluationOptions o;
  o.episodes = 2;
  o.oracle_options.grid_xy = 4;
  o.oracle_options.grid_z = 2;
  o.oracle_options.refinements = 1;
  const EvaluationResult r = Evaluate(a, o);
  ASSERT_EQ(r.episodes.size(), 2u);
  double sum = 0.0;
  for (const EvaluationEpisode& e : r.episodes) {
    EXPECT_EQ(e.steps, 6);
    EXPECT_NEAR(e.mean_reward * 6, e.episode_return, 1e-9);
    ASSERT_EQ(e.final_uavs.size(), 1u);
    ASSERT_EQ(e.oracle_uavs.size(), 1u);
    // The oracle starts from the final positions: never worse.
    EXPECT_GE(e.min_power_gap_db, 0.0);
    EXPECT_GE(e.oracle_hover_reward, e.final_hover_reward - 1e-12);
    EXPECT_GT(e.oracle_hover_reward, 0.0);
    EXPECT_LE(e.oracle_fraction, 1.0 + 1e-12);
    EXPECT_NEAR(e.oracle_fraction, e.final_hover_reward / e.oracle_hover_reward, 1e-12);
    sum += e.episode_return;
  }
  EXPECT_NEAR(r.mean_return, sum / 2, 1e-9);
  // The trainer's evaluation seeds: the first one is the trainer's.
  EXPECT_EQ(r.episodes[0].seed, EvaluationSeed(5, 0));
  // Deterministic.
  const EvaluationResult again = Evaluate(a, o);
  EXPECT_EQ(again.mean_return, r.mean_return);
  o.oracle = false;
  const EvaluationResult plain = Evaluate(a, o);
  EXPECT_TRUE(std::isnan(plain.mean_oracle_fraction));
  EXPECT_EQ(plain.mean_return, r.mean_return);
  o.episodes = 0;
  EXPECT_THROW(Evaluate(a, o), std::invalid_argument);
}

}  // namespace
}  // namespace uavrelay::rl
