// Several trainings in one process at once, as a Dask worker started with
// `--nthreads 2` runs them (uavrelay experiment --scheduler): each gives the
// numbers it gives alone. Also built under ThreadSanitizer by
// `make test-tsan`, which then checks that nothing the trainers share (the
// compute-thread setting, the SIMD choice, LibTorch's and GDAL's global
// state as far as our code touches it) is accessed without synchronisation.
#include <gtest/gtest.h>

#include <string>
#include <thread>
#include <vector>

#include "rl/trainer_fixtures.hpp"
#include "uavrelay/rl/trainer.hpp"

namespace uavrelay::rl {
namespace {

struct Job {
  std::string algorithm;
  std::uint64_t seed;
};

std::vector<EpisodeRecord> Train(const Job& job, const std::string& out = "") {
  RunOptions options = Quiet(job.algorithm, 6, out);
  options.seed = job.seed;
  Trainer trainer(TinyConfig(), options);
  trainer.Run();
  return trainer.history();
}

TEST(ConcurrentTrainingTest, TrainersOnThreadsEqualSerialRuns) {
  const std::vector<Job> jobs = {{"etd3", 3}, {"td3", 4}, {"td3_pca", 5}};
  std::vector<std::vector<EpisodeRecord>> serial;
  for (const Job& job : jobs) serial.push_back(Train(job));

  TempDir dir;
  std::vector<std::vector<EpisodeRecord>> parallel(jobs.size());
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    threads.emplace_back([&, i] {
      parallel[i] = Train(jobs[i], (dir.path / ("run" + std::to_string(i))).string());
    });
  }
  for (std::thread& t : threads) t.join();
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    SCOPED_TRACE(jobs[i].algorithm);
    ExpectSameHistory(serial[i], parallel[i]);
  }
}

}  // namespace
}  // namespace uavrelay::rl
