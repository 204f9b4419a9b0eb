// Environment (env.hpp, env_channels.cpp): the map channels of the raw
// observation on a 4 x 4 grid of 1 km cells, each checked cell by cell, the
// centred frame, and the rules of env.observation.channels.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "env/env_test_config.hpp"
#include "uavrelay/env/env.hpp"

namespace uavrelay {
namespace {

using testing_env::Actions;
using testing_env::MessageOf;
using testing_env::SmallConfig;

constexpr int kG = 4;

Config Tiny(std::vector<std::string> channels, bool centered = false) {
  Config c = SmallConfig("raw");
  c.env.area_m = 4000.0;
  c.env.cells = kG;
  c.env.users.count = 5;
  c.env.users.max_spread_m = 3000.0;
  c.env.observation.channels = std::move(channels);
  c.env.observation.centered = centered;
  return c;
}

// Channel `c` of a stacked map (rows [c * side, (c + 1) * side)).
float At(const Observation& o, int c, int side, int row, int col) {
  return o.map(c * side + row, col);
}

int RowOf(const Point3& p) { return std::clamp(static_cast<int>(p.y / 1000.0), 0, kG - 1); }
int ColOf(const Point3& p) { return std::clamp(static_cast<int>(p.x / 1000.0), 0, kG - 1); }

TEST(MapChannels, EveryChannelHoldsWhatItNames) {
  const Config c = Tiny({"coverage", "users", "bs", "uavs", "terrain", "user_power"});
  Environment env(c);
  EXPECT_EQ(env.map_channels(), 6);
  EXPECT_EQ(env.map_shape(), std::make_pair(6 * kG, kG));
  // The UAV in cell (row 2, column 1).
  const Observation& o = env.Reset(std::uint64_t{3}, {Point3{1500.0, 2500.0, 100.0}});
  ASSERT_EQ(o.map.rows(), 6 * kG);
  const Scenario& s = env.scenario();
  const std::vector<float>& cov = env.coverage_map();
  const std::vector<double>& power = env.info().power.user_power_dbm;
  const double lo = c.env.observation.min_dbm, span = c.env.observation.max_dbm - lo;
  const std::vector<float>& z = env.terrain().elevation();
  const float lowest = *std::min_element(z.begin(), z.end());
  float users_sum = 0.0f;
  for (int r = 0; r < kG; ++r) {
    for (int q = 0; q < kG; ++q) {
      const int k = r * kG + q;
      EXPECT_FLOAT_EQ(At(o, 0, kG, r, q),
                      std::clamp(static_cast<float>((cov[k] - lo) / span), 0.0f, 1.0f));
      int here = 0;
      double weakest = 1e9;
      for (std::size_t j = 0; j < s.users.size(); ++j) {
        if (RowOf(s.users[j]) == r && ColOf(s.users[j]) == q) {
          ++here;
          weakest = std::min(weakest, power[j]);
        }
      }
      EXPECT_FLOAT_EQ(At(o, 1, kG, r, q), here / 5.0f) << r << "," << q;
      users_sum += At(o, 1, kG, r, q);
      EXPECT_EQ(At(o, 2, kG, r, q), RowOf(s.bs) == r && ColOf(s.bs) == q ? 1.0f : 0.0f);
      EXPECT_EQ(At(o, 3, kG, r, q), r == 2 && q == 1 ? 1.0f : 0.0f);
      EXPECT_FLOAT_EQ(At(o, 4, kG, r, q),
                      std::clamp((z[k] - lowest) / 300.0f, 0.0f, 1.0f));  // max_height_m 300
      const float expected_power =
          here ? std::clamp(static_cast<float>((weakest - lo) / span), 0.0f, 1.0f) : 0.0f;
      EXPECT_FLOAT_EQ(At(o, 5, kG, r, q), expected_power) << r << "," << q;
    }
  }
  EXPECT_FLOAT_EQ(users_sum, 1.0f);
  // The lowest cell of the terrain channel is 0.
  EXPECT_EQ(o.map.block(4 * kG, 0, kG, kG).minCoeff(), 0.0f);
  // A step moves the UAV channel with the UAV.
  const std::vector<float> east = {1.0f, 0.0f, 0.0f};  // +500 m along x
  const auto r = env.Step(east.data(), 3);
  EXPECT_EQ(At(r.observation, 3, kG, 2, 2), 1.0f);
  EXPECT_EQ(At(r.observation, 3, kG, 2, 1), 0.0f);
}

TEST(MapChannels, CoverageChannelEqualsThePlainRawMap) {
  Environment plain(Tiny({"coverage"})), stacked(Tiny({"bs", "coverage"}));
  EXPECT_EQ(plain.map_channels(), 1);
  EXPECT_EQ(plain.map_shape(), std::make_pair(kG, kG));
  plain.Reset(std::uint64_t{1});
  stacked.Reset(std::uint64_t{1});
  for (int t = 0; t < 3; ++t) {
    const std::vector<float> a = Actions(3, t);
    const auto p = plain.Step(a.data(), 3);
    const auto s = stacked.Step(a.data(), 3);
    EXPECT_EQ(p.reward, s.reward);
    EXPECT_TRUE(RowMatrixXf(s.observation.map.block(kG, 0, kG, kG)) == p.observation.map);
  }
}

TEST(MapChannels, CentredFramePutsUavZeroAtTheCentre) {
  Environment flat(Tiny({"uavs", "coverage"}));
  Environment centred(Tiny({"uavs", "coverage"}, /*centered=*/true));
  const int w = 2 * kG - 1;
  EXPECT_EQ(centred.map_shape(), std::make_pair(2 * w, w));
  // UAV 0 in cell (row 2, column 0): the 4 x 4 map sits at offset (1, 3).
  const std::vector<Point3> start = {Point3{500.0, 2500.0, 100.0}};
  const Observation& f = flat.Reset(std::uint64_t{2}, start);
  const Observation& o = centred.Reset(std::uint64_t{2}, start);
  ASSERT_EQ(o.map.rows(), 2 * w);
  ASSERT_EQ(o.map.cols(), w);
  EXPECT_EQ(o.map(kG - 1, kG - 1), 1.0f);  // the UAV at the window's centre
  for (int c = 0; c < 2; ++c) {
    for (int i = 0; i < w; ++i) {
      for (int j = 0; j < w; ++j) {
        const int r = i - 1, q = j - 3;  // the map cell shown at (i, j)
        const bool inside = r >= 0 && r < kG && q >= 0 && q < kG;
        const float expected = inside ? f.map(c * kG + r, q) : 0.0f;
        EXPECT_EQ(o.map(c * w + i, j), expected) << c << ": " << i << "," << j;
      }
    }
  }
  // The window follows the UAV: one step east (500 m, into cell column 1),
  // the map shifts one column left, to window columns 2 to 5.
  const std::vector<float> east = {1.0f, 0.0f, 0.0f};
  const auto r = centred.Step(east.data(), 3);
  EXPECT_EQ(r.observation.map(kG - 1, kG - 1), 1.0f);
  EXPECT_EQ(r.observation.map.block(w, 1, w, 1).maxCoeff(), 0.0f);  // column 1: outside
  EXPECT_GT(r.observation.map.block(w, 2, w, 1).maxCoeff(), 0.0f);  // column 2: cell column 0
  EXPECT_GT(r.observation.map.block(w, 5, w, 1).maxCoeff(), 0.0f);  // column 5: cell column 3
  EXPECT_EQ(r.observation.map.block(w, 6, w, 1).maxCoeff(), 0.0f);
}

TEST(MapChannels, OnlyTheRawModeTakesChannels) {
  Config c = Tiny({"coverage", "users"});
  c.env.observation.mode = "pca_stack";
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] { c.Validate(); }),
            "env.observation.channels: must be [coverage] unless env.observation.mode is raw "
            "(the PCA basis is fitted to coverage maps); got [coverage, users] with mode "
            "pca_stack");
  c.env.observation.channels = {"coverage"};
  c.env.observation.centered = true;
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] { c.Validate(); }),
            "env.observation.centered: must be false unless env.observation.mode is raw (the "
            "PCA basis is fitted to coverage maps in the area's frame); got true with mode "
            "pca_stack");
  c.env.observation.centered = false;
  c.Validate();
  Environment pca(c);
  EXPECT_EQ(pca.map_channels(), 1);
}

}  // namespace
}  // namespace uavrelay
