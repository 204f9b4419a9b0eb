// Concurrency stress: many environments and coverage maps computed
// from several threads at once, every result checked against a serial run.
// - VectorEnvironment, 8 environments on 4 threads (more threads than
//   cores), 50 steps with autoreset, bitwise equal to the same vector on one
//   thread at every step;
// - independent Environments stepped from 4 std::threads at the same time,
//   equal to the same environments stepped one after another;
// - CoverageMap from 4 std::threads at once, each with 2 OpenMP threads and
//   the vectorised kernels (per-thread tables), equal to serial maps.
#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "env/env_test_config.hpp"
#include "uavrelay/coverage/coverage.hpp"
#include "uavrelay/env/env.hpp"
#include "uavrelay/env/vector_env.hpp"

namespace uavrelay {
namespace {

using testing_env::Actions;
using testing_env::SameObservation;
using testing_env::SmallConfig;

Config StressConfig() {
  Config c = SmallConfig("pca_stack");
  c.env.episode.steps = 7;
  c.env.uavs.start = "random";
  c.env.users.mobility = "random_walk";
  c.env.users.speed_m_per_step = 40.0;
  return c;
}

TEST(ConcurrencyStress, VectorEnvOnFourThreadsEqualsOneThreadAtEveryStep) {
  const Config c = StressConfig();
  const int n = 8;
  VectorEnvironment parallel(c, n, /*num_threads=*/4), serial(c, n, /*num_threads=*/1);
  parallel.Reset(5);
  serial.Reset(5);
  const int as = parallel.env(0).action_size();
  for (int t = 0; t < 50; ++t) {
    const std::vector<float> block = Actions(n * as, t);
    parallel.Step(block.data(), block.size());
    serial.Step(block.data(), block.size());
    ASSERT_EQ(parallel.rewards(), serial.rewards()) << "step " << t;
    ASSERT_EQ(parallel.truncated(), serial.truncated()) << "step " << t;
    for (int i = 0; i < n; ++i) {
      ASSERT_TRUE(SameObservation(parallel.observation(i), serial.observation(i)))
          << "step " << t << " env " << i;
    }
  }
}

// Rewards of `steps` steps of environment i (seed 100 + i), resetting when done.
std::vector<double> Episode(const Config& base, int i, int steps) {
  Config c = base;
  c.seed = 100 + i;
  Environment env(c);
  env.Reset();
  std::vector<double> rewards;
  const int as = env.action_size();
  for (int t = 0; t < steps; ++t) {
    const auto r = env.Step(Actions(as, 7 * t + i).data(), as);
    rewards.push_back(r.reward);
    if (r.truncated || r.terminated) env.Reset();
  }
  return rewards;
}

TEST(ConcurrencyStress, EnvironmentsOnStdThreadsEqualSerialOnes) {
  const Config c = StressConfig();
  const int n = 4, steps = 40;
  std::vector<std::vector<double>> serial(n), threaded(n);
  for (int i = 0; i < n; ++i) serial[i] = Episode(c, i, steps);
  std::vector<std::thread> threads;
  for (int i = 0; i < n; ++i) {
    threads.emplace_back([&, i] { threaded[i] = Episode(c, i, steps); });
  }
  for (auto& t : threads) t.join();
  for (int i = 0; i < n; ++i) EXPECT_EQ(threaded[i], serial[i]) << "environment " << i;
}

TEST(ConcurrencyStress, CoverageMapsFromSeveralThreadsEqualSerialMaps) {
  const Terrain t = Terrain::Synthetic(20000.0, 48, 4, 300.0, 0.3);
  RadioModel radio;  // Bullington
  const int n = 4, rounds = 5;
  std::vector<std::vector<Point3>> fleets;
  for (int i = 0; i < n * rounds; ++i) {
    fleets.push_back({{1000.0 + 900.0 * i, 19000.0 - 800.0 * i, 50.0 + 10.0 * i}});
  }
  CoverageOptions options;
  options.num_threads = 2;
  std::vector<std::vector<float>> serial, threaded(fleets.size());
  for (const auto& f : fleets) serial.push_back(CoverageMap(t, radio, f, options));
  std::vector<std::thread> threads;
  for (int k = 0; k < n; ++k) {
    threads.emplace_back([&, k] {
      for (int r = 0; r < rounds; ++r) {
        const std::size_t i = static_cast<std::size_t>(r * n + k);
        threaded[i] = CoverageMap(t, radio, fleets[i], options);
      }
    });
  }
  for (auto& th : threads) th.join();
  for (std::size_t i = 0; i < fleets.size(); ++i) EXPECT_EQ(threaded[i], serial[i]) << i;
}

}  // namespace
}  // namespace uavrelay
