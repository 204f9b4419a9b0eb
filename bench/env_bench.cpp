// Google Benchmark: environment steps per second (make bench).
//   BM_EnvStep        one Environment, one thread: cells x observation mode
//                     x diffraction method (the target: 64 x 64,
//                     pca_stack, > 2,000 steps/s);
//   BM_VectorEnvStep  VectorEnvironment with 1, 2, 4 environments.
#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

#include "uavrelay/config.hpp"
#include "uavrelay/env.hpp"
#include "uavrelay/vector_env.hpp"

namespace {

const char* kModes[] = {"raw", "pca", "pca_stack"};
const char* kMethods[] = {"none", "single", "bullington", "deygout"};

uavrelay::Config MakeConfig(int cells, int mode, int method) {
  return uavrelay::DefaultConfig({
      "env.grid.cells=" + std::to_string(cells),
      std::string("env.observation.mode=") + kModes[mode],
      std::string("env.radio.diffraction=") + kMethods[method],
      "env.episode.steps=1000000",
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

}  // namespace

BENCHMARK_MAIN();
