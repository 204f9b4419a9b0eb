// Trainer: the training loop, run folder, checkpoints and resume
// (cpp/include/uavrelay/rl/trainer.hpp), on tiny configurations that train
// in seconds. No LibTorch here.
#include "uavrelay/rl/trainer.hpp"

#include <gtest/gtest.h>
#include <malloc.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "rl/caching_allocator.hpp"
#include "rl/trainer_fixtures.hpp"
#include "test_messages.hpp"
#include "uavrelay/env/env.hpp"
#include "uavrelay/error.hpp"
#include "uavrelay/io/folder_lock.hpp"
#include "uavrelay/replay/replay.hpp"
#include "uavrelay/rl/checkpoint.hpp"
#include "uavrelay/rl/runtime.hpp"
#include "uavrelay/rl/td3.hpp"
#include "uavrelay/rl/trained_agent.hpp"
#include "uavrelay/runtime.hpp"

namespace uavrelay::rl {
namespace {

namespace fs = std::filesystem;

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

using uavrelay::test::MessageOf;

TEST(TrainerTest, ResolvesTheAlgorithmsObservationAndSeed) {
  for (const auto& [algo, mode] : std::vector<std::pair<std::string, std::string>>{
           {"td3", "raw"}, {"td3_pca", "pca"}, {"etd3", "pca_stack"}}) {
    Trainer t(TinyConfig(), Quiet(algo, 3));
    EXPECT_EQ(t.config().env.observation.mode, mode) << algo;
    EXPECT_EQ(t.config().seed, 3);
    EXPECT_EQ(t.train_options().episodes, 3);
    EXPECT_EQ(t.agent_options().per, algo == "etd3");
    EXPECT_EQ(t.replay().prioritized(), algo == "etd3");
    EXPECT_EQ(t.replay().options().stack_depth, algo == "etd3" ? 4 : 1);
  }
  // Ablation in one line: E-TD3 without the stack.
  Trainer t(TinyConfig({"agent.etd3.observation=pca"}), Quiet("etd3", 1));
  EXPECT_EQ(t.config().env.observation.mode, "pca");
  EXPECT_TRUE(t.agent_options().per);
}

TEST(TrainerTest, TrainsAndRecordsEveryEpisode) {
  for (const std::string algo : {"td3", "td3_pca", "etd3"}) {
    Trainer t(TinyConfig(), Quiet(algo, 4));
    EXPECT_TRUE(t.Run());
    const auto& h = t.history();
    ASSERT_EQ(h.size(), 4u) << algo;
    for (std::size_t i = 0; i < h.size(); ++i) {
      EXPECT_EQ(h[i].episode, static_cast<std::int64_t>(i + 1));
      EXPECT_EQ(h[i].steps, 10);
      EXPECT_EQ(h[i].total_steps, 10 * static_cast<std::int64_t>(i + 1));
      EXPECT_NEAR(h[i].mean_reward * 10, h[i].episode_return, 1e-9);
      EXPECT_GE(h[i].coverage, 0.0);
      EXPECT_LE(h[i].coverage, 1.0);
      EXPECT_TRUE(std::isfinite(h[i].min_user_power_dbm));
      // Evaluations after episodes 2 and 4 only.
      EXPECT_EQ(std::isnan(h[i].eval_return), (i + 1) % 2 != 0) << algo << " " << i;
    }
    // Warm-up of 20 steps: no update in episodes 1-2, then one per step.
    EXPECT_TRUE(std::isnan(h[0].critic_loss));
    EXPECT_EQ(h[1].updates, 0);
    EXPECT_EQ(h[2].updates, 10);
    EXPECT_EQ(h[3].updates, 20);
    EXPECT_TRUE(std::isfinite(h[3].critic_loss));
    EXPECT_TRUE(std::isfinite(h[3].actor_loss));
    EXPECT_EQ(t.agent().updates(), 20);
    EXPECT_EQ(t.agent().actor_updates(), 10);  // policy delay 2
  }
}

TEST(TrainerTest, ETd3NoiseDecaysPerEpisode) {
  Trainer t(TinyConfig(), Quiet("etd3", 3));
  t.Run();
  const auto& h = t.history();
  EXPECT_DOUBLE_EQ(h[0].exploration_sigma, 0.1);
  EXPECT_DOUBLE_EQ(h[1].exploration_sigma, 0.1 * 0.99);
  EXPECT_NEAR(h[2].exploration_sigma, 0.1 * 0.99 * 0.99, 1e-15);
  Trainer plain(TinyConfig(), Quiet("td3", 2));
  plain.Run();
  EXPECT_DOUBLE_EQ(plain.history()[1].exploration_sigma, 0.1);
}

// The replay's transitions in the order they were written (slot order),
// read back by sampling until every slot was drawn; each row holds the
// action, the state's vector and the stored reward.
struct Transition {
  std::vector<float> action, vector;
  float reward = 0.0f;
};
std::vector<Transition> TransitionsInOrder(ReplayMemory replay) {
  const int n = static_cast<int>(replay.size());
  const int actions = 3, vec = replay.options().vector_size;
  std::mt19937_64 rng(5);
  ReplayBatch batch;
  std::map<std::int64_t, Transition> by_slot;
  for (int draw = 0; draw < 60 && static_cast<int>(by_slot.size()) < n; ++draw) {
    replay.Sample(n, rng, batch);
    for (int b = 0; b < batch.size; ++b) {
      Transition& t = by_slot[batch.indices[b]];
      t.action.assign(batch.actions.begin() + actions * b,
                      batch.actions.begin() + actions * (b + 1));
      t.vector.assign(batch.vectors.begin() + vec * b, batch.vectors.begin() + vec * (b + 1));
      t.reward = batch.rewards[b];
    }
  }
  std::vector<Transition> out;
  for (auto& [slot, t] : by_slot) out.push_back(std::move(t));
  return out;
}

// Every warm-up transition is written in order, so the i-th smallest slot
// number is step i % 10 of episode i / 10: with a hold of 4 the actions of
// steps 1-4, 5-8 and 9-10 of each episode are one draw each.
TEST(TrainerTest, WarmupHoldsEachRandomActionForItsSteps) {
  for (const int hold : {1, 4}) {
    Trainer t(TinyConfig({"agent.warmup_hold_steps=" + std::to_string(hold)}), Quiet("td3", 2));
    ASSERT_TRUE(t.Run());
    const std::vector<Transition> tr = TransitionsInOrder(t.replay());
    ASSERT_EQ(tr.size(), 20u);
    std::vector<std::vector<float>> action;
    for (const Transition& x : tr) action.push_back(x.action);
    for (int i = 0; i < 20; ++i) ASSERT_EQ(action[i].size(), 3u) << "transition " << i;
    for (int i = 1; i < 20; ++i) {
      const bool same_draw = i % 10 != 0 && (i % 10) / hold == (i % 10 - 1) / hold;
      EXPECT_EQ(action[i] == action[i - 1], same_draw) << "hold " << hold << ", transition " << i;
    }
  }
  // The configuration itself rejects it, before a trainer is built.
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] { TinyConfig({"agent.warmup_hold_steps=0"}); }),
            "agent.warmup_hold_steps: must be >= 1, got 0");
}

// Slot 10 e holds the first transition of episode e; its state is the
// reset observation, whose vector[3..5] is the UAV's normalised position.
// With agent.warmup_start=random the two warm-up episodes start at uniform
// positions (with mixed only the second), the later ones above the BS as
// env.uavs.start says.
TEST(TrainerTest, WarmupStartRandomExploresOnlyTheWarmupEpisodes) {
  for (const std::string mode : {"env", "random", "mixed"}) {
    Trainer t(TinyConfig({"agent.warmup_start=" + mode}), Quiet("td3", 4));
    ASSERT_TRUE(t.Run());
    const std::vector<Transition> tr = TransitionsInOrder(t.replay());
    ASSERT_EQ(tr.size(), 40u);
    std::vector<std::vector<float>> state;
    for (const Transition& x : tr) state.push_back(x.vector);
    for (int e = 0; e < 4; ++e) {
      const std::vector<float>& v = state[10 * e];
      const bool above_bs = v[3] == v[0] && v[4] == v[1];
      const bool random = e < 2 && (mode == "random" || (mode == "mixed" && e == 1));
      EXPECT_EQ(above_bs, !random) << mode << ", episode " << e;
    }
    // Each warm-up episode draws its own start.
    if (mode != "env") EXPECT_NE(state[0], state[10]);
  }
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] {
              TinyConfig({"agent.warmup_start=corner"});
            }).rfind("agent.warmup_start: must be one of env, random, mixed, got ", 0),
            0u);
}

// The replay's rewards are the environment's, or with
// agent.reward_shaping=potential r + gamma Phi(s') - Phi(s), Phi(s) =
// c3 r3(s) / (1 - gamma): replayed step by step on an environment of the
// run's resolved configuration, with the replay's actions.
TEST(TrainerTest, PotentialShapingStoresTheShapedRewards) {
  for (const std::string mode : {"none", "potential"}) {
    Trainer t(TinyConfig({"agent.reward_shaping=" + mode, "agent.gamma=0.9", "env.reward.c3=2",
                          "agent.warmup_start=env"}),
              Quiet("td3", 3));
    ASSERT_TRUE(t.Run());
    const std::vector<Transition> tr = TransitionsInOrder(t.replay());
    ASSERT_EQ(tr.size(), 30u);
    Environment env(t.config());
    auto it = tr.begin();
    for (int e = 0; e < 3; ++e) {
      double episode_return = 0.0;
      env.Reset();
      double phi = 2.0 * env.info().power.r3 / (1.0 - 0.9);
      for (int k = 0; k < 10; ++k, ++it) {
        const float stored = it->reward;
        const auto r = env.Step(it->action.data(), 3);
        const double next = 2.0 * r.info.power.r3 / (1.0 - 0.9);
        const double expected = mode == "none" ? r.reward : r.reward + 0.9 * next - phi;
        EXPECT_FLOAT_EQ(stored, static_cast<float>(expected)) << mode << " " << e << " " << k;
        phi = next;
        episode_return += r.reward;
      }
      // Episode returns stay the environment's.
      EXPECT_DOUBLE_EQ(t.history()[e].episode_return, episode_return) << mode << " " << e;
    }
  }
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] {
              TinyConfig({"agent.reward_shaping=potential", "agent.gamma=1"});
            }),
            "agent.reward_shaping: potential needs agent.gamma < 1, got gamma 1");
}

TEST(TrainerTest, SameSeedSameNumbersOtherSeedOtherNumbers) {
  Trainer a(TinyConfig(), Quiet("etd3", 3)), b(TinyConfig(), Quiet("etd3", 3));
  a.Run();
  b.Run();
  ExpectSameHistory(a.history(), b.history());
  RunOptions other = Quiet("etd3", 3);
  other.seed = 4;
  Trainer c(TinyConfig(), other);
  c.Run();
  EXPECT_NE(a.history()[2].episode_return, c.history()[2].episode_return);
}

// A Trainer tunes the process's allocators when built (train.tune_allocator,
// default true), unless told not to. Each case in a fresh process: the death
// test runs it alone in a new copy of the binary.
TEST(TrainerTest, TunesTheAllocatorUnlessTheTrainOptionSaysNot) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const auto tuned_after = [](const std::vector<std::string>& extra) {
    Trainer t(TinyConfig(extra), Quiet("td3", 1));
    t.Run();
    return AllocatorTuned() || internal::CachingCpuAllocatorInstalled();
  };
  EXPECT_EXIT(std::exit(tuned_after({"train.tune_allocator=false"}) ? 1 : 0),
              testing::ExitedWithCode(0), "");
  // By default it tunes, as TuneAllocator can in this process.
  const char* setting = std::getenv("UAVRELAY_MALLOC");
  const bool can_tune = (setting == nullptr || std::string(setting) != "default") &&
                        mallopt(M_TRIM_THRESHOLD, 1 << 30) == 1;
  if (can_tune) {
    EXPECT_EXIT(std::exit(tuned_after({}) ? 0 : 1), testing::ExitedWithCode(0), "");
  }
}

TEST(TrainerTest, RunFolderHoldsRunJsonCsvAndCheckpoint) {
  TempDir dir;
  Trainer t(TinyConfig(), Quiet("td3_pca", 3, dir.path.string()));
  t.Run();
  const std::string json = ReadText(dir / kRunFile);
  for (const char* key :
       {"\"algorithm\": \"td3_pca\"", "\"seed\": 3", "\"library_version\"", "\"config\"",
        "\"config_yaml\"", "\"cells\": 8", "\"agent\"", "\"train\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key << "\n" << json;
  }
  EXPECT_FALSE(BlasCore().empty());  // LibTorch's BLAS is OpenBLAS (install-deps.sh)
  EXPECT_NE(json.find("\"blas_core\": \"" + BlasCore() + "\""), std::string::npos) << json;
  const std::string csv = ReadText(dir / kEpisodesFile);
  EXPECT_EQ(csv, EpisodesCsv(t.history()));
  std::istringstream lines(csv);
  std::string header, line;
  std::getline(lines, header);
  EXPECT_EQ(header.rfind("episode,steps,return,mean_reward,r1,r2,r3", 0), 0u) << header;
  int rows = 0;
  while (std::getline(lines, line)) ++rows;
  EXPECT_EQ(rows, 3);
  const Checkpoint c = LoadCheckpointFile(dir / kCheckpointFile);
  EXPECT_EQ(c.episodes_done, 3);
  EXPECT_EQ(c.algorithm, "td3_pca");
  EXPECT_EQ(c.seed, 3u);
  // No temporary files left behind.
  for (const auto& e : fs::directory_iterator(dir.path)) {
    EXPECT_NE(e.path().extension(), ".tmp") << e.path();
  }
}

TEST(TrainerTest, ResumedRunEqualsUninterruptedOne) {
  for (const std::string algo : {"td3", "etd3"}) {
    TempDir full_dir, split_dir;
    Trainer full(TinyConfig(), Quiet(algo, 5, full_dir.path.string()));
    ASSERT_TRUE(full.Run());
    {
      // Interrupted in the middle of episode 4 (the checkpoint after 3 stays).
      RunOptions o = Quiet(algo, 5, split_dir.path.string());
      int steps = 0;
      o.should_stop = [&steps] { return ++steps > 35; };
      Trainer first(TinyConfig(), o);
      EXPECT_FALSE(first.Run());
      EXPECT_EQ(first.episodes_done(), 3);
      EXPECT_EQ(LoadCheckpointFile(split_dir / kCheckpointFile).episodes_done, 3);
    }
    RunOptions o = Quiet(algo, 5, split_dir.path.string());
    o.resume = true;
    Trainer resumed(TinyConfig(), o);
    EXPECT_EQ(resumed.episodes_done(), 3);
    ASSERT_TRUE(resumed.Run());
    ExpectSameHistory(full.history(), resumed.history());
    EXPECT_EQ(ReadText(full_dir / kCheckpointFile).size(),
              ReadText(split_dir / kCheckpointFile).size());
    // Identical networks: identical actions.
    TrainedAgent a = TrainedAgent::Load(full_dir.path.string());
    TrainedAgent b = TrainedAgent::Load(split_dir.path.string());
    EXPECT_EQ(a.agent().Parameters(NetworkRole::kActor), b.agent().Parameters(NetworkRole::kActor));
    EXPECT_EQ(a.agent().Parameters(NetworkRole::kCriticTargets),
              b.agent().Parameters(NetworkRole::kCriticTargets));
  }
}

TEST(TrainerTest, ARunCanBeExtendedOnResume) {
  TempDir full_dir, split_dir;
  Trainer full(TinyConfig(), Quiet("etd3", 4, full_dir.path.string()));
  full.Run();
  Trainer first(TinyConfig(), Quiet("etd3", 2, split_dir.path.string()));
  first.Run();
  RunOptions o = Quiet("etd3", 4, split_dir.path.string());
  o.resume = true;
  Trainer more(TinyConfig(), o);
  more.Run();
  ExpectSameHistory(full.history(), more.history());
  // Resuming a finished run does nothing.
  Trainer done(TinyConfig(), o);
  EXPECT_TRUE(done.Run());
  EXPECT_EQ(done.history().size(), 4u);
}

// One writer per run folder: a second Trainer on it is refused (naming
// this process's pid) until the first completes its run or is closed.
TEST(TrainerTest, ASecondTrainerOnTheRunFolderIsRefused) {
  TempDir dir;
  Trainer first(TinyConfig(), Quiet("td3", 2, dir.path.string()));
  EXPECT_TRUE(fs::exists(dir / kLockFile));
  RunOptions o = Quiet("td3", 2, dir.path.string());
  const std::string msg = MessageOf([&] { Trainer second(TinyConfig(), o); });
  EXPECT_NE(
      msg.find(dir.path.string() + ": in use by another writer, pid " + std::to_string(::getpid())),
      std::string::npos)
      << msg;
  first.Close();
  EXPECT_FALSE(fs::exists(dir / kLockFile));
  EXPECT_NE(MessageOf([&] { first.Run(); }).find("this Trainer was closed"), std::string::npos);
  Trainer second(TinyConfig(), o);  // nothing written yet: a fresh run
  EXPECT_TRUE(second.Run());
  EXPECT_FALSE(fs::exists(dir / kLockFile));  // released once the run is complete
  o.resume = true;
  Trainer third(TinyConfig(), o);
  EXPECT_TRUE(third.Run());
}

TEST(TrainerTest, RunFolderMistakesAreClearErrors) {
  TempDir dir;
  EXPECT_NE(MessageOf([&] {
              RunOptions o = Quiet("etd3", 2, dir.path.string());
              o.resume = true;
              Trainer t(TinyConfig(), o);
            }).find("nothing to resume"),
            std::string::npos);
  Trainer(TinyConfig(), Quiet("etd3", 1, dir.path.string())).Run();
  EXPECT_NE(MessageOf([&] {
              Trainer t(TinyConfig(), Quiet("etd3", 2, dir.path.string()));
            }).find("already holds a training run"),
            std::string::npos);
  RunOptions o = Quiet("etd3", 2, dir.path.string());
  o.resume = true;
  // Another configuration, algorithm or seed.
  const std::string msg = MessageOf([&] { Trainer t(TinyConfig({"env.users.count=4"}), o); });
  EXPECT_NE(msg.find("another configuration"), std::string::npos) << msg;
  EXPECT_NE(msg.find("count: 3"), std::string::npos) << msg;
  o.algorithm = "td3";
  EXPECT_NE(MessageOf([&] { Trainer t(TinyConfig(), o); }).find("etd3 run"), std::string::npos);
  o.algorithm = "etd3";
  o.seed = 9;
  EXPECT_NE(MessageOf([&] { Trainer t(TinyConfig(), o); }).find("seed 3"), std::string::npos);
  EXPECT_NE(MessageOf([&] { Trainer t(TinyConfig(), Quiet("ddpg", 1)); }).find("algo: must be"),
            std::string::npos);
  EXPECT_NE(MessageOf([&] {
              Trainer t(TinyConfig({"train.eval_every=-1"}), Quiet("td3", 1));
            }).find("train.eval_every: must be >= 0, got -1"),
            std::string::npos);
  EXPECT_NE(MessageOf([&] {
              Trainer t(TinyConfig({"train.episodez=3"}), Quiet("td3", 1));
            }).find("did you mean train.episodes"),
            std::string::npos);
}

TEST(TrainerTest, CorruptTruncatedAndForeignCheckpointsAreErrorsNotCrashes) {
  TempDir dir;
  Trainer(TinyConfig(), Quiet("etd3", 1, dir.path.string())).Run();
  const std::string path = dir / kCheckpointFile;
  const std::string good = ReadText(path);
  RunOptions o = Quiet("etd3", 2, dir.path.string());
  o.resume = true;
  auto expect_error = [&](const std::string& bytes, const char* what) {
    WriteText(path, bytes);
    bool threw = false;
    try {
      Trainer t(TinyConfig(), o);
    } catch (const Error& e) {
      threw = true;
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << what << ": " << e.what();
    }
    EXPECT_TRUE(threw) << what;
    EXPECT_THROW(TrainedAgent::Load(path), Error) << what;
  };
  std::string flipped = good;
  flipped[flipped.size() / 2] ^= 0x20;
  expect_error(flipped, "flipped byte");
  expect_error(good.substr(0, good.size() / 3), "truncated");
  expect_error("", "empty");
  expect_error("this is not a checkpoint at all, just some text\n", "foreign text");
  std::string foreign = good;
  foreign[4] = 'X';  // another magic
  expect_error(foreign, "foreign magic");
  WriteText(path, good);
  Trainer t(TinyConfig(), o);
  EXPECT_TRUE(t.Run());
}

TEST(TrainerTest, NonFiniteLossStopsWithEpisodeAndStepAndKeepsTheCheckpoint) {
  TempDir dir;
  // A learning rate that makes the critic's weights overflow in a few steps.
  const Config config = TinyConfig({"agent.critic_lr=1e38", "agent.actor_lr=1e38"});
  Trainer t(config, Quiet("td3", 20, dir.path.string()));
  std::string msg;
  try {
    t.Run();
  } catch (const TrainingError& e) {
    msg = e.what();
  }
  ASSERT_FALSE(msg.empty()) << "no TrainingError";
  EXPECT_NE(msg.find("training stopped at episode "), std::string::npos) << msg;
  EXPECT_NE(msg.find(", step "), std::string::npos) << msg;
  EXPECT_NE(msg.find("last good checkpoint"), std::string::npos) << msg;
  const Checkpoint c = LoadCheckpointFile(dir / kCheckpointFile);
  EXPECT_EQ(c.episodes_done, t.episodes_done());
  EXPECT_GE(c.episodes_done, 2);  // the warm-up episodes
  EXPECT_NO_THROW(TrainedAgent::Load(dir.path.string()));
}

TEST(TrainerTest, ProgressLinesAndBar) {
  std::string text;
  RunOptions o = Quiet("td3", 4);
  o.progress = ProgressMode::kLines;
  o.progress_writer = [&](const std::string& s) { text += s; };
  Trainer(TinyConfig(), o).Run();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 4) << text;
  EXPECT_NE(text.find("td3 seed 3 4/4 ep | return "), std::string::npos) << text;
  EXPECT_NE(text.find("ETA"), std::string::npos);
  EXPECT_NE(text.find("| eval "), std::string::npos);
  EXPECT_EQ(text.find('\r'), std::string::npos);
  text.clear();
  o.progress = ProgressMode::kAuto;
  o.progress_is_terminal = true;
  Trainer(TinyConfig(), o).Run();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\r'), 4) << text;
  EXPECT_NE(text.find("[####################] 4/4"), std::string::npos) << text;
  EXPECT_EQ(text.back(), '\n');
}

// E-TD3 learns: on a tiny scenario (10-step episodes on an 8 x 8 grid, one
// user, 3 km per step, the paper's reward with the normalised r3) its
// greedy policy after 40 episodes (400 steps) earns 1.2x a random policy's
// return on the trainer's evaluation episodes, summed over seeds 0-3
// (measured: 1.42x; 1.47x on seeds 4-7, which the scenario was not chosen
// on; a random policy about equals hovering here). With 3 users and 1 km
// per step 40 episodes learn nothing on either seed set (the policy stays
// at hovering). Learning rates are raised from Table 3's (1e-5 would need
// thousands of episodes); every E-TD3 switch (stack, PER, Huber, noise
// decay) is on.
TEST(TrainerTest, ETd3BeatsARandomPolicy) {
  const Config config = TinyConfig(
      {"env.reward.r3=normalised_min", "env.movement.max_vertical_m=10", "env.users.count=1",
       "env.movement.max_horizontal_m=3000", "train.eval_every=5", "train.eval_episodes=2",
       "agent.etd3.actor_lr=1e-3", "agent.etd3.critic_lr=1e-3", "agent.warmup_steps=100"});
  double trained_sum = 0.0, random_sum = 0.0;
  for (std::uint64_t seed = 0; seed < 4; ++seed) {
    RunOptions run = Quiet("etd3", 40);
    run.seed = seed;
    Trainer t(config, run);
    ASSERT_TRUE(t.Run());
    EXPECT_TRUE(t.agent_options().per && t.agent_options().huber);
    EXPECT_EQ(t.config().env.observation.mode, "pca_stack");
    // The random policy on the same evaluation episodes, 10 times each.
    Environment env(t.config());
    std::mt19937_64 rng(7);
    double random_return = 0.0;
    const int trials = 20;
    for (int k = 0; k < trials; ++k) {
      env.Reset(EvaluationSeed(t.seed(), k % 2));
      while (true) {
        const std::vector<float> a = t.agent().RandomAction(rng);
        const auto s = env.Step(a.data(), static_cast<int>(a.size()));
        random_return += s.reward;
        if (s.truncated || s.terminated) break;
      }
    }
    random_sum += random_return / trials;
    trained_sum += t.history().back().eval_return;
  }
  EXPECT_GT(trained_sum, 1.2 * random_sum)
      << "trained " << trained_sum / 4 << ", random policy " << random_sum / 4;
}

}  // namespace
}  // namespace uavrelay::rl
