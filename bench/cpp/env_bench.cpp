// Google Benchmark: environment steps per second (make bench).
//   BM_EnvStep        one Environment, one thread: cells x observation mode
//                     x diffraction method (the target: 64 x 64,
//                     pca_stack, > 2,000 steps/s);
//   BM_VectorEnvStep  VectorEnvironment with 1, 2, 4 environments;
//   BM_EnvStepScaling one Environment, one thread, 32 x 32, pca_stack,
//                     Bullington: users {15, 50, 100, 200} x UAVs {1..4}
//                     (bench/parts/scaling.py fits the growth; a step computes
//                     U coverage maps of G^2 cells, U x N user links and U
//                     backhaul links, each an O(G) terrain profile, and
//                     once whatever U the coverage summary, O(G^2), the PCA
//                     compression, O(G^2 k), and every fit_batch_maps steps
//                     a partial fit, amortised O(G^3)).
#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

#include "uavrelay/config/config.hpp"
#include "uavrelay/env/env.hpp"
#include "uavrelay/env/vector_env.hpp"

namespace {

const char* kModes[] = {"raw", "pca", "pca_stack"};
const char* kMethods[] = {"none", "single", "bullington", "deygout"};

uavrelay::Config MakeConfig(int cells, int mode, int method, int users = 15, int uavs = 1) {
  return uavrelay::DefaultConfig({
      "env.grid.cells=" + std::to_string(cells),
      std::string("env.observation.mode=") + kModes[mode],
      std::string("env.radio.diffraction=") + kMethods[method],
      "env.episode.steps=1000000",
      "env.users.count=" + std::to_string(users),
      "env.uavs.count=" + std::to_string(uavs),
  });
}

std::vector<float> RandomActions(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> a(n);
  for (auto& x : a) x = u(rng);
  return a;
}

void BM_EnvStep(benchmark::State& state) {
  uavrelay::Environment env(MakeConfig(static_cast<int>(state.range(0)),
                                       static_cast<int>(state.range(1)),
                                       static_cast<int>(state.range(2))));
  env.Reset(0);
  const std::vector<float> actions = RandomActions(3 * 1024, 1);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(env.Step(actions.data() + 3 * (k++ % 1024), 3).reward);
  }
  state.SetLabel(std::string(kModes[state.range(1)]) + "/" + kMethods[state.range(2)]);
  state.counters["steps_per_s"] =
      benchmark::Counter(1.0, benchmark::Counter::kIsIterationInvariantRate);
}

void EnvArgs(benchmark::internal::Benchmark* b) {
  for (int cells : {16, 32, 64}) {
    for (int mode = 0; mode < 3; ++mode) b->Args({cells, mode, 2});
    b->Args({cells, 2, 0});
    b->Args({cells, 2, 1});
    b->Args({cells, 2, 3});
  }
  b->ArgNames({"cells", "mode", "method"});
  b->Unit(benchmark::kMicrosecond);
}
BENCHMARK(BM_EnvStep)->Apply(EnvArgs);

void BM_VectorEnvStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(1));
  uavrelay::VectorEnvironment venv(MakeConfig(static_cast<int>(state.range(0)), 2, 2), n);
  venv.Reset(0);
  const std::vector<float> actions = RandomActions(3 * n * 256, 2);
  std::size_t k = 0;
  for (auto _ : state) {
    venv.Step(actions.data() + 3 * n * (k++ % 256), 3 * static_cast<std::size_t>(n));
  }
  state.counters["env_steps_per_s"] =
      benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_VectorEnvStep)
    ->ArgsProduct({{32, 64}, {1, 2, 4}})
    ->ArgNames({"cells", "envs"})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

// Step time against users and UAVs (bench/parts/scaling.py). Episodes of the
// default 100 steps, each starting with every UAV above the BS (the reset is
// not timed; the partial PCA fits, one per 100 steps, are): in one endless
// episode the random walks would take each UAV somewhere else, and a UAV's
// coverage map costs more near a corner (longer profiles) than in the middle,
// which would blur the growth in U. The label keeps BM_EnvStep's
// "mode/method" form, with the sizes after the method.
void BM_EnvStepScaling(benchmark::State& state) {
  const int cells = static_cast<int>(state.range(0));
  const int users = static_cast<int>(state.range(1));
  const int uavs = static_cast<int>(state.range(2));
  uavrelay::Config config = MakeConfig(cells, 2, 2, users, uavs);
  config.env.episode.steps = 100;
  uavrelay::Environment env(config);
  env.Reset(0);
  const int n = 3 * uavs;  // the action: 3 per UAV
  const std::vector<float> actions = RandomActions(n * 1024, 3);
  std::size_t k = 0;
  for (auto _ : state) {
    const auto result = env.Step(actions.data() + n * (k++ % 1024), n);
    benchmark::DoNotOptimize(result.reward);
    if (result.truncated) {
      state.PauseTiming();
      env.Reset();
      state.ResumeTiming();
    }
  }
  state.SetLabel(std::string(kModes[2]) + "/" + kMethods[2] + " " + std::to_string(users) +
                 " users " + std::to_string(uavs) + " UAVs");
  state.counters["steps_per_s"] =
      benchmark::Counter(1.0, benchmark::Counter::kIsIterationInvariantRate);
}
// A fixed 500 steps (5 episodes, 5 partial PCA fits) per run, so that every
// run amortises the same fits; bench/parts/scaling.py repeats the runs.
BENCHMARK(BM_EnvStepScaling)
    ->ArgsProduct({{32}, {15, 50, 100, 200}, {1, 2, 3, 4}})
    ->ArgNames({"cells", "users", "uavs"})
    ->Iterations(500)
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
