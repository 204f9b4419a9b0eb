// Config (config.hpp): the messages of bad input, which name the full key
// path and the value: unknown keys (with suggestions), wrong types, numbers
// in YAML's forms and out of range, impossible values, enums, the override
// syntax, adversarial YAML, anchors and merge keys, and random bytes.
#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <string>

#include "config/config_test_messages.hpp"
#include "test_messages.hpp"
#include "uavrelay/config/config.hpp"
#include "uavrelay/error.hpp"

namespace uavrelay {
namespace {

using testing_config::OverrideError;
using testing_config::YamlError;
using uavrelay::test::MessageOf;

TEST(ConfigTest, MessagesNameTheFullKeyPath) {
  EXPECT_EQ(YamlError("env:\n  users:\n    count: 0\n"), "env.users.count: must be >= 1, got 0");
  EXPECT_EQ(OverrideError("env.users.count=0"), "env.users.count: must be >= 1, got 0");
  EXPECT_EQ(OverrideError("env.users.count=10001"), "env.users.count: must be <= 10000, got 10001");
  EXPECT_EQ(OverrideError("env.uavs.count=-1"), "env.uavs.count: must be >= 1, got -1");
}

TEST(ConfigTest, UnknownKeysAreErrorsWithSuggestions) {
  EXPECT_EQ(YamlError("env:\n  grid:\n    celss: 8\n"),
            "env.grid.celss: unknown key (did you mean env.grid.cells?) (line 3, column 5)");
  EXPECT_EQ(
      MessageOf([] { ConfigFromYaml("env:\n  grid:\n    celss: 8\n", "x.yaml"); }),
      "env.grid.celss: unknown key (did you mean env.grid.cells?) (x.yaml, line 3, column 5)");
  EXPECT_EQ(OverrideError("env.grid.celss=8"),
            "env.grid.celss: unknown key (did you mean env.grid.cells?) "
            "(in override 'env.grid.celss=8')");
  EXPECT_EQ(YamlError("env: {cells: 8}\n")
                .rfind("env.cells: unknown key (did you mean env.grid.cells?)", 0),
            0u);
  EXPECT_EQ(YamlError("evn: {}\n").rfind("evn: unknown key (did you mean env?)", 0), 0u);
  EXPECT_EQ(YamlError("agnet: {}\n").rfind("agnet: unknown key (did you mean agent?)", 0), 0u);
  EXPECT_EQ(YamlError("env: {users: {height: 2}}\n")
                .rfind("env.users.height: unknown key (did you mean env.users.height_m?)", 0),
            0u);
  EXPECT_EQ(YamlError("completely_unrelated: 1\n").rfind("completely_unrelated: unknown key", 0),
            0u);
  EXPECT_EQ(YamlError("completely_unrelated: 1\n").find("did you mean"), std::string::npos);
  EXPECT_EQ(
      YamlError("env: {pca: {n_components: 4, extra: 1}}\n").rfind("env.pca.extra: unknown key", 0),
      0u);
  EXPECT_EQ(YamlError("env:\n  users: {count: 3}\n  users: {count: 4}\n")
                .rfind("env.users: duplicate key", 0),
            0u);
}

TEST(ConfigTest, WrongTypesAreErrors) {
  EXPECT_EQ(YamlError("env: {users: {count: abc}}")
                .rfind("env.users.count: expected an integer, got 'abc'", 0),
            0u);
  EXPECT_EQ(OverrideError("env.users.count=abc"),
            "env.users.count: expected an integer, got 'abc' (in override 'env.users.count=abc')");
  EXPECT_EQ(YamlError("env: {users: {count: 1.5}}")
                .rfind("env.users.count: expected an integer, got '1.5'", 0),
            0u);
  EXPECT_EQ(YamlError("env: {users: {count: 15.0}}")
                .rfind("env.users.count: expected an integer, got '15.0'", 0),
            0u);
  EXPECT_EQ(YamlError("env: {users: {count: [1]}}")
                .rfind("env.users.count: expected an integer, got a sequence", 0),
            0u);
  EXPECT_EQ(YamlError("env: {users: {count: {a: 1}}}")
                .rfind("env.users.count: expected an integer, got a mapping", 0),
            0u);
  EXPECT_EQ(YamlError("env: {users: {count: '5'}}")
                .rfind("env.users.count: expected an integer, got the string '5'", 0),
            0u);
  EXPECT_EQ(YamlError("env: {users: {count: null}}")
                .rfind("env.users.count: expected an integer, got null", 0),
            0u);
  EXPECT_EQ(YamlError("env: {users: {count: true}}")
                .rfind("env.users.count: expected an integer, got 'true'", 0),
            0u);
  EXPECT_EQ(YamlError("env: {area_m: 'big'}")
                .rfind("env.area_m: expected a number, got the string 'big'", 0),
            0u);
  EXPECT_EQ(YamlError("env: {area_m: 1e3x}").rfind("env.area_m: expected a number, got '1e3x'", 0),
            0u);
  EXPECT_EQ(YamlError("env: {area_m: nan}").rfind("env.area_m: expected a number", 0), 0u);
  EXPECT_EQ(YamlError("env: {radio: {diffraction: [a]}}")
                .rfind("env.radio.diffraction: expected a string, got a sequence", 0),
            0u);
  EXPECT_EQ(YamlError("env: {pca: {fit_while_acting: 1}}")
                .rfind("env.pca.fit_while_acting: expected true or false, got '1'", 0),
            0u);
  EXPECT_EQ(
      YamlError("env: {terrain: {center: [1]}}")
          .rfind(
              "env.terrain.center: expected null or a sequence of 2 numbers, got a sequence of 1",
              0),
      0u);
  EXPECT_EQ(YamlError("env: {terrain: {center: [1, x]}}")
                .rfind("env.terrain.center[1]: expected a number, got 'x'", 0),
            0u);
  EXPECT_EQ(YamlError("env: {terrain: {forest_classes: 3}}")
                .rfind("env.terrain.forest_classes: expected a sequence of integers, got '3'", 0),
            0u);
  EXPECT_EQ(YamlError("env: {terrain: {forest_classes: [1, 2.5]}}")
                .rfind("env.terrain.forest_classes[1]: expected an integer, got '2.5'", 0),
            0u);
  EXPECT_EQ(YamlError("env: 3").rfind("env: expected a mapping, got '3'", 0), 0u);
  EXPECT_EQ(YamlError("env: {users: 3}").rfind("env.users: expected a mapping, got '3'", 0), 0u);
}

TEST(ConfigTest, NumbersAcceptYamlFormsAndRejectOverflow) {
  EXPECT_EQ(ConfigFromYaml("env: {area_m: 2.8e4}").env.area_m, 28000.0);
  EXPECT_EQ(ConfigFromYaml("env: {area_m: +.5e4}").env.area_m, 5000.0);
  EXPECT_EQ(ConfigFromYaml("env: {area_m: 300}").env.area_m, 300.0);
  EXPECT_EQ(ConfigFromYaml("env: {users: {count: +7}}").env.users.count, 7);
  EXPECT_EQ(ConfigFromYaml("env: {users: {count: !!int 7}}").env.users.count, 7);
  EXPECT_EQ(YamlError("env: {users: {count: 99999999999999999999}}")
                .rfind("env.users.count: integer out of range, got 99999999999999999999", 0),
            0u);
  EXPECT_EQ(YamlError("env: {users: {count: 3000000000}}")
                .rfind("env.users.count: integer out of range, got 3000000000", 0),
            0u);
  EXPECT_EQ(YamlError("seed: 99999999999999999999").rfind("seed: integer out of range", 0), 0u);
  EXPECT_EQ(
      YamlError("env: {area_m: 1e400}").rfind("env.area_m: number out of range, got 1e400", 0), 0u);
  EXPECT_EQ(YamlError("env: {users: {count: 1e400}}")
                .rfind("env.users.count: expected an integer, got '1e400'", 0),
            0u);
  EXPECT_EQ(YamlError(std::string("env: {area_m: ") + std::string(100000, '9') + "}")
                .rfind("env.area_m: number out of range", 0),
            0u);
  EXPECT_EQ(YamlError("env: {area_m: 1e300}"), "env.area_m: must be <= 1000000, got 1e+300");
  EXPECT_EQ(YamlError("env: {area_m: .inf}"), "env.area_m: must be finite, got inf");
  EXPECT_EQ(YamlError("seed: -1"), "seed: must be >= 0, got -1");
}

TEST(ConfigTest, NonFiniteWeightsAreErrors) {
  EXPECT_EQ(YamlError("env: {reward: {c1: .nan}}"), "env.reward.c1: must be finite, got nan");
  EXPECT_EQ(OverrideError("env.reward.c2=.NaN"), "env.reward.c2: must be finite, got nan");
  EXPECT_EQ(OverrideError("env.reward.c3=-.inf"), "env.reward.c3: must be finite, got -inf");
  EXPECT_EQ(OverrideError("env.reward.backhaul_min_dbm=.nan"),
            "env.reward.backhaul_min_dbm: must be finite, got nan");
  EXPECT_EQ(OverrideError("env.terrain.center=[.nan, 1]")
                .rfind("env.terrain.center: must be "
                       "finite",
                       0),
            0u);
}

TEST(ConfigTest, ImpossibleValuesAreErrors) {
  EXPECT_EQ(YamlError("env: {uavs: {min_height_m: 300, max_height_m: 10}}"),
            "env.uavs.min_height_m: must be <= env.uavs.max_height_m (10), got 300");
  EXPECT_EQ(YamlError("env: {observation: {min_dbm: -40, max_dbm: -150}}"),
            "env.observation.min_dbm: must be < env.observation.max_dbm (-150), got -40");
  EXPECT_EQ(OverrideError("env.uavs.start_height_m=500"),
            "env.uavs.start_height_m: must be in [env.uavs.min_height_m, env.uavs.max_height_m]"
            " = [10, 300], got 500");
  EXPECT_EQ(OverrideError("env.uavs.start_height_m=5"),
            "env.uavs.start_height_m: must be in [env.uavs.min_height_m, env.uavs.max_height_m]"
            " = [10, 300], got 5");
  EXPECT_EQ(OverrideError("env.users.height_m=-1"), "env.users.height_m: must be >= 0, got -1");
  EXPECT_EQ(OverrideError("env.bs.height_m=-0.5"), "env.bs.height_m: must be >= 0, got -0.5");
  EXPECT_EQ(OverrideError("env.uavs.min_height_m=-5"),
            "env.uavs.min_height_m: must be >= 0, got -5");
  EXPECT_EQ(OverrideError("env.terrain.forest_fraction=1.5"),
            "env.terrain.forest_fraction: must be <= 1, got 1.5");
  EXPECT_EQ(OverrideError("env.terrain.forest_fraction=-0.1"),
            "env.terrain.forest_fraction: must be >= 0, got -0.1");
  EXPECT_EQ(OverrideError("env.area_m=0"), "env.area_m: must be > 0, got 0");
  EXPECT_EQ(OverrideError("env.area_m=-3"), "env.area_m: must be > 0, got -3");
  EXPECT_EQ(OverrideError("env.grid.cells=0"), "env.grid.cells: must be >= 2, got 0");
  EXPECT_EQ(OverrideError("env.grid.cells=5000"), "env.grid.cells: must be <= 4096, got 5000");
  EXPECT_EQ(OverrideError("env.radio.carrier_hz=0"), "env.radio.carrier_hz: must be > 0, got 0");
  EXPECT_EQ(OverrideError("env.radio.earth_k=-1"), "env.radio.earth_k: must be > 0, got -1");
  EXPECT_EQ(OverrideError("env.radio.forest_loss_db=-1"),
            "env.radio.forest_loss_db: must be >= 0, got -1");
  EXPECT_EQ(OverrideError("env.episode.steps=0"), "env.episode.steps: must be >= 1, got 0");
  EXPECT_EQ(OverrideError("env.users.min_speed_m_s=3"),
            "env.users.min_speed_m_s: must be <= env.users.max_speed_m_s (2), got 3");
  EXPECT_EQ(test::MessageOf([] {
              DefaultConfig({"env.users.min_speed_m_s=0", "env.users.mobility=random_waypoint"});
            }),
            "env.users.min_speed_m_s: must be > 0 with env.users.mobility 'random_waypoint', "
            "got 0");
  EXPECT_EQ(OverrideError("env.users.max_spread_m=0"),
            "env.users.max_spread_m: must be > 0, got 0");
  EXPECT_EQ(OverrideError("env.movement.max_vertical_m=-1"),
            "env.movement.max_vertical_m: must be >= 0, got -1");
  EXPECT_EQ(OverrideError("env.bs.power_dbm=1e9"),
            "env.bs.power_dbm: must be <= 1000, got 1000000000");
  EXPECT_EQ(OverrideError("env.terrain.source=file"),
            "env.terrain.dem_path: required when env.terrain.source is 'file'");
  EXPECT_EQ(OverrideError("env.terrain.seed=-2"), "env.terrain.seed: must be >= 0, got -2");
  EXPECT_EQ(OverrideError("env.pca.stack_depth=0"), "env.pca.stack_depth: must be >= 1, got 0");
  EXPECT_EQ(OverrideError("env.pca.fit_batch_maps=0"),
            "env.pca.fit_batch_maps: must be >= 1, got 0");
  EXPECT_EQ(OverrideError("env.terrain.center=[200, 0]")
                .rfind("env.terrain.center: must be "
                       "[longitude",
                       0),
            0u);
  EXPECT_NO_THROW(DefaultConfig(
      {"env.terrain.center=[200000, 3000000]", "env.terrain.center_is_lonlat=false"}));
}

TEST(ConfigTest, EnumsAreChecked) {
  EXPECT_EQ(OverrideError("env.observation.mode=image"),
            "env.observation.mode: must be one of raw, pca, pca_stack; got 'image'");
  EXPECT_EQ(OverrideError("env.reward.r2=both"),
            "env.reward.r2: must be one of signed, printed; got 'both'");
  EXPECT_EQ(OverrideError("env.users.mobility=walk"),
            "env.users.mobility: must be one of static, random_walk, random_waypoint, "
            "gauss_markov; got 'walk'");
  EXPECT_EQ(OverrideError("env.observation.user_noise_redraw=always"),
            "env.observation.user_noise_redraw: must be one of per_episode, per_step; got "
            "'always'");
  EXPECT_EQ(OverrideError("env.uavs.start=above"),
            "env.uavs.start: must be one of above_bs, random; got 'above'");
  EXPECT_EQ(OverrideError("env.scenario.redraw=never"),
            "env.scenario.redraw: must be one of per_episode, per_run; got 'never'");
  EXPECT_EQ(OverrideError("env.terrain.source=dem"),
            "env.terrain.source: must be one of synthetic, file; got 'dem'");
  EXPECT_EQ(OverrideError("env.terrain.forest_resampling=cubic"),
            "env.terrain.forest_resampling: must be one of mode, nearest; got 'cubic'");
  EXPECT_EQ(OverrideError("env.radio.diffraction=fresnel")
                .rfind("env.radio.diffraction: must be "
                       "one of none, single",
                       0),
            0u);
  EXPECT_EQ(OverrideError("env.pca.mode=cols").rfind("env.pca.mode: must be", 0), 0u);
}

TEST(ConfigTest, OverrideSyntax) {
  EXPECT_EQ(OverrideError("abc"), "override 'abc': expected KEY=VALUE");
  EXPECT_EQ(OverrideError("=5"), "override '=5': expected KEY=VALUE (empty key)");
  EXPECT_EQ(OverrideError("env.users.count=[1, 2"),
            "override 'env.users.count=[1, 2': cannot parse the value as YAML: end of sequence "
            "flow not found");
  EXPECT_EQ(DefaultConfig({" env.grid.cells = 32 "}).env.cells, 32);
  EXPECT_EQ(DefaultConfig({"env.terrain.forest_classes=[3, 4]"}).env.terrain.forest_classes,
            (std::vector<int>{3, 4}));
  EXPECT_EQ(DefaultConfig({"env.terrain.forest_classes=[]"}).env.terrain.forest_classes,
            std::vector<int>{});
  EXPECT_EQ(DefaultConfig({"env.terrain.dem_path=a=b.tif"}).env.terrain.dem_path, "a=b.tif");
  EXPECT_EQ(
      DefaultConfig({"env.terrain.dem_path=/x.tif", "env.terrain.dem_path="}).env.terrain.dem_path,
      "");
  EXPECT_FALSE(
      DefaultConfig({"env.reward.backhaul_min_dbm=-80", "env.reward.backhaul_min_dbm=null"})
          .env.reward.backhaul_min_dbm);
  // A section takes a mapping.
  const Config c = DefaultConfig({"env.users={count: 3, height_m: 2}"});
  EXPECT_EQ(c.env.users.count, 3);
  EXPECT_EQ(c.env.users.height_m, 2.0);
  EXPECT_EQ(OverrideError("env.users=3"),
            "env.users: expected a mapping, got '3' (in override 'env.users=3')");
  EXPECT_EQ(OverrideError("nope=1"), "nope: unknown key (in override 'nope=1')");
}

TEST(ConfigTest, AdversarialYamlIsAnErrorNotACrash) {
  EXPECT_EQ(YamlError("- 1\n- 2\n"), "config: expected a mapping at the top level, got a sequence");
  EXPECT_EQ(MessageOf([] { ConfigFromYaml("just text", "f.yaml"); }),
            "f.yaml: expected a mapping at the top level, got 'just text'");
  EXPECT_EQ(MessageOf([] {
              ConfigFromYaml("env: {grid: [1, 2}\n", "bad.yaml");
            }).rfind("bad.yaml: YAML syntax error at line 1", 0),
            0u);
  EXPECT_EQ(YamlError("a: 1\n---\nb: 2\n"), "config: expected one YAML document, got 2");
  // yaml-cpp 0.7 alone never returns on these (a ',' at the top level).
  EXPECT_EQ(YamlError(",").rfind("config: YAML syntax error at line 1, column 1: malformed", 0),
            0u);
  EXPECT_FALSE(YamlError("--- ,a").empty());
  EXPECT_EQ(
      OverrideError("env.users.count=,")
          .rfind("override 'env.users.count=,': cannot parse the value as YAML: malformed", 0),
      0u);
  Config comma;
  comma.extra_sections["agent"] = ",";
  EXPECT_EQ(MessageOf([&] { comma.Validate(); }).rfind("agent: not valid YAML text", 0), 0u);
  EXPECT_EQ(YamlError("? [a, b]\n: 1\n").rfind("config: keys must be non-empty strings", 0), 0u);
  // Deep nesting: block, flow, inside a known section, inside an extra one.
  std::string block, flow_open, flow_close;
  for (int i = 0; i < 1000; ++i) block += std::string(2 * i, ' ') + "a:\n";
  for (int i = 0; i < 1000; ++i) flow_open += "[", flow_close += "]";
  EXPECT_FALSE(YamlError(block).empty());
  EXPECT_FALSE(YamlError(flow_open + flow_close).empty());
  EXPECT_FALSE(YamlError(std::string(200000, '[')).empty());
  EXPECT_FALSE(YamlError("env: " + flow_open + flow_close).empty());
  EXPECT_EQ(YamlError("agent: " + flow_open + flow_close)
                .rfind("config: YAML nesting too deep at line 1", 0),
            0u);
  std::string deep_agent = "agent: ";
  for (int i = 0; i < 100; ++i) deep_agent += "{a: ";
  deep_agent += "1" + std::string(100, '}');
  EXPECT_EQ(YamlError(deep_agent), "agent: nesting deeper than 64 levels");
  // An anchor on an unknown key is still an unknown key.
  EXPECT_EQ(YamlError("defaults: &d {count: 3}\n").rfind("defaults: unknown key", 0), 0u);
}

TEST(ConfigTest, AnchorsAliasesAndMergeKeys) {
  Config c = ConfigFromYaml(
      "env:\n  users: &u {count: 3, height_m: 2.0}\n  uavs: {count: 2}\n"
      "  movement: {max_horizontal_m: &h 700, max_vertical_m: *h}\n");
  EXPECT_EQ(c.env.users.count, 3);
  EXPECT_EQ(c.env.movement.max_vertical_m, 700.0);
  c = ConfigFromYaml(
      "agent:\n  td3: &b {actor_lr: 1.0e-3, gamma: 0.9}\n  etd3: *b\n"
      "env:\n  users:\n    <<: {count: 4, height_m: 3}\n    height_m: 5\n");
  EXPECT_EQ(c.env.users.count, 4);
  EXPECT_EQ(c.env.users.height_m, 5.0);  // explicit keys win over merged ones
  EXPECT_EQ(ConfigFromYaml(ConfigToYaml(c)), c);
  EXPECT_EQ(YamlError("env: {bs: &x {count: 3}}\n").rfind("env.bs.count: unknown key", 0), 0u);
  // A self-referencing anchor (yaml-cpp builds a cycle) and an alias bomb.
  EXPECT_EQ(YamlError("agent: &a [*a]\n"), "agent: nesting deeper than 64 levels");
  EXPECT_FALSE(YamlError("env: &e {users: *e}\n").empty());
  EXPECT_FALSE(YamlError("env: &e {<<: *e}\n").empty());
  std::string bomb = "agent:\n  l0: &l0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i < 9; ++i) {
    const std::string prev = "*l" + std::to_string(i - 1);
    bomb += "  l" + std::to_string(i) + ": &l" + std::to_string(i) + " [" + prev;
    for (int k = 1; k < 10; ++k) bomb += ", " + prev;
    bomb += "]\n";
  }
  EXPECT_EQ(YamlError(bomb), "agent: more than 100000 YAML nodes (aliases resolved)");
}

TEST(ConfigTest, RandomBytesNeverCrash) {
  std::mt19937 rng(7);
  const std::string alphabet = "{}[]:,-?&*!|>'\"%@` #\n\t.abcdefgh0123456789";
  for (int trial = 0; trial < 3000; ++trial) {
    std::string text(rng() % 200, '\0');
    for (char& ch : text) {
      ch = trial % 2 ? static_cast<char>(rng() % 256) : alphabet[rng() % alphabet.size()];
    }
    try {
      const Config c = ConfigFromYaml(text);
      EXPECT_EQ(ConfigFromYaml(ConfigToYaml(c)), c);
    } catch (const std::invalid_argument& e) {
      EXPECT_GT(std::string(e.what()).size(), 0u);
    }
  }
  // Bytes that are not UTF-8 do not reach strings or messages.
  const std::string junk =
      "env: {terrain: {dem_path: \"a\"}}\nenv.terrain.forest_path: b\xff\xfe\n";
  EXPECT_EQ(
      YamlError(junk).rfind("env.terrain.forest_path: expected valid UTF-8, got 'b\\xff\\xfe'", 0),
      0u);
}

}  // namespace
}  // namespace uavrelay
