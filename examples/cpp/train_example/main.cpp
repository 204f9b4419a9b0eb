// Trains E-TD3 for a few episodes on a tiny synthetic scenario, then loads
// the run folder and evaluates the greedy policy against the scenario
// oracle (docs/training.md).
#include <cstdio>
#include <exception>
#include <string>

#include "uavrelay/config/config.hpp"
#include "uavrelay/rl/trained_agent.hpp"
#include "uavrelay/rl/trainer.hpp"

int main(int argc, char** argv) {
  const std::string out = argc > 1 ? argv[1] : "train_example_run";
  try {
    const uavrelay::Config config = uavrelay::DefaultConfig(
        {"env.grid.cells=8", "env.users.count=3", "env.episode.steps=10", "env.pca.warmup_maps=8",
         "env.pca.fit_batch_maps=8", "env.reward.r3=normalised_min",
         "agent.conv_channels=[4, 4, 4]", "agent.dense=[32, 32]", "agent.warmup_steps=20",
         "agent.batch_size=16", "agent.replay_capacity=1000", "train.eval_every=2"});
    uavrelay::rl::RunOptions run;
    run.algorithm = "etd3";
    run.seed = 0;
    run.episodes = 4;
    run.out_dir = out;
    run.resume = false;
    run.progress = uavrelay::rl::ProgressMode::kLines;
    uavrelay::rl::Trainer trainer(config, run);
    trainer.Run();
    auto agent = uavrelay::rl::TrainedAgent::Load(out);
    uavrelay::rl::EvaluationOptions eval;
    eval.episodes = 1;
    const auto result = uavrelay::rl::Evaluate(agent, eval);
    std::printf(
        "trained %lld episodes; evaluation return %.3f, %.1f%% of the oracle's hover reward\n",
        static_cast<long long>(agent.episodes_trained()), result.mean_return,
        100.0 * result.mean_oracle_fraction);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "train_example: %s\n", e.what());
    return 1;
  }
  return 0;
}
