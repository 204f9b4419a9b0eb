// Configuration (config.hpp): the messages of the scenario-distribution,
// split, pool and channel keys, each naming the field and the bad value;
// their YAML round trip.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "test_messages.hpp"
#include "uavrelay/config/config.hpp"

namespace uavrelay {
namespace {

using uavrelay::test::MessageOf;

std::string Message(const std::vector<std::string>& overrides) {
  return MessageOf<std::invalid_argument>([&] { DefaultConfig(overrides); });
}

TEST(ScenarioKeys, MessagesNameTheFieldAndTheValue) {
  EXPECT_EQ(Message({"env.users.min_count=20"}),
            "env.users.min_count: must be <= env.users.count (15), got 20");
  EXPECT_EQ(Message({"env.users.min_count=0"}), "env.users.min_count: must be >= 1, got 0");
  EXPECT_EQ(Message({"env.users.min_spread_m=20000"}),
            "env.users.min_spread_m: must be <= env.users.max_spread_m (10000), got 20000");
  EXPECT_EQ(Message({"env.users.min_spread_m=-1"}), "env.users.min_spread_m: must be >= 0, got -1");
  EXPECT_EQ(Message({"env.users.layout=grid"}),
            "env.users.layout: must be one of uniform, clustered; got 'grid'");
  EXPECT_EQ(Message({"env.users.clusters=0"}), "env.users.clusters: must be >= 1, got 0");
  EXPECT_EQ(Message({"env.users.cluster_radius_m=-5"}),
            "env.users.cluster_radius_m: must be >= 0, got -5");
  EXPECT_EQ(Message({"env.bs.placement=corner"}),
            "env.bs.placement: must be one of anywhere, edge; got 'corner'");
  EXPECT_EQ(Message({"env.bs.edge_margin_m=0"}), "env.bs.edge_margin_m: must be > 0, got 0");
  EXPECT_EQ(Message({"env.bs.placement=edge", "env.bs.edge_margin_m=15000"}),
            "env.bs.edge_margin_m: must be <= env.area_m / 2 (14000) with env.bs.placement "
            "'edge', got 15000");
  EXPECT_EQ(Message({"env.scenario.split=test"}),
            "env.scenario.split: must be one of none, train, heldout; got 'test'");
  EXPECT_EQ(Message({"env.terrain.split=eval"}),
            "env.terrain.split: must be one of none, train, heldout; got 'eval'");
  EXPECT_EQ(Message({"env.terrain.pool_size=-1"}), "env.terrain.pool_size: must be >= 0, got -1");
  EXPECT_EQ(Message({"env.terrain.pool_size=1000001"}),
            "env.terrain.pool_size: must be <= 1000000, got 1000001");
  EXPECT_EQ(Message({"env.terrain.heldout_fraction=0"}),
            "env.terrain.heldout_fraction: must be > 0, got 0");
  EXPECT_EQ(Message({"env.terrain.heldout_fraction=1"}),
            "env.terrain.heldout_fraction: must be < 1, got 1");
  EXPECT_EQ(Message({"env.terrain.split=heldout", "env.terrain.seed=4"}),
            "env.terrain.seed: must be null with env.terrain.split 'heldout' (the split fixes "
            "the synthetic seeds), got 4");
  EXPECT_EQ(Message({"env.observation.mode=raw", "env.observation.channels=[]"}),
            "env.observation.channels: must name at least one channel");
  EXPECT_EQ(Message({"env.observation.mode=raw", "env.observation.channels=[coverage, height]"}),
            "env.observation.channels[1]: must be one of coverage, users, bs, uavs, terrain, "
            "user_power; got 'height'");
  EXPECT_EQ(Message({"env.observation.mode=raw", "env.observation.channels=[bs, users, bs]"}),
            "env.observation.channels[2]: 'bs' is listed twice");
  EXPECT_EQ(Message({"env.observation.channels=[users]"}),
            "env.observation.channels: must be [coverage] unless env.observation.mode is raw "
            "(the PCA basis is fitted to coverage maps); got [users] with mode pca_stack");
  EXPECT_EQ(Message({"env.observation.channels=coverage"}).substr(0, 60),
            "env.observation.channels: expected a sequence of strings, go");
}

TEST(ScenarioKeys, RoundTripThroughYaml) {
  const Config c = DefaultConfig(
      {"env.users.min_count=3", "env.users.min_spread_m=500", "env.users.layout=clustered",
       "env.bs.placement=edge", "env.terrain.pool_size=8", "env.terrain.split=train",
       "env.scenario.split=heldout", "env.observation.mode=raw",
       "env.observation.channels=[coverage, user_power]", "env.observation.centered=true"});
  const std::string yaml = ConfigToYaml(c);
  EXPECT_NE(yaml.find("channels: [coverage, user_power]"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("min_count: 3"), std::string::npos);
  EXPECT_EQ(ConfigFromYaml(yaml), c);
  EXPECT_EQ(ConfigFromValue(ConfigToValue(c)), c);
  // Unset optionals are written as null.
  const std::string defaults = ConfigToYaml(Config{});
  EXPECT_NE(defaults.find("min_count: null"), std::string::npos);
  EXPECT_NE(defaults.find("min_spread_m: null"), std::string::npos);
}

}  // namespace
}  // namespace uavrelay
