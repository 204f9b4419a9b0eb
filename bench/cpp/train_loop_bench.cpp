// What the real trainer builds for a configuration, as one JSON line, for
// the same-work check of bench/parts/train_loop.py (the whole training loop,
// uavrelay.train against a Python loop with PyTorch):
//
//   build/bench/train_loop_bench CONFIG [KEY=VALUE ...]
//
// Builds uavrelay::rl::Trainer(LoadConfig(CONFIG, overrides), algorithm
// etd3, seed 0) without running it and prints the observation shape, the
// agent's trainable parameter count (actor + both critics, targets not
// counted) and architecture (Td3Agent::Describe), the schedule (batch size,
// updates per step, policy delay, warm-up steps) and whether the replay is
// prioritized. The timing itself is done through uavrelay.train (the same
// trainer), so that both sides step the same environment binary.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "uavrelay/config/config.hpp"
#include "uavrelay/env/env.hpp"
#include "uavrelay/replay/replay.hpp"
#include "uavrelay/rl/runtime.hpp"
#include "uavrelay/rl/td3.hpp"
#include "uavrelay/rl/trainer.hpp"

namespace {

std::string Json(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help") {
    std::fprintf(stderr, "usage: %s CONFIG [KEY=VALUE ...]\n", argv[0]);
    return 2;
  }
  try {
    const std::vector<std::string> overrides(argv + 2, argv + argc);
    const uavrelay::Config config = uavrelay::LoadConfig(argv[1], overrides);
    uavrelay::rl::RunOptions run;
    run.algorithm = "etd3";
    run.seed = 0;
    run.progress = uavrelay::rl::ProgressMode::kNone;
    const uavrelay::rl::Trainer trainer(config, run);
    const auto& agent = trainer.agent();
    const auto& o = trainer.agent_options();
    const auto& shape = agent.shape();
    std::printf(
        "{\"map_shape\": [%d, %d], \"vector_size\": %d, \"action_size\": %d, "
        "\"parameters\": %lld, \"describe\": %s, \"batch_size\": %d, "
        "\"updates_per_step\": %d, \"policy_delay\": %d, \"warmup_steps\": %lld, "
        "\"prioritized\": %s, \"observation\": %s, \"threads\": %d}\n",
        shape.map_rows, shape.map_cols, shape.vector_size, shape.action_size,
        static_cast<long long>(agent.parameter_count()), Json(agent.Describe()).c_str(),
        o.batch_size, o.updates_per_step, o.policy_delay, static_cast<long long>(o.warmup_steps),
        trainer.replay().prioritized() ? "true" : "false", Json(o.observation).c_str(),
        uavrelay::rl::ComputeThreads());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "train_loop_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
