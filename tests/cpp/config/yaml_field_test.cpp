// One reader for every section of a configuration (config/yaml_field.hpp):
// the same wrong value gives the same message in env.*, agent.* and
// train.*, with line and column in a file and the override's text in an
// override.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "test_messages.hpp"
#include "uavrelay/config/agent_options.hpp"
#include "uavrelay/config/config.hpp"
#include "uavrelay/config/train_options.hpp"

namespace uavrelay {
namespace {

using test::MessageOf;

struct Row {
  std::string key;    // full key path
  std::string value;  // YAML text of the value
  std::string what;   // the message after "<key>: "
};

const std::vector<Row>& Rows() {
  static const std::vector<Row> rows = {
      // integers
      {"env.grid.cells", "1.5", "expected an integer, got '1.5'"},
      {"agent.batch_size", "1.5", "expected an integer, got '1.5'"},
      {"train.episodes", "1.5", "expected an integer, got '1.5'"},
      {"env.grid.cells", "'8'", "expected an integer, got the string '8'"},
      {"agent.etd3.batch_size", "'8'", "expected an integer, got the string '8'"},
      {"train.eval_every", "'8'", "expected an integer, got the string '8'"},
      {"env.users.count", "99999999999", "integer out of range, got 99999999999"},
      {"agent.policy_delay", "99999999999", "integer out of range, got 99999999999"},
      {"train.eval_episodes", "99999999999", "integer out of range, got 99999999999"},
      {"agent.seed", "-1", "expected an integer >= 0, got '-1'"},
      // numbers
      {"env.area_m", "wide", "expected a number, got 'wide'"},
      {"agent.actor_lr", "fast", "expected a number, got 'fast'"},
      {"env.area_m", "-.nan", "expected a number, got '-.nan'"},
      {"agent.td3.tau", "-.nan", "expected a number, got '-.nan'"},
      {"env.reward.c1", "[1]", "expected a number, got a sequence"},
      {"agent.gamma", "{a: 1}", "expected a number, got a mapping"},
      {"env.area_m", "1e999", "number out of range, got 1e999"},
      {"agent.critic_lr", "1e999", "number out of range, got 1e999"},
      // booleans
      {"env.pca.fit_while_acting", "1", "expected true or false, got '1'"},
      {"agent.huber", "1", "expected true or false, got '1'"},
      {"env.terrain.center_is_lonlat", "yes", "expected true or false, got 'yes'"},
      {"agent.per", "'true'", "expected true or false, got the string 'true'"},
      // strings
      {"env.observation.mode", "[a]", "expected a string, got a sequence"},
      {"agent.observation", "[a]", "expected a string, got a sequence"},
      {"env.terrain.source", "a\xff", "expected valid UTF-8, got 'a\\xff'"},
      {"agent.warmup_start", "a\xff", "expected valid UTF-8, got 'a\\xff'"},
      // sequences of integers
      {"env.terrain.forest_classes", "3", "expected a sequence of integers, got '3'"},
      {"agent.dense", "3", "expected a sequence of integers, got '3'"},
      // mappings
      {"env.grid", "3", "expected a mapping, got '3'"},
      {"agent.etd3", "3", "expected a mapping, got '3'"},
      {"train", "3", "expected a mapping, got '3'"},
      // unknown keys
      {"env.grid.cels", "8", "unknown key (did you mean env.grid.cells?)"},
      {"agent.etd3.actr_lr", "1", "unknown key (did you mean agent.etd3.actor_lr?)"},
      {"train.eval_evry", "1", "unknown key (did you mean train.eval_every?)"},
      {"agnt", "{}", "unknown key (did you mean agent?)"},
      {"experiment", "{}", "unknown key"},
  };
  return rows;
}

TEST(YamlFieldTest, OneMessagePerProblemInEverySection) {
  for (const Row& row : Rows()) {
    if (row.what.empty()) continue;
    // A file, the key dotted at the top level (line 2, after a comment).
    const std::string file = "# settings\n" + row.key + ": " + row.value + "\n";
    const std::string& what = row.what;  // a byte 0xff is written \xff
    EXPECT_EQ(MessageOf([&] { ConfigFromYaml(file, "s.yaml"); }),
              row.key + ": " + what + " (s.yaml, line 2, column 1)")
        << file;
    // The same value as an override.
    const std::string override = row.key + "=" + row.value;
    std::string shown = override;
    if (shown.back() == '\xff') shown.replace(shown.size() - 1, 1, "\\xff");
    EXPECT_EQ(MessageOf([&] { DefaultConfig({override}); }),
              row.key + ": " + what + " (in override '" + shown + "')")
        << override;
  }
}

TEST(YamlFieldTest, NestedKeysNameTheirOwnLineAndColumn) {
  const std::string file =
      "env:\n"
      "  grid: {cells: 8}\n"
      "agent:\n"
      "  etd3:\n"
      "    dense: [64, x]\n";
  EXPECT_EQ(MessageOf([&] { ConfigFromYaml(file, "n.yaml"); }),
            "agent.etd3.dense[1]: expected an integer, got 'x' (n.yaml, line 5, column 17)");
  EXPECT_EQ(MessageOf([&] { ConfigFromYaml("train:\n  episodes: 3\n  episodes: 4\n", "n.yaml"); }),
            "train.episodes: duplicate key (n.yaml, line 3, column 3)");
  EXPECT_EQ(MessageOf([&] { ConfigFromYaml("env:\n  grid: {cells: 8, cells: 9}\n", "n.yaml"); }),
            "env.grid.cells: duplicate key (n.yaml, line 2, column 20)");
  EXPECT_EQ(MessageOf([&] { ConfigFromYaml("agent:\n  [1]: 2\n", "n.yaml"); }),
            "agent: keys must be non-empty strings, got a sequence (n.yaml, line 2, column 3)");
  EXPECT_EQ(MessageOf([&] { ConfigFromYaml("agent:\n  etd3..tau: 0.1\n", "n.yaml"); }),
            "agent.etd3..tau: empty key component (n.yaml, line 2, column 3)");
}

// Values are read by the same rules: a value accepted in one section is
// accepted in another of the same type.
TEST(YamlFieldTest, TheSameSpellingsAreAcceptedEverywhere) {
  const Config c =
      DefaultConfig({"env.area_m=+1.5e4", "agent.actor_lr=+1.5e-4", "env.pca.fit_while_acting=True",
                     "agent.per=TRUE", "env.grid.cells=+16", "train.episodes=+16", "agent.seed=+7",
                     "agent.gamma=.5"});
  EXPECT_EQ(c.env.area_m, 1.5e4);
  EXPECT_EQ(c.env.cells, 16);
  EXPECT_TRUE(c.env.pca.fit_while_acting);
  const AgentOptions agent = AgentOptionsFromYaml(c.extra_sections.at("agent"), "td3");
  EXPECT_EQ(agent.actor_lr, 1.5e-4);
  EXPECT_TRUE(agent.per);
  EXPECT_EQ(agent.seed, 7u);
  EXPECT_EQ(agent.gamma, 0.5);
  EXPECT_EQ(TrainOptionsFromYaml(c.extra_sections.at("train")).episodes, 16);
}

}  // namespace
}  // namespace uavrelay
