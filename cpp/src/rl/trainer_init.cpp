// Fine-tuning: a new run whose networks start from another run's
// checkpoint (RunOptions::init_from, trainer.hpp). The actor, both critics
// and the three target networks are copied; the replay memory, the Adam
// moments and step counts, the update and episode counters (the E-TD3
// noise schedule), the random streams and the environment state stay this
// run's own, as a new run has them.
#include <filesystem>
#include <stdexcept>
#include <string>

#include "rl/trainer_impl.hpp"
#include "uavrelay/error.hpp"

namespace uavrelay::rl {

namespace {

std::string ShapeText(const ObservationShape& s) {
  return "map " + std::to_string(s.map_rows) + " x " + std::to_string(s.map_cols) + " (" +
         std::to_string(s.map_channels) + (s.map_channels == 1 ? " channel" : " channels") +
         "), vector " + std::to_string(s.vector_size) + ", action " + std::to_string(s.action_size);
}

}  // namespace

void Trainer::Impl::InitFrom(const std::string& run_folder_or_checkpoint) {
  const std::string path = ResolveCheckpointPath(run_folder_or_checkpoint);
  const Checkpoint c = LoadCheckpointFile(path);
  if (!(c.shape == shape)) {
    throw std::invalid_argument("init: " + path + ": its observation and action shapes (" +
                                ShapeText(c.shape) + ") differ from this run's (" +
                                ShapeText(shape) + ")");
  }
  // Its whole agent state into a scratch agent of this run's architecture
  // (Load names an architecture that differs), then only the networks.
  Td3Agent source(agent_options, shape);
  source.Load(c.agent_state);
  for (NetworkRole role : {NetworkRole::kActor, NetworkRole::kCritics, NetworkRole::kActorTarget,
                           NetworkRole::kCriticTargets}) {
    agent->SetParameters(role, source.Parameters(role));
  }
  std::error_code ec;
  const std::filesystem::path absolute = std::filesystem::absolute(path, ec);
  run.init_from = ec ? path : absolute.lexically_normal().string();
}

}  // namespace uavrelay::rl
