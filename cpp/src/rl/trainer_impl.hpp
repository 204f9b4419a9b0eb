// Internal: the state of a Trainer (trainer.hpp) behind its pimpl, shared
// by the one-environment loop, run folder and checkpoints (trainer.cpp), the
// lockstep rounds of train.num_envs > 1 (trainer_round.cpp) and the
// initialisation from another run (trainer_init.cpp). No LibTorch.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "uavrelay/env/env.hpp"
#include "uavrelay/io/folder_lock.hpp"
#include "uavrelay/replay/replay.hpp"
#include "uavrelay/rl/checkpoint.hpp"
#include "uavrelay/rl/td3.hpp"
#include "uavrelay/rl/trainer.hpp"

namespace uavrelay::rl {

struct Trainer::Impl {
  RunOptions run;
  Config config;  // resolved
  std::uint64_t seed = 0;
  AgentOptions agent_options;
  TrainOptions train_options;
  std::unique_ptr<Environment> env;
  // Environments 1 .. N - 1 of train.num_envs = N (environment 0 is env).
  std::vector<std::unique_ptr<Environment>> extra_envs;
  std::unique_ptr<Environment> eval_env;  // built at the first evaluation
  std::unique_ptr<ReplayMemory> replay;
  std::unique_ptr<Td3Agent> agent;
  ObservationShape shape;
  std::mt19937_64 action_rng, replay_rng;
  std::int64_t episodes_done = 0;
  std::int64_t total_steps = 0;
  double wall_before = 0.0;  // training seconds of earlier sessions (resume)
  std::vector<EpisodeRecord> history;
  ReplayBatch batch;
  std::vector<float> action;
  // Transitions past the warm-up, counted for a fractional
  // agent.updates_per_step (UpdatesDue).
  std::int64_t update_transitions = 0;
  std::optional<FolderLock> lock;  // of out_dir, from construction to Close or completion
  bool closed = false;

  std::filesystem::path Path(const char* file) const {
    return std::filesystem::path(run.out_dir) / file;
  }

  // The run's configuration, agent and train options (trainer.hpp).
  void Resolve(const Config& requested);
  // The environments, agent and replay memory of a new run.
  void Build();
  // Environment i of train.num_envs (0: env).
  Environment& Env(int i) { return i == 0 ? *env : *extra_envs[i - 1]; }
  Checkpoint MakeCheckpoint() const;
  void Restore(const std::string& path);
  // RunOptions::init_from: the networks (actor, critics, targets) of
  // another run's checkpoint (trainer_init.cpp).
  void InitFrom(const std::string& run_folder_or_checkpoint);
  void WriteRunJson() const;

  // The checkpoint first, then episodes.csv: a failed write (a full disk)
  // leaves both as they were, and the error says which file, why, and what
  // the run folder still holds.
  void WriteOutputs(bool checkpoint) const;

  [[noreturn]] void Fault(std::int64_t episode, int step, const std::string& what) const;

  // Mean return and last-step min user power over the evaluation episodes.
  std::pair<double, double> EvaluateNow();

  // Uniform UAV positions over the area and the height band, from the
  // action stream (agent.warmup_start: random or mixed).
  std::vector<Point3> RandomStart();

  // Phi(s) of agent.reward_shaping: potential, from r3 at s.
  double Potential(double r3) const {
    return config.env.reward.c3 * r3 / (1.0 - agent_options.gamma);
  }

  // The losses of an episode's updates, for its record.
  struct LossSums {
    double critic = 0.0, actor = 0.0;
    std::int64_t critic_n = 0, actor_n = 0;
  };

  // agent.updates_per_step updates from the replay, once past the warm-up and
  // with a batch's worth of transitions; PER priorities updated.
  void Updates(std::int64_t episode, int step, LossSums* sums);
  // The number of updates due after one more transition past the warm-up
  // (agent.updates_per_step; rl/update_ratio.hpp).
  std::int64_t UpdatesDue();

  // The action of this step into `action`: warm-up draws (a new one at steps
  // 1, 1 + k, ... of the episode, held in between), else pi(s) + noise.
  void ChooseAction(const Observation& obs, int step);

  // The record's means, losses, counters and evaluation once the episode of
  // `steps` steps has ended.
  void FinishRecord(int steps, const LossSums& sums, EpisodeRecord* rec);

  // One training episode; false when should_stop ended it.
  bool Episode(const std::chrono::steady_clock::time_point& session_start);
  // One round of train.num_envs > 1 episodes in lockstep, records appended
  // in environment order; false when should_stop ended it
  // (trainer_round.cpp).
  bool Round(const std::chrono::steady_clock::time_point& session_start);
};

}  // namespace uavrelay::rl
