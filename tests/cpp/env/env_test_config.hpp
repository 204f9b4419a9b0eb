// Test helper shared by the environment (env_test, env_reward_test),
// VectorEnvironment and oracle tests: small configurations (16 x 16 cells,
// few users, a short PCA warm-up) so that every test runs in milliseconds,
// exception-message capture, actions and comparisons.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "test_messages.hpp"
#include "uavrelay/config/config.hpp"
#include "uavrelay/env/env.hpp"

namespace uavrelay::testing_env {

inline Config SmallConfig(const std::string& mode = "raw", std::int64_t seed = 7) {
  Config c;
  c.seed = seed;
  c.env.area_m = 8000.0;
  c.env.cells = 16;
  c.env.users.count = 4;
  c.env.users.max_spread_m = 2000.0;
  c.env.episode.steps = 5;
  c.env.observation.mode = mode;
  c.env.pca.warmup_maps = 20;
  c.env.pca.fit_batch_maps = 10;
  // The paper's readings of eqs. 10-13, which these tests check term by term
  // (the library's defaults are docs/learning.md's formulation).
  c.env.reward.c2 = 1.0;
  c.env.reward.r1 = "step";
  c.env.reward.r3 = "printed";
  return c;
}

using uavrelay::test::MessageOf;

// Three action values per UAV from a fixed recurrence (values in [-1, 1]).
inline std::vector<float> Actions(int size, int step) {
  std::vector<float> a(size);
  for (int k = 0; k < size; ++k) {
    a[k] = static_cast<float>(std::sin(1.7 * step + 2.3 * k + 0.4));
  }
  return a;
}

inline Environment::StepResult StepWith(Environment& env, std::vector<float> a) {
  return env.Step(a.data(), static_cast<int>(a.size()));
}

inline double Distance2d(const Point3& a, const Point3& b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

inline bool SamePoint(const Point3& a, const Point3& b) {
  return a.x == b.x && a.y == b.y && a.z == b.z;
}

inline bool SamePoints(const std::vector<Point3>& a, const std::vector<Point3>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!SamePoint(a[i], b[i])) return false;
  }
  return true;
}

inline bool SameObservation(const Observation& a, const Observation& b) {
  return a.map.rows() == b.map.rows() && a.map.cols() == b.map.cols() && a.map == b.map &&
         a.vector == b.vector;
}

}  // namespace uavrelay::testing_env
