// Non-finite and mis-sized actions, absurd oracle grids and foreign state
// bytes raise std::invalid_argument or uavrelay::Error, and the environment
// stays usable.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "bad_input.hpp"
#include "test_messages.hpp"
#include "uavrelay/config/config.hpp"
#include "uavrelay/env/env.hpp"
#include "uavrelay/env/oracle.hpp"
#include "uavrelay/error.hpp"

namespace uavrelay {
namespace {

using test::Contains;
using test::MessageOf;

TEST(EnvBadInputTest, BadActions) {
  Config config;
  config.env.area_m = 8000.0;
  config.env.cells = 8;
  config.env.users.count = 3;
  config.env.episode.steps = 100;
  config.env.observation.mode = "raw";
  Environment env(config);
  env.Reset(1);
  const int n = env.action_size();
  const std::vector<std::vector<float>> bad = {
      {std::numeric_limits<float>::quiet_NaN(), 0, 0},
      {std::numeric_limits<float>::infinity(), 0, 0},
      {0, -std::numeric_limits<float>::infinity(), 0},
  };
  for (const auto& a : bad) {
    EXPECT_TRUE(
        Contains(MessageOf<std::invalid_argument>([&] { env.Step(a.data(), n); }), "action"));
    const std::vector<float> zero(n, 0.0f);
    EXPECT_TRUE(std::isfinite(env.Step(zero.data(), n).reward));
  }
  const std::vector<float> six(6, 0.0f);
  for (int size : {0, 2, 4, 6, -1, std::numeric_limits<int>::min()}) {
    SCOPED_TRACE(size);
    EXPECT_TRUE(
        Contains(MessageOf<std::invalid_argument>([&] { env.Step(six.data(), size); }), "action"));
  }
  EXPECT_THROW(env.Step(nullptr, n), std::invalid_argument);
  const std::vector<float> big = {1e30f, -1e30f, 3e38f};
  EXPECT_TRUE(std::isfinite(env.Step(big.data(), n).reward));
  // The oracle's grids: 2^31 points per axis was std::bad_alloc, 2^31
  // refinements never ended.
  for (auto set : std::vector<void (*)(OracleOptions&)>{
           [](OracleOptions& o) { o.grid_xy = std::numeric_limits<int>::max(); },
           [](OracleOptions& o) {
             o.grid_xy = 1000;
             o.grid_z = 1000;
           },
           [](OracleOptions& o) { o.refinements = std::numeric_limits<int>::max(); },
           [](OracleOptions& o) { o.sweeps = std::numeric_limits<int>::max(); },
           [](OracleOptions& o) { o.num_threads = std::numeric_limits<int>::max(); }}) {
    OracleOptions o;
    set(o);
    EXPECT_THROW(BestPosition(env, o), std::invalid_argument);
  }
  OracleOptions small;
  small.grid_xy = 3;
  small.grid_z = 2;
  small.refinements = 0;
  EXPECT_TRUE(std::isfinite(BestPosition(env, small).objective));
  // State bytes of another kind or corrupt.
  EXPECT_THROW(env.LoadState("", "empty"), Error);
  EXPECT_THROW(env.LoadState("UAVRENV?junkjunkjunk", "junk"), Error);
}

}  // namespace
}  // namespace uavrelay
