// A trained agent loaded from a run folder or checkpoint, and its
// evaluation (`uavrelay evaluate`, uavrelay.Agent in Python). No LibTorch
// in this header.
//
// The agent acts on the observations of the environment it was trained
// with; for the PCA observations that means the PCA basis at the
// checkpoint, so MakeEnvironment() returns an environment of the run's
// configuration carrying the checkpoint's environment state.
#pragma once

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "uavrelay/config/agent_options.hpp"
#include "uavrelay/config/config.hpp"
#include "uavrelay/env/baselines.hpp"
#include "uavrelay/env/env.hpp"
#include "uavrelay/env/oracle.hpp"
#include "uavrelay/rl/td3.hpp"

namespace uavrelay::rl {

class TrainedAgent {
 public:
  // uavrelay::Error for a missing, corrupt, truncated or foreign checkpoint.
  static TrainedAgent Load(const std::string& run_folder_or_checkpoint);
  ~TrainedAgent();
  TrainedAgent(TrainedAgent&&) noexcept;
  TrainedAgent& operator=(TrainedAgent&&) noexcept;

  const Config& config() const;  // the run's resolved configuration
  const AgentOptions& agent_options() const;
  const std::string& algorithm() const;
  std::uint64_t seed() const;
  std::int64_t episodes_trained() const;
  const std::string& source() const;  // the checkpoint path
  const ObservationShape& shape() const;
  Td3Agent& agent();

  // pi(obs) (explore: plus the exploration noise of the checkpoint, from
  // rng). std::invalid_argument when the observation's shapes differ from
  // shape() (naming both).
  std::vector<float> Act(const Observation& observation, bool explore, std::mt19937_64& rng);
  std::vector<float> Act(const float* map, int map_rows, int map_cols, const float* vector,
                         int vector_size, bool explore, std::mt19937_64& rng);

  // An environment of config() in the checkpoint's state.
  std::unique_ptr<Environment> MakeEnvironment() const;

 private:
  TrainedAgent();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct EvaluationEpisode {
  std::uint64_t seed = 0;  // Reset seed of the episode
  int steps = 0;
  double episode_return = 0.0;
  double mean_reward = 0.0;
  double min_user_power_dbm = 0.0;  // at the last step
  double mean_user_power_dbm = 0.0;
  double coverage = 0.0;
  std::vector<Point3> final_uavs;  // grid frame, z above ground
  // The scenario oracle (oracle.hpp) on the episode's last scenario:
  // objective "r3" for the reward fraction, "min_power" for the power gap.
  double final_hover_reward = 0.0;  // c1 r1 + c3 r3 - penalty (in-bounds r1) at the final positions
  double oracle_hover_reward = 0.0;  // the same at the oracle's positions
  double oracle_fraction = 0.0;      // final_hover_reward / oracle_hover_reward
  double oracle_min_user_power_dbm = 0.0;
  double min_power_gap_db = 0.0;  // oracle's min power - final min power
  std::vector<Point3> oracle_uavs;
};

struct EvaluationOptions {
  int episodes = 10;  // >= 1
  bool explore = false;
  // Reset seeds DeriveSeed(seed, 104) + i as the trainer's evaluation, so the
  // numbers compare with eval_return of episodes.csv; other seeds give other
  // scenarios when users are redrawn per episode.
  std::uint64_t seed_offset = 0;
  bool oracle = true;
  OracleOptions oracle_options;
  // The random, hover and oracle-flight returns (baselines.hpp) over the
  // same episodes, on a second environment in the checkpoint's state.
  bool baselines = true;
};

struct EvaluationResult {
  std::vector<EvaluationEpisode> episodes;
  double mean_return = 0.0;
  double mean_oracle_fraction = 0.0;  // NaN without oracle
  double mean_min_power_gap_db = 0.0;
  // With options.baselines (else empty results and NaN):
  Baselines baselines;
  double oracle_flight_fraction = 0.0;  // mean_return / oracle flight's mean return
};

// Runs options.episodes episodes of the agent's policy on an environment in
// the checkpoint's state. std::invalid_argument for bad options.
EvaluationResult Evaluate(TrainedAgent& agent, const EvaluationOptions& options);

// The evaluation Reset seeds of a run seed (stream 104 of DeriveSeed).
std::uint64_t EvaluationSeed(std::uint64_t run_seed, std::int64_t episode_index);

}  // namespace uavrelay::rl
