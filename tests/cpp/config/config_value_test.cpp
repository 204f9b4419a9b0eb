// ConfigValue (config_value.hpp) and the visitors over the field lists:
// ConfigToValue covers every key in docs/config.md order, the agent and
// train visitors every option, Config -> value -> Config is the identity
// (shipped configs and a configuration with every field changed), doubles
// keep their bits, and values read with the YAML reader's rules and
// messages (ConfigFromValue, value overrides).
#include "uavrelay/config/config_value.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "config/config_fields.hpp"
#include "test_messages.hpp"
#include "uavrelay/config/agent_options.hpp"
#include "uavrelay/config/config.hpp"
#include "uavrelay/config/train_options.hpp"

namespace uavrelay {
namespace {

namespace fs = std::filesystem;
using uavrelay::test::MessageOf;
using Kind = ConfigValue::Kind;

// The dotted paths of the leaves of a value (maps descended, lists and
// scalars are leaves), in order.
void LeafPaths(const ConfigValue& v, const std::string& path, std::vector<std::string>* out) {
  if (!v.IsMap() || v.AsMap().empty()) {
    out->push_back(path);
    return;
  }
  for (const auto& [key, child] : v.AsMap()) {
    LeafPaths(child, path.empty() ? key : path + "." + key, out);
  }
}

std::vector<std::string> Keys(const ConfigValue& map) {
  std::vector<std::string> keys;
  for (const auto& entry : map.AsMap()) keys.push_back(entry.first);
  return keys;
}

// Every key set to a valid value other than its default (env.pca.fraction
// stays null: n_components, fraction and variance are exclusive).
Config EveryFieldChanged() {
  return DefaultConfig({"seed=42",
                        "env.area_m=10000.5",
                        "env.grid.cells=32",
                        "env.terrain.source=file",
                        "env.terrain.relief_m=120",
                        "env.terrain.forest_fraction=0.5",
                        "env.terrain.seed=7",
                        "env.terrain.dem_path=/data/srtm.tif",
                        "env.terrain.forest_path='forest 1.tif'",
                        "env.terrain.forest_classes=[1, 2, 5]",
                        "env.terrain.forest_resampling=nearest",
                        "env.terrain.center=[-97.5, 33.25]",
                        "env.terrain.center_is_lonlat=false",
                        "env.terrain.pool_size=4",
                        "env.terrain.split=train",
                        "env.terrain.heldout_fraction=0.25",
                        "env.radio.carrier_hz=3.5e9",
                        "env.radio.diffraction=deygout",
                        "env.radio.earth_k=1.0",
                        "env.radio.forest_loss_db=3",
                        "env.radio.canopy_height_m=15",
                        "env.users.count=3",
                        "env.users.height_m=2",
                        "env.users.max_spread_m=5000",
                        "env.users.min_count=2",
                        "env.users.min_spread_m=1000",
                        "env.users.layout=clustered",
                        "env.users.clusters=2",
                        "env.users.cluster_radius_m=300",
                        "env.users.mobility=random_walk",
                        "env.users.speed_m_per_step=12.5",
                        "env.users.min_speed_m_s=0.5",
                        "env.users.max_speed_m_s=15",
                        "env.users.pause_s=30",
                        "env.users.gauss_markov_alpha=0.5",
                        "env.users.gauss_markov_speed_std_m_s=2",
                        "env.users.gauss_markov_direction_std_rad=0.25",
                        "env.bs.height_m=25",
                        "env.bs.power_dbm=40",
                        "env.bs.placement=edge",
                        "env.bs.edge_margin_m=1500",
                        "env.uavs.count=2",
                        "env.uavs.power_dbm=30",
                        "env.uavs.min_height_m=20",
                        "env.uavs.max_height_m=250",
                        "env.uavs.start=random",
                        "env.uavs.start_height_m=50",
                        "env.uavs.min_separation_m=250",
                        "env.movement.max_horizontal_m=800",
                        "env.movement.max_vertical_m=10",
                        "env.episode.steps=50",
                        "env.episode.step_duration_s=25",
                        "env.scenario.redraw=per_episode",
                        "env.scenario.split=train",
                        "env.reward.c1=0.5",
                        "env.reward.c2=-2",
                        "env.reward.c3=3",
                        "env.reward.r1=step",
                        "env.reward.r2=printed",
                        "env.reward.r3=printed",
                        "env.reward.backhaul_min_dbm=-80",
                        "env.reward.backhaul_penalty=4",
                        "env.reward.separation_penalty=3",
                        "env.observation.mode=raw",
                        "env.observation.min_dbm=-120",
                        "env.observation.max_dbm=-30",
                        "env.observation.coverage_threshold_dbm=-95",
                        "env.observation.channels=[coverage, bs]",
                        "env.observation.centered=true",
                        "env.observation.vector=relative",
                        "env.observation.vector_history=2",
                        "env.observation.user_noise_m=200",
                        "env.observation.user_noise_redraw=per_step",
                        "env.reward.oracle_margin_db=2",
                        "env.observation.oracle_hint_moves=7",
                        "env.observation.oracle_hint_samples=4",
                        "env.observation.oracle_hint_spread_m=100",
                        "env.observation.oracle_hint_margin_db=2",
                        "env.observation.oracle_hint_ties=nearest",
                        "env.observation.oracle_hint_tie_hits=2",
                        "env.pca.mode=maps",
                        "env.pca.n_components=5",
                        "env.pca.stack_depth=2",
                        "env.pca.fit_batch_maps=10",
                        "env.pca.warmup_maps=5",
                        "env.pca.fit_while_acting=true",
                        "agent={actor_lr: 1e-5, dense: [8, 4], etd3: {per: false, seed: "
                        "18446744073709551615}, warmup_start: env}",
                        "train={episodes: 7, eval_every: 0}"});
}

TEST(ConfigValueTest, Kinds) {
  EXPECT_TRUE(ConfigValue().IsNull());
  EXPECT_EQ(ConfigValue(true).kind(), Kind::kBool);
  EXPECT_EQ(ConfigValue(3).kind(), Kind::kInt);
  EXPECT_EQ(ConfigValue(std::uint64_t{3}).kind(), Kind::kInt);  // fits: one kind per number
  EXPECT_EQ(ConfigValue(std::uint64_t{3}), ConfigValue(3));
  const std::uint64_t big = std::numeric_limits<std::uint64_t>::max();
  EXPECT_EQ(ConfigValue(big).kind(), Kind::kUint);
  EXPECT_EQ(ConfigValue(big).AsUint(), big);
  EXPECT_EQ(ConfigValue(2.5).kind(), Kind::kDouble);
  EXPECT_EQ(ConfigValue("x").kind(), Kind::kString);  // not a bool
  EXPECT_NE(ConfigValue(1), ConfigValue(1.0));
  EXPECT_EQ(MessageOf<std::invalid_argument>([] { ConfigValue("x").AsInt(); }),
            "ConfigValue: expected an integer, got a string");
  ConfigValue m;
  m["env"]["grid"]["cells"] = 8;
  m["seed"] = 1;
  EXPECT_EQ(Keys(m), (std::vector<std::string>{"env", "seed"}));
  ASSERT_NE(m.FindPath("env.grid.cells"), nullptr);
  EXPECT_EQ(m.FindPath("env.grid.cells")->AsInt(), 8);
  EXPECT_EQ(m.FindPath("env.grid.cellz"), nullptr);
  EXPECT_EQ(m.FindPath("seed.x"), nullptr);
  EXPECT_EQ(m.Find("env")->Find("grid")->kind(), Kind::kMap);
}

TEST(ConfigValueTest, ConfigToValueCoversEveryKeyInOrder) {
  const ConfigValue v = ConfigToValue(Config{});
  std::vector<std::string> paths;
  LeafPaths(v, "", &paths);
  EXPECT_EQ(paths, ConfigKeyPaths());
  EXPECT_EQ(v.FindPath("env.grid.cells")->kind(), Kind::kInt);
  EXPECT_EQ(v.FindPath("env.area_m")->kind(), Kind::kDouble);
  EXPECT_TRUE(v.FindPath("env.pca.n_components")->IsNull());
  EXPECT_EQ(v.FindPath("env.terrain.dem_path")->AsString(), "");
  EXPECT_EQ(v.FindPath("env.pca.variance")->AsDouble(), 0.995);
  // Every field changed gives a different value at every key but the one
  // left null and the oracle hint, its lead, search, action base and residual scale (one UAV only;
  // every field changed has 2).
  const ConfigValue changed = ConfigToValue(EveryFieldChanged());
  for (const std::string& path : ConfigKeyPaths()) {
    if (path == "env.pca.fraction" || path == "env.observation.oracle_hint" ||
        path == "env.observation.oracle_hint_lead" ||
        path == "env.observation.oracle_hint_search" || path == "env.action.base" ||
        path == "env.action.residual_scale") {
      continue;
    }
    EXPECT_NE(*changed.FindPath(path), *v.FindPath(path)) << path;
  }
  EXPECT_EQ(Keys(changed).back(), "train");
  EXPECT_EQ(*changed.FindPath("agent.etd3.seed"),
            ConfigValue(std::numeric_limits<std::uint64_t>::max()));
  EXPECT_EQ(*changed.FindPath("agent.dense"), ConfigValue(ConfigValue::List{8, 4}));
  EXPECT_EQ(changed.FindPath("agent.actor_lr")->AsDouble(), 1e-5);
  EXPECT_EQ(changed.FindPath("agent.warmup_start")->AsString(), "env");
  EXPECT_EQ(*changed.FindPath("train"),
            ConfigValue(ConfigValue::Map{{"episodes", 7}, {"eval_every", 0}}));
}

TEST(ConfigValueTest, AgentAndTrainVisitorsCoverEveryOption) {
  const ConfigValue a = AgentOptionsToValue(DefaultsFor("etd3"));
  std::vector<std::string> expected = {"algorithm"};
  expected.insert(expected.end(), AgentOptionKeys().begin(), AgentOptionKeys().end());
  EXPECT_EQ(Keys(a), expected);
  EXPECT_EQ(a.Find("algorithm")->AsString(), "etd3");
  EXPECT_EQ(a.Find("per")->AsBool(), true);
  EXPECT_EQ(a.Find("noise_decay")->AsDouble(), 0.99);
  EXPECT_EQ(a.Find("batch_size")->kind(), Kind::kInt);
  EXPECT_EQ(*a.Find("conv_channels"), ConfigValue(ConfigValue::List{32, 64, 64}));
  AgentOptions o = DefaultsFor("td3");
  o.seed = std::numeric_limits<std::uint64_t>::max();
  EXPECT_EQ(AgentOptionsToValue(o).Find("seed")->kind(), Kind::kUint);

  const ConfigValue t = TrainOptionsToValue(TrainOptionsFromYaml("episodes: 9"));
  EXPECT_EQ(Keys(t), TrainOptionKeys());
  EXPECT_EQ(t.Find("episodes")->AsInt(), 9);
}

TEST(ConfigValueTest, RoundTripOfShippedConfigsAndEveryFieldChanged) {
  std::vector<Config> configs = {
      Config{}, EveryFieldChanged(),
      DefaultConfig({"env.pca.fraction=0.22", "env.area_m=1e-5", "env.reward.c2=1e-300",
                     "env.terrain.dem_path=123", "env.reward.c1=0.30000000000000004"})};
  int files = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(UAVRELAY_SOURCE_DIR) / "configs")) {
    if (entry.path().extension() != ".yaml") continue;
    configs.push_back(LoadConfig(entry.path().string()));
    ++files;
  }
  EXPECT_GE(files, 4);
  for (const Config& c : configs) {
    const ConfigValue v = ConfigToValue(c);
    EXPECT_EQ(ConfigFromValue(v), c) << ConfigToYaml(c);
    EXPECT_EQ(ConfigToValue(ConfigFromValue(v)), v);
  }
  // Doubles keep their bits; strings that read as numbers stay strings.
  const ConfigValue v = ConfigToValue(configs[2]);
  EXPECT_EQ(v.FindPath("env.area_m")->AsDouble(), 1e-5);
  EXPECT_EQ(v.FindPath("env.reward.c1")->AsDouble(), 0.1 + 0.2);
  EXPECT_EQ(v.FindPath("env.terrain.dem_path")->AsString(), "123");
  EXPECT_EQ(ConfigFromValue(ConfigValue::Map{{"env.terrain.dem_path", "1e5"}}).env.terrain.dem_path,
            "1e5");
}

TEST(ConfigValueTest, ValuesReadByTheYamlRulesAndMessages) {
  // Nested and dotted keys are the same key, as in YAML.
  ConfigValue nested;
  nested["env"]["grid"]["cells"] = 16;
  EXPECT_EQ(ConfigFromValue(nested), DefaultConfig({"env.grid.cells=16"}));
  EXPECT_EQ(ConfigFromValue(ConfigValue::Map{{"env.grid.cells", 16}}), ConfigFromValue(nested));
  EXPECT_EQ(ConfigFromValue(ConfigValue()), Config{});
  // The YAML reader's messages, without a file's line and column.
  const auto from = [](const ConfigValue& v) {
    return MessageOf<std::invalid_argument>([&] { ConfigFromValue(v); });
  };
  EXPECT_EQ(from(ConfigValue::Map{{"env.grid.celss", 8}}),
            "env.grid.celss: unknown key (did you mean env.grid.cells?)");
  EXPECT_EQ(from(ConfigValue::Map{{"env.users.count", "5"}}),
            "env.users.count: expected an integer, got the string '5'");
  EXPECT_EQ(from(ConfigValue::Map{{"env.users.count", "abc"}}),
            "env.users.count: expected an integer, got 'abc'");
  EXPECT_EQ(from(ConfigValue::Map{{"env.users.count", 1.0}}),
            "env.users.count: expected an integer, got '1.0'");
  EXPECT_EQ(from(ConfigValue::Map{{"env.users.count", 0}}), "env.users.count: must be >= 1, got 0");
  EXPECT_EQ(from(ConfigValue::Map{{"env.pca.fit_while_acting", 1}}),
            "env.pca.fit_while_acting: expected true or false, got '1'");
  EXPECT_EQ(from(ConfigValue::Map{{"agent.lr", 5e-4}}),
            "agent.lr: unknown key (did you mean agent.per?)");
  EXPECT_EQ(from(ConfigValue::Map{{"seed", 1}, {"seed", 2}}), "seed: duplicate key");
  EXPECT_EQ(from(ConfigValue(3)), "config: expected a mapping at the top level, got '3'");
  EXPECT_EQ(from(ConfigValue::Map{{"env.grid.cells", std::numeric_limits<std::uint64_t>::max()}}),
            "env.grid.cells: integer out of range, got 18446744073709551615");
  ConfigValue deep = 1;
  for (int i = 0; i < kMaxConfigValueDepth + 1; ++i) deep = ConfigValue::List{deep};
  const std::string too_deep = from(ConfigValue::Map{{"agent", deep}});
  EXPECT_EQ(too_deep.rfind("agent[0][0]", 0), 0u) << too_deep;
  EXPECT_NE(too_deep.find(": nested deeper than 100 levels"), std::string::npos) << too_deep;
}

TEST(ConfigValueTest, ValueOverridesReadAsTextOverrides) {
  const Config base = DefaultConfig();
  EXPECT_EQ(
      WithOverrides(base,
                    std::vector<ConfigOverride>{{"env.grid.cells", 48},
                                                {"env.terrain.center", ConfigValue::List{1.5, 2.0}},
                                                {"agent.td3.actor_lr", 5e-4}}),
      WithOverrides(
          base, {"env.grid.cells=48", "env.terrain.center=[1.5, 2.0]", "agent.td3.actor_lr=5e-4"}));
  EXPECT_EQ(ConfigFromValue(ConfigValue(),
                            std::vector<ConfigOverride>{{"env.reward.backhaul_min_dbm", -80.0}}),
            DefaultConfig({"env.reward.backhaul_min_dbm=-80.0"}));
  // One layer: the PCA choice of a value override clears the others.
  EXPECT_FALSE(
      DefaultConfig(std::vector<ConfigOverride>{{"env.pca.n_components", 8}}).env.pca.variance);
  const auto over = [&](const std::string& key, const ConfigValue& value) {
    return MessageOf<std::invalid_argument>([&] {
      WithOverrides(base, std::vector<ConfigOverride>{{key, value}});
    });
  };
  EXPECT_EQ(over("env.grid.celss", 8),
            "env.grid.celss: unknown key (did you mean env.grid.cells?) (in override "
            "'env.grid.celss=8')");
  EXPECT_EQ(over("env.users.count", "5"),
            "env.users.count: expected an integer, got the string '5' (in override "
            "'env.users.count=\"5\"')");
  EXPECT_EQ(over("env.terrain.center", ConfigValue::List{1.0}),
            "env.terrain.center: expected null or a sequence of 2 numbers, got a sequence of 1 "
            "(in override 'env.terrain.center=[1.0]')");
  EXPECT_EQ(over(" ", 5), "override ' =5': expected KEY=VALUE (empty key)");
  EXPECT_EQ(over("seed", -1), "seed: must be >= 0, got -1");
}

}  // namespace
}  // namespace uavrelay
