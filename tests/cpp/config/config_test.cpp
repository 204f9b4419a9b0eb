// Config (config.hpp): Table 2 defaults, every key from YAML and from an
// override, the PCA selection rule, extra sections, the YAML round trip,
// files and the shipped configs/*.yaml. The messages of bad input are
// config_messages_test.cpp's.
#include "uavrelay/config/config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "config/config_test_messages.hpp"
#include "test_messages.hpp"
#include "uavrelay/error.hpp"

namespace uavrelay {
namespace {

namespace fs = std::filesystem;

using testing_config::OverrideError;
using testing_config::YamlError;
using uavrelay::test::MessageOf;

// "a.b.c" + "v" -> "a:\n  b:\n    c: v\n"
std::string Nested(const std::string& path, const std::string& value) {
  std::string out, indent;
  std::size_t begin = 0;
  for (std::size_t dot = path.find('.'); dot != std::string::npos; dot = path.find('.', begin)) {
    out += indent + path.substr(begin, dot - begin) + ":\n";
    indent += "  ";
    begin = dot + 1;
  }
  return out + indent + path.substr(begin) + ": " + value + "\n";
}

fs::path ConfigsDir() { return fs::path(UAVRELAY_SOURCE_DIR) / "configs"; }

TEST(ConfigTest, DefaultsAreTable2) {
  const Config c = DefaultConfig();
  EXPECT_EQ(c.seed, 0);
  EXPECT_EQ(c.env.area_m, 28000.0);
  EXPECT_EQ(c.env.users.count, 15);
  EXPECT_EQ(c.env.users.height_m, 1.5);
  EXPECT_EQ(c.env.users.max_spread_m, 10000.0);
  EXPECT_EQ(c.env.bs.height_m, 10.0);
  EXPECT_EQ(c.env.bs.power_dbm, 36.98);
  EXPECT_EQ(c.env.uavs.power_dbm, 36.98);
  EXPECT_EQ(c.env.uavs.count, 1);
  EXPECT_EQ(c.env.uavs.min_height_m, 10.0);
  EXPECT_EQ(c.env.uavs.max_height_m, 300.0);
  EXPECT_EQ(c.env.radio.forest_loss_db, 5.0);
  EXPECT_EQ(c.env.pca.variance, 0.995);
  EXPECT_FALSE(c.env.pca.n_components || c.env.pca.fraction);
  EXPECT_EQ(c.env.observation.mode, "pca_stack");
  EXPECT_TRUE(c.extra_sections.empty());
  EXPECT_EQ(c, Config{});
  EXPECT_EQ(ConfigFromYaml(""), c);
  EXPECT_EQ(ConfigFromYaml("# only a comment\n"), c);
  EXPECT_EQ(ConfigFromYaml("env:\n"), c);
}

struct KeyCase {
  std::string path;
  std::string value;                 // YAML
  std::function<void(Config&)> set;  // the expected effect on the defaults
  std::string companion = "";        // more "key: value" lines the value needs
};

std::vector<KeyCase> KeyCases() {
  return {
      {"seed", "42", [](Config& c) { c.seed = 42; }},
      {"env.area_m", "10000.5", [](Config& c) { c.env.area_m = 10000.5; }},
      {"env.grid.cells", "32", [](Config& c) { c.env.cells = 32; }},
      {"env.terrain.source", "file",
       [](Config& c) { c.env.terrain.source = "file", c.env.terrain.dem_path = "dem.tif"; },
       "env.terrain.dem_path: dem.tif"},
      {"env.terrain.relief_m", "120", [](Config& c) { c.env.terrain.relief_m = 120; }},
      {"env.terrain.forest_fraction", "0.5",
       [](Config& c) { c.env.terrain.forest_fraction = 0.5; }},
      {"env.terrain.seed", "7", [](Config& c) { c.env.terrain.seed = 7; }},
      {"env.terrain.dem_path", "/data/srtm.tif",
       [](Config& c) { c.env.terrain.dem_path = "/data/srtm.tif"; }},
      {"env.terrain.forest_path", "'forest 1.tif'",
       [](Config& c) { c.env.terrain.forest_path = "forest 1.tif"; }},
      {"env.terrain.forest_classes", "[1, 2, 5]",
       [](Config& c) {
         c.env.terrain.forest_classes = {1, 2, 5};
       }},
      {"env.terrain.forest_resampling", "nearest",
       [](Config& c) { c.env.terrain.forest_resampling = "nearest"; }},
      {"env.terrain.center", "[-97.5, 33.25]",
       [](Config& c) {
         c.env.terrain.center = std::array<double, 2>{-97.5, 33.25};
       }},
      {"env.terrain.center_is_lonlat", "false",
       [](Config& c) { c.env.terrain.center_is_lonlat = false; }},
      {"env.terrain.pool_size", "4", [](Config& c) { c.env.terrain.pool_size = 4; }},
      {"env.terrain.split", "heldout", [](Config& c) { c.env.terrain.split = "heldout"; }},
      {"env.terrain.heldout_fraction", "0.25",
       [](Config& c) { c.env.terrain.heldout_fraction = 0.25; }},
      {"env.radio.carrier_hz", "3.5e9", [](Config& c) { c.env.radio.carrier_hz = 3.5e9; }},
      {"env.radio.diffraction", "deygout", [](Config& c) { c.env.radio.diffraction = "deygout"; }},
      {"env.radio.earth_k", "1.0", [](Config& c) { c.env.radio.earth_k = 1.0; }},
      {"env.radio.forest_loss_db", "3", [](Config& c) { c.env.radio.forest_loss_db = 3; }},
      {"env.radio.canopy_height_m", "15", [](Config& c) { c.env.radio.canopy_height_m = 15; }},
      {"env.users.count", "3", [](Config& c) { c.env.users.count = 3; }},
      {"env.users.height_m", "2", [](Config& c) { c.env.users.height_m = 2; }},
      {"env.users.max_spread_m", "5000", [](Config& c) { c.env.users.max_spread_m = 5000; }},
      {"env.users.min_count", "5", [](Config& c) { c.env.users.min_count = 5; }},
      {"env.users.min_spread_m", "2500", [](Config& c) { c.env.users.min_spread_m = 2500; }},
      {"env.users.layout", "clustered", [](Config& c) { c.env.users.layout = "clustered"; }},
      {"env.users.clusters", "2", [](Config& c) { c.env.users.clusters = 2; }},
      {"env.users.cluster_radius_m", "300", [](Config& c) { c.env.users.cluster_radius_m = 300; }},
      {"env.users.mobility", "random_walk",
       [](Config& c) { c.env.users.mobility = "random_walk"; }},
      {"env.users.speed_m_per_step", "12.5",
       [](Config& c) { c.env.users.speed_m_per_step = 12.5; }},
      {"env.users.min_speed_m_s", "0.5", [](Config& c) { c.env.users.min_speed_m_s = 0.5; }},
      {"env.users.max_speed_m_s", "15", [](Config& c) { c.env.users.max_speed_m_s = 15; }},
      {"env.users.pause_s", "30", [](Config& c) { c.env.users.pause_s = 30; }},
      {"env.users.gauss_markov_alpha", "0.5",
       [](Config& c) { c.env.users.gauss_markov_alpha = 0.5; }},
      {"env.users.gauss_markov_speed_std_m_s", "2",
       [](Config& c) { c.env.users.gauss_markov_speed_std_m_s = 2; }},
      {"env.users.gauss_markov_direction_std_rad", "0.25",
       [](Config& c) { c.env.users.gauss_markov_direction_std_rad = 0.25; }},
      {"env.bs.height_m", "25", [](Config& c) { c.env.bs.height_m = 25; }},
      {"env.bs.power_dbm", "40", [](Config& c) { c.env.bs.power_dbm = 40; }},
      {"env.bs.placement", "edge", [](Config& c) { c.env.bs.placement = "edge"; }},
      {"env.bs.edge_margin_m", "500", [](Config& c) { c.env.bs.edge_margin_m = 500; }},
      {"env.uavs.count", "2", [](Config& c) { c.env.uavs.count = 2; }},
      {"env.uavs.power_dbm", "30", [](Config& c) { c.env.uavs.power_dbm = 30; }},
      {"env.uavs.min_height_m", "20", [](Config& c) { c.env.uavs.min_height_m = 20; }},
      {"env.uavs.max_height_m", "250", [](Config& c) { c.env.uavs.max_height_m = 250; }},
      {"env.uavs.start", "random", [](Config& c) { c.env.uavs.start = "random"; }},
      {"env.uavs.start_height_m", "50", [](Config& c) { c.env.uavs.start_height_m = 50; }},
      {"env.uavs.min_separation_m", "250", [](Config& c) { c.env.uavs.min_separation_m = 250; }},
      {"env.movement.max_horizontal_m", "800",
       [](Config& c) { c.env.movement.max_horizontal_m = 800; }},
      {"env.movement.max_vertical_m", "10", [](Config& c) { c.env.movement.max_vertical_m = 10; }},
      {"env.action.base", "oracle_hint",
       [](Config& c) { c.env.action.base = "oracle_hint", c.env.observation.oracle_hint = true; },
       "env.observation.oracle_hint: true"},
      {"env.action.residual_scale", "0.25",
       [](Config& c) {
         c.env.action.residual_scale = 0.25, c.env.action.base = "oracle_hint",
         c.env.observation.oracle_hint = true;
       },
       "env.action.base: oracle_hint\nenv.observation.oracle_hint: true"},
      {"env.episode.steps", "50", [](Config& c) { c.env.episode.steps = 50; }},
      {"env.episode.step_duration_s", "25", [](Config& c) { c.env.episode.step_duration_s = 25; }},
      {"env.scenario.redraw", "per_episode",
       [](Config& c) { c.env.scenario.redraw = "per_episode"; }},
      {"env.scenario.split", "train", [](Config& c) { c.env.scenario.split = "train"; }},
      {"env.reward.c1", "0.5", [](Config& c) { c.env.reward.c1 = 0.5; }},
      {"env.reward.c2", "-2", [](Config& c) { c.env.reward.c2 = -2; }},
      {"env.reward.c3", "3", [](Config& c) { c.env.reward.c3 = 3; }},
      {"env.reward.r1", "step", [](Config& c) { c.env.reward.r1 = "step"; }},
      {"env.reward.r2", "printed", [](Config& c) { c.env.reward.r2 = "printed"; }},
      {"env.reward.r3", "printed", [](Config& c) { c.env.reward.r3 = "printed"; }},
      {"env.reward.oracle_margin_db", "2", [](Config& c) { c.env.reward.oracle_margin_db = 2; }},
      {"env.reward.backhaul_min_dbm", "-80",
       [](Config& c) { c.env.reward.backhaul_min_dbm = -80; }},
      {"env.reward.backhaul_penalty", "4", [](Config& c) { c.env.reward.backhaul_penalty = 4; }},
      {"env.reward.separation_penalty", "3",
       [](Config& c) { c.env.reward.separation_penalty = 3; }},
      {"env.observation.mode", "raw", [](Config& c) { c.env.observation.mode = "raw"; }},
      {"env.observation.min_dbm", "-120", [](Config& c) { c.env.observation.min_dbm = -120; }},
      {"env.observation.max_dbm", "-30", [](Config& c) { c.env.observation.max_dbm = -30; }},
      {"env.observation.coverage_threshold_dbm", "-95",
       [](Config& c) { c.env.observation.coverage_threshold_dbm = -95; }},
      {"env.observation.channels", "[coverage, users, terrain]",
       [](Config& c) {
         c.env.observation.channels = {"coverage", "users", "terrain"};
         c.env.observation.mode = "raw";
       },
       "env.observation.mode: raw"},
      {"env.observation.centered", "true",
       [](Config& c) { c.env.observation.centered = true, c.env.observation.mode = "raw"; },
       "env.observation.mode: raw"},
      {"env.observation.vector", "relative",
       [](Config& c) { c.env.observation.vector = "relative"; }},
      {"env.observation.vector_history", "2",
       [](Config& c) { c.env.observation.vector_history = 2; }},
      {"env.observation.user_noise_m", "200",
       [](Config& c) { c.env.observation.user_noise_m = 200; }},
      {"env.observation.user_noise_redraw", "per_step",
       [](Config& c) { c.env.observation.user_noise_redraw = "per_step"; }},
      {"env.observation.oracle_hint", "true",
       [](Config& c) { c.env.observation.oracle_hint = true; }},
      {"env.observation.oracle_hint_lead", "1",
       [](Config& c) {
         c.env.observation.oracle_hint_lead = 1, c.env.observation.oracle_hint = true;
       },
       "env.observation.oracle_hint: true"},
      {"env.observation.oracle_hint_search", "reachable",
       [](Config& c) {
         c.env.observation.oracle_hint_search = "reachable", c.env.observation.oracle_hint = true;
       },
       "env.observation.oracle_hint: true"},
      {"env.observation.oracle_hint_moves", "7",
       [](Config& c) { c.env.observation.oracle_hint_moves = 7; }},
      {"env.observation.oracle_hint_samples", "4",
       [](Config& c) { c.env.observation.oracle_hint_samples = 4; }},
      {"env.observation.oracle_hint_spread_m", "100",
       [](Config& c) { c.env.observation.oracle_hint_spread_m = 100; }},
      {"env.observation.oracle_hint_margin_db", "2",
       [](Config& c) { c.env.observation.oracle_hint_margin_db = 2; }},
      {"env.observation.oracle_hint_ties", "nearest",
       [](Config& c) { c.env.observation.oracle_hint_ties = "nearest"; }},
      {"env.observation.oracle_hint_tie_hits", "2",
       [](Config& c) { c.env.observation.oracle_hint_tie_hits = 2; }},
      {"env.pca.mode", "maps", [](Config& c) { c.env.pca.mode = "maps"; }},
      {"env.pca.n_components", "5",
       [](Config& c) { c.env.pca.n_components = 5, c.env.pca.variance.reset(); }},
      {"env.pca.fraction", "0.25",
       [](Config& c) { c.env.pca.fraction = 0.25, c.env.pca.variance.reset(); }},
      {"env.pca.variance", "0.9", [](Config& c) { c.env.pca.variance = 0.9; }},
      {"env.pca.stack_depth", "2", [](Config& c) { c.env.pca.stack_depth = 2; }},
      {"env.pca.fit_batch_maps", "10", [](Config& c) { c.env.pca.fit_batch_maps = 10; }},
      {"env.pca.warmup_maps", "5", [](Config& c) { c.env.pca.warmup_maps = 5; }},
      {"env.pca.fit_while_acting", "true", [](Config& c) { c.env.pca.fit_while_acting = true; }},
  };
}

TEST(ConfigTest, EveryKeyIsSettableFromYamlAndFromAnOverride) {
  const std::vector<KeyCase> cases = KeyCases();
  ASSERT_EQ(cases.size(), ConfigKeyPaths().size());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const KeyCase& k = cases[i];
    SCOPED_TRACE(k.path);
    EXPECT_EQ(k.path, ConfigKeyPaths()[i]);
    Config expected;
    k.set(expected);
    ASSERT_NE(expected, Config{});
    std::string yaml = Nested(k.path, k.value);
    std::vector<std::string> overrides = {k.path + "=" + k.value};
    std::istringstream companions(k.companion);  // one "key: value" per line
    for (std::string line; std::getline(companions, line);) {
      yaml += line + "\n";  // a dotted key at the root
      const std::size_t colon = line.find(": ");
      overrides.push_back(line.substr(0, colon) + "=" + line.substr(colon + 2));
    }
    EXPECT_EQ(ConfigFromYaml(yaml), expected) << yaml;
    EXPECT_EQ(DefaultConfig(overrides), expected);
    EXPECT_EQ(ConfigFromYaml("", "", overrides), expected);
    EXPECT_EQ(ConfigFromYaml(ConfigToYaml(expected)), expected);
  }
}

TEST(ConfigTest, KeyPathsScriptsRelyOn) {
  const Config c = ConfigFromYaml(
      "seed: 9\nenv:\n  grid: {cells: 24}\n  users: {count: 4}\n  uavs: {count: 2}\n"
      "  episode: {steps: 30}\n  observation: {mode: pca}\n");
  EXPECT_EQ(c.seed, 9);
  EXPECT_EQ(c.env.cells, 24);
  EXPECT_EQ(c.env.users.count, 4);
  EXPECT_EQ(c.env.uavs.count, 2);
  EXPECT_EQ(c.env.episode.steps, 30);
  EXPECT_EQ(c.env.observation.mode, "pca");
  EXPECT_EQ(DefaultConfig({"seed=9", "env.grid.cells=24", "env.users.count=4", "env.uavs.count=2",
                           "env.episode.steps=30", "env.observation.mode=pca"}),
            c);
}

TEST(ConfigTest, PcaSelectionRule) {
  // One of n_components / fraction clears the default variance...
  Config c = ConfigFromYaml("env: {pca: {n_components: 8}}");
  EXPECT_EQ(c.env.pca.n_components, 8);
  EXPECT_FALSE(c.env.pca.variance);
  c = DefaultConfig({"env.pca.fraction=0.2"});
  EXPECT_EQ(c.env.pca.fraction, 0.2);
  EXPECT_FALSE(c.env.pca.variance);
  // ... unless the same layer sets variance too: then two are set.
  EXPECT_EQ(YamlError("env: {pca: {n_components: 8, variance: 0.99}}"),
            "env.pca: set at most one of n_components, fraction, variance; got n_components=8, "
            "variance=0.99");
  EXPECT_NO_THROW(DefaultConfig({"env.pca.n_components=8"}));
  EXPECT_THROW(DefaultConfig({"env.pca.n_components=8", "env.pca.fraction=0.1"}),
               std::invalid_argument);
  EXPECT_NO_THROW(DefaultConfig({"env.pca.n_components=8", "env.pca.variance=null"}));
  // Explicit nulls are fine, all null keeps the whole basis.
  c = ConfigFromYaml("env: {pca: {n_components: null, fraction: null, variance: null}}");
  EXPECT_FALSE(c.env.pca.n_components || c.env.pca.fraction || c.env.pca.variance);
  c = ConfigFromYaml("env: {pca: {variance: ~}}");
  EXPECT_FALSE(c.env.pca.variance);
  // A later layer's choice replaces an earlier one's.
  c = ConfigFromYaml("env: {pca: {fraction: 0.3}}", "", {"env.pca.n_components=4"});
  EXPECT_EQ(c.env.pca.n_components, 4);
  EXPECT_FALSE(c.env.pca.fraction || c.env.pca.variance);
  c = WithOverrides(c, {"env.pca.variance=0.9"});
  EXPECT_EQ(c.env.pca.variance, 0.9);
  EXPECT_FALSE(c.env.pca.fraction || c.env.pca.n_components);
  // The round trip keeps the selection.
  EXPECT_EQ(ConfigFromYaml(ConfigToYaml(c)), c);
  // Component counts are bounded by the features of a map.
  EXPECT_THROW(DefaultConfig({"env.grid.cells=16", "env.pca.n_components=17"}),
               std::invalid_argument);
}

TEST(ConfigTest, PcaBounds) {
  EXPECT_EQ(
      OverrideError("env.pca.n_components=65")
          .rfind("env.pca.n_components: must be in [1, 64] (the features of a map in rows mode", 0),
      0u);
  EXPECT_NO_THROW(DefaultConfig({"env.pca.mode=maps", "env.pca.n_components=65"}));
  EXPECT_EQ(OverrideError("env.pca.n_components=0").rfind("env.pca.n_components: must be in", 0),
            0u);
  EXPECT_EQ(OverrideError("env.pca.fraction=0"), "env.pca.fraction: must be > 0, got 0");
  EXPECT_EQ(OverrideError("env.pca.variance=1.5"), "env.pca.variance: must be <= 1, got 1.5");
  EXPECT_EQ(OverrideError("env.pca.warmup_maps=0"),
            "env.pca.warmup_maps: must be >= 1 when env.observation.mode is 'pca_stack', got 0");
  EXPECT_NO_THROW(DefaultConfig({"env.observation.mode=raw", "env.pca.warmup_maps=0"}));
}

TEST(ConfigTest, ExtraSectionsAreKeptAsYaml) {
  Config c = ConfigFromYaml(
      "agent:\n  td3: {actor_lr: 1.0e-3, observation: 'raw'}\n  batch_size: 100\n"
      "train: {episodes: 500}\n");
  ASSERT_EQ(c.extra_sections.size(), 2u);
  EXPECT_NE(c.extra_sections["agent"].find("batch_size: 100"), std::string::npos);
  EXPECT_NE(c.extra_sections["agent"].find("observation: raw"), std::string::npos);
  EXPECT_NE(c.extra_sections["train"].find("episodes: 500"), std::string::npos);
  EXPECT_EQ(ConfigFromYaml(ConfigToYaml(c)), c);
  // Overrides reach into them, creating sections and mappings as needed.
  c = WithOverrides(c, {"agent.td3.actor_lr=5e-4", "agent.etd3.gamma=0.9", "train={episodes: 10}"});
  EXPECT_NE(c.extra_sections["agent"].find("actor_lr: 5.0e-04"), std::string::npos);
  EXPECT_NE(c.extra_sections["agent"].find("etd3:"), std::string::npos);
  EXPECT_EQ(c.extra_sections["train"], "episodes: 10");
  EXPECT_EQ(ConfigFromYaml(ConfigToYaml(c)), c);
  EXPECT_EQ(MessageOf([&] { WithOverrides(c, {"agent.batch_size.x=1"}); }),
            "agent.batch_size.x: unknown key (did you mean agent.batch_size?) (in override "
            "'agent.batch_size.x=1')");
  // The text is canonical: block mappings, flow lists of scalars, numbers
  // as YAML 1.1 readers (PyYAML) also read them, strings plain when no
  // reader could take them for something else.
  EXPECT_EQ(DefaultConfig({"agent={actor_lr: 1e-4, critic_lr: 2E-3, gamma: .5e0, "
                           "batch_size: +150, dense: [16, 0032], huber: True, "
                           "observation: 'pca', etd3: {}}"})
                .extra_sections.at("agent"),
            "actor_lr: 1.0e-04\ncritic_lr: 0.002\ngamma: 0.5\nbatch_size: 150\n"
            "dense: [16, 32]\nhuber: true\nobservation: pca\netd3: {}");
  // Dotted keys at the root reach into them too.
  EXPECT_EQ(ConfigFromYaml("agent.gamma: 0.5\n").extra_sections.at("agent"), "gamma: 0.5");
  // Their keys are checked where they are written, with line and column.
  EXPECT_EQ(MessageOf([] { ConfigFromYaml("seed: 1\nagent:\n  etd3: {tua: 0.1}\n", "a.yaml"); }),
            "agent.etd3.tua: unknown key (did you mean agent.etd3.tau?) (a.yaml, line 3, "
            "column 10)");
  EXPECT_EQ(MessageOf([] { ConfigFromYaml("train:\n  episodes: many\n", "a.yaml"); }),
            "train.episodes: expected an integer, got 'many' (a.yaml, line 2, column 3)");
  EXPECT_EQ(MessageOf([] { ConfigFromYaml("experiment: {runs: 3}\n", "a.yaml"); }),
            "experiment: unknown key (a.yaml, line 1, column 1)");
  // And their values are validated for every algorithm.
  EXPECT_EQ(MessageOf([] { ConfigFromYaml("agent: {td3_pca: {tau: 2}}\n"); }),
            "agent.tau: must be in (0, 1], got 2");
  // Other names are not extra sections.
  Config bad;
  bad.extra_sections["model"] = "a: 1";
  EXPECT_EQ(MessageOf([&] { bad.Validate(); }),
            "model: not a configuration section (extra sections are agent, train)");
  bad.extra_sections = {{"agent", "a: [1"}};
  EXPECT_EQ(MessageOf([&] { bad.Validate(); }).rfind("agent: not valid YAML text", 0), 0u);
  EXPECT_EQ(ExtraConfigSections(), (std::vector<std::string>{"agent", "train"}));
}

TEST(ConfigTest, RoundTrip) {
  EXPECT_EQ(ConfigFromYaml(ConfigToYaml(Config{})), Config{});
  Config c = DefaultConfig(
      {"seed=123456789012", "env.area_m=12345.678901234567", "env.radio.carrier_hz=2.4e9",
       "env.terrain.center=[-97.1, 33.0]", "env.terrain.dem_path='123'",
       "env.terrain.forest_path='a: b.tif'", "env.terrain.forest_classes=[]",
       "env.reward.c2=1e-300", "env.reward.backhaul_min_dbm=-95.5", "env.pca.fraction=0.22",
       "env.terrain.seed=0", "agent={td3: {actor_lr: 0.001}, warmup_start: 'env'}"});
  const std::string yaml = ConfigToYaml(c);
  EXPECT_EQ(ConfigFromYaml(yaml), c) << yaml;
  EXPECT_EQ(ConfigToYaml(ConfigFromYaml(yaml)), yaml);
  // Every key is written, unset optionals as null, floats with a '.'.
  for (const std::string& path : ConfigKeyPaths()) {
    EXPECT_NE(yaml.find(path.substr(path.rfind('.') + 1) + ":"), std::string::npos) << path;
  }
  EXPECT_NE(yaml.find("n_components: null"), std::string::npos);
  EXPECT_NE(yaml.find("area_m: 12345.678901234567"), std::string::npos);
  EXPECT_NE(yaml.find("carrier_hz: 2.4e+09"), std::string::npos);
  EXPECT_NE(yaml.find("dem_path: \"123\""), std::string::npos);
  const std::string d = ConfigToYaml(Config{});
  EXPECT_NE(d.find("area_m: 28000.0"), std::string::npos);
  EXPECT_NE(d.find("variance: 0.995"), std::string::npos);
  EXPECT_NE(d.find("center: null"), std::string::npos);
  EXPECT_NE(d.find("dem_path: \"\""), std::string::npos);
}

TEST(ConfigTest, Files) {
  const fs::path dir = fs::temp_directory_path() / "uavrelay_config_test";
  fs::create_directories(dir);
  EXPECT_EQ(MessageOf<Error>([&] { LoadConfig((dir / "missing.yaml").string()); }),
            (dir / "missing.yaml").string() + ": cannot read");
  EXPECT_EQ(MessageOf<Error>([&] { LoadConfig(dir.string()); }),
            dir.string() + ": cannot read (a directory)");
  const fs::path file = dir / "c.yaml";
  { std::ofstream(file) << "env:\n  grid:\n    cells: 20\n  users: {count: x}\n"; }
  EXPECT_EQ(
      MessageOf([&] { LoadConfig(file.string()); }),
      "env.users.count: expected an integer, got 'x' (" + file.string() + ", line 4, column 11)");
  { std::ofstream(file) << "env:\n  grid:\n    cells: 20\n"; }
  EXPECT_EQ(LoadConfig(file.string()).env.cells, 20);
  EXPECT_EQ(LoadConfig(file.string(), {"env.grid.cells=22"}).env.cells, 22);
  fs::remove_all(dir);
}

TEST(ConfigTest, ShippedConfigsLoad) {
  const Config quick = LoadConfig((ConfigsDir() / "quick.yaml").string());
  EXPECT_LE(quick.env.cells, 32);
  EXPECT_LE(quick.env.episode.steps, 100);
  const Config paper = LoadConfig((ConfigsDir() / "paper.yaml").string());
  EXPECT_EQ(paper.env.cells, 64);
  EXPECT_EQ(paper.env.users.count, 15);
  EXPECT_EQ(paper.env.users.height_m, 1.5);
  EXPECT_EQ(paper.env.bs.height_m, 10.0);
  EXPECT_EQ(paper.env.bs.power_dbm, 36.98);
  EXPECT_EQ(paper.env.uavs.power_dbm, 36.98);
  EXPECT_EQ(paper.env.uavs.min_height_m, 10.0);
  EXPECT_EQ(paper.env.uavs.max_height_m, 300.0);
  EXPECT_EQ(paper.env.area_m, 28000.0);
  EXPECT_EQ(paper.env.users.max_spread_m, 10000.0);
  EXPECT_EQ(paper.env.pca.variance, 0.995);
  ASSERT_TRUE(paper.extra_sections.count("agent"));
  EXPECT_NE(paper.extra_sections.at("agent").find("batch_size: 100"), std::string::npos);
  EXPECT_EQ(ConfigFromYaml(ConfigToYaml(paper)), paper);
  EXPECT_EQ(ConfigFromYaml(ConfigToYaml(quick)), quick);
}

TEST(ConfigTest, Conversions) {
  const Config c = DefaultConfig({"env.radio.diffraction=deygout", "env.radio.carrier_hz=9e8",
                                  "env.pca.mode=maps", "env.pca.n_components=12",
                                  "env.pca.stack_depth=3", "env.pca.fit_batch_maps=7"});
  const RadioModel r = ToRadioModel(c.env.radio);
  EXPECT_EQ(r.diffraction, Diffraction::kDeygout);
  EXPECT_EQ(r.carrier_hz, 9e8);
  EXPECT_EQ(r.earth_k, 4.0 / 3.0);
  EXPECT_EQ(r.forest_loss_db, 5.0);
  EXPECT_NO_THROW(r.Validate());
  const MapCompressorOptions o = ToCompressorOptions(c.env.pca);
  EXPECT_EQ(o.mode, CompressionMode::kMaps);
  EXPECT_EQ(o.pca.n_components, 12);
  EXPECT_FALSE(o.pca.variance || o.pca.fraction);
  EXPECT_EQ(o.stack_depth, 3);
  EXPECT_EQ(o.fit_batch_maps, 7);
  EXPECT_NO_THROW(o.Validate());
  const MapCompressorOptions d = ToCompressorOptions(PcaConfig{});
  EXPECT_EQ(d.pca.variance, 0.995);
  EXPECT_FALSE(d.pca.n_components || d.pca.fraction);
  RadioConfig bad;
  bad.diffraction = "x";
  EXPECT_EQ(MessageOf([&] { ToRadioModel(bad); }).rfind("env.radio.diffraction: must be", 0), 0u);
}

TEST(ConfigTest, Equality) {
  Config a, b;
  EXPECT_EQ(a, b);
  b.env.terrain.center = std::array<double, 2>{1, 2};
  EXPECT_NE(a, b);
  b = a;
  b.extra_sections["agent"] = "x: 1";
  EXPECT_NE(a, b);
  b = a;
  b.env.pca.variance.reset();
  EXPECT_NE(a, b);
}

}  // namespace
}  // namespace uavrelay
