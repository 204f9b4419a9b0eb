// The checkpoint of a training run (checkpoint.bin of a run folder): one
// checksummed little-endian binary, magic "UAVRCKPT", format version 1,
// holding
//   library version, algorithm, seed, the resolved configuration (exact
//   YAML), the observation shape,
//   counters: episodes done, environment steps, training wall time,
//   the agent (Td3Agent::Save: networks, targets, Adam moments, counters,
//   its RNG), the replay memory (contents, priorities, beta schedule), the
//   environment state (episode stream, PCA basis and unfitted maps), the
//   action and replay-sampling RNG states, and the episode history;
//   then, only when one of them differs from its default (so a file of a
//   one-environment, one-channel, integer-ratio run is as before): the
//   map channels of the shape, the transitions counted by a fractional
//   agent.updates_per_step, the states of environments 1 .. N - 1 of a
//   train.num_envs = N run (environment 0's is env_state), and the
//   checkpoint a fine-tuned run started from.
// Read checks magic, version, every length and the checksum, so a corrupt,
// truncated or foreign file is a uavrelay::Error naming the path, never a
// crash. No LibTorch in this header.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "uavrelay/rl/td3.hpp"
#include "uavrelay/rl/trainer.hpp"

namespace uavrelay::rl {

struct Checkpoint {
  std::string library_version;
  std::string algorithm;
  std::uint64_t seed = 0;
  std::string config_yaml;  // ConfigToYaml of the resolved configuration
  ObservationShape shape;
  std::int64_t episodes_done = 0;
  std::int64_t total_steps = 0;
  double wall_time_s = 0.0;
  std::string agent_state;   // Td3Agent::Save
  std::string replay_state;  // ReplayMemory::Save, its own checksummed blob
  std::string env_state;     // Environment::SaveState
  std::string action_rng;    // std::mt19937_64 as text (operator<<)
  std::string replay_rng;
  std::vector<EpisodeRecord> history;
  // Transitions past the warm-up counted for a fractional
  // agent.updates_per_step (0 otherwise).
  std::int64_t update_transitions = 0;
  std::vector<std::string> extra_env_states;  // Environment::SaveState, environments 1 .. N - 1
  std::string init_from;                      // RunOptions::init_from, resolved; "" none
};

std::string WriteCheckpointBytes(const Checkpoint& checkpoint);
// `source` names the file in errors.
Checkpoint ReadCheckpointBytes(const std::string& bytes, const std::string& source);
// Atomically (temporary file in the same folder, then rename).
void SaveCheckpointFile(const Checkpoint& checkpoint, const std::string& path);
Checkpoint LoadCheckpointFile(const std::string& path);
// A run folder (its checkpoint.bin) or a checkpoint file's path.
std::string ResolveCheckpointPath(const std::string& run_folder_or_checkpoint);

}  // namespace uavrelay::rl
