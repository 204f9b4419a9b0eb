// VectorEnvironment: N environments stepped in parallel threads, each with
// its own seed (config.seed + i), the EnvPool idea, for fast evaluation and
// Monte-Carlo runs.
//
// Step takes an (N, action_size) action block and steps every environment
// on an OpenMP thread (each environment's coverage map then runs on that
// one thread). Autoreset: an environment whose episode ended is reset in
// the same call; its returned observation is the first of the new episode
// and the last one of the old episode is kept in final_observation(i);
// info(i) is the info of the step that ended it.
//
// Every environment is a full Environment with seed config.seed + i (its
// own per-run scenario and episode streams) on one shared terrain
// (env.terrain.seed, or config.seed) and with one PCA basis: every
// compressor is warmed up from config.seed, so observations share a shape
// and an encoding. With env.pca.fit_while_acting each environment then
// updates its own copy of the basis (the count stays frozen); set it to
// false for evaluation when the encodings must stay identical. The loops
// run with OpenBLAS limited to one thread (process-wide, restored after
// each call; see vector_env.cpp). Results are bitwise those of the
// environments stepped one after another, whatever the thread count.
#pragma once

#include <vector>

#include "uavrelay/env/env.hpp"

namespace uavrelay {

class VectorEnvironment {
 public:
  // num_envs >= 1; num_threads 0 = OpenMP's default.
  VectorEnvironment(const Config& config, int num_envs, int num_threads = 0);

  int num_envs() const { return static_cast<int>(envs_.size()); }
  Environment& env(int i) { return envs_.at(i); }
  const Environment& env(int i) const { return envs_.at(i); }

  // Resets every environment; seed (optional) gives environment i seed + i.
  void Reset(std::optional<std::uint64_t> seed = std::nullopt);
  // actions: num_envs * action_size values, row-major.
  void Step(const float* actions, std::size_t size);

  // Results of the last Reset/Step, per environment.
  const std::vector<double>& rewards() const { return rewards_; }
  const std::vector<std::uint8_t>& terminated() const { return terminated_; }
  const std::vector<std::uint8_t>& truncated() const { return truncated_; }
  const Observation& observation(int i) const { return envs_.at(i).observation(); }
  const StepInfo& info(int i) const { return infos_.at(i); }
  // The observation that ended the episode of environment i in the last
  // Step (valid when truncated()[i]).
  const Observation& final_observation(int i) const { return finals_.at(i); }

 private:
  std::vector<Environment> envs_;
  int num_threads_;
  std::vector<double> rewards_;
  std::vector<std::uint8_t> terminated_, truncated_;
  std::vector<StepInfo> infos_;
  std::vector<Observation> finals_;
};

}  // namespace uavrelay
