// Tiny training runs for the trainer's tests (trainer_test.cpp,
// concurrent_training_test.cpp): a configuration that trains in about a
// second, run options without progress output, a temporary run folder, and
// the history comparison that ignores wall times.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "uavrelay/config/config.hpp"
#include "uavrelay/rl/checkpoint.hpp"
#include "uavrelay/rl/trainer.hpp"

namespace uavrelay::rl {

namespace fs = std::filesystem;

// An 8 x 8 grid, 3 users, 10-step episodes and small networks.
inline Config TinyConfig(std::vector<std::string> extra = {}) {
  std::vector<std::string> o = {"env.grid.cells=8",
                                "env.users.count=3",
                                "env.episode.steps=10",
                                "env.pca.warmup_maps=8",
                                "env.pca.fit_batch_maps=8",
                                "env.movement.max_horizontal_m=2000",
                                "agent.conv_channels=[4, 4, 4]",
                                "agent.dense=[32, 32]",
                                "agent.warmup_steps=20",
                                "agent.batch_size=16",
                                "agent.replay_capacity=2000",
                                "train.eval_every=2",
                                "train.checkpoint_every=1"};
  o.insert(o.end(), extra.begin(), extra.end());
  return DefaultConfig(o);
}

struct TempDir {
  fs::path path;
  TempDir() {
    static std::atomic<int> counter{0};
    path = fs::temp_directory_path() / ("uavrelay_trainer_test_" + std::to_string(::getpid()) +
                                        "_" + std::to_string(counter++));
    fs::remove_all(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string operator/(const char* f) const { return (path / f).string(); }
};

inline RunOptions Quiet(const std::string& algo, std::int64_t episodes,
                        const std::string& out = "") {
  RunOptions r;
  r.algorithm = algo;
  r.seed = 3;
  r.episodes = episodes;
  r.out_dir = out;
  r.progress = ProgressMode::kNone;
  return r;
}

// Every field but the wall time.
inline void ExpectSameHistory(const std::vector<EpisodeRecord>& a,
                              const std::vector<EpisodeRecord>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EpisodeRecord x = a[i], y = b[i];
    x.wall_time_s = y.wall_time_s = 0.0;
    const std::vector<double> vx = EpisodeValues(x), vy = EpisodeValues(y);
    for (std::size_t k = 0; k < vx.size(); ++k) {
      if (std::isnan(vx[k]) && std::isnan(vy[k])) continue;
      EXPECT_EQ(vx[k], vy[k]) << "episode " << i + 1 << " column " << EpisodeCsvColumns()[k];
    }
  }
}

}  // namespace uavrelay::rl
