// The run folder's writers (io/run_folder.hpp): episodes.csv's header,
// number formats and empty NaN fields; run.json's keys in order, the YAML
// scalars as JSON numbers, booleans, nulls and strings, doubles that read
// back exactly, and text that is not UTF-8. The JSON is read back with
// nlohmann-json, as Python's json module reads it.
#include "uavrelay/io/run_folder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "test_messages.hpp"
#include "uavrelay/error.hpp"

namespace uavrelay {
namespace {

using uavrelay::test::MessageOf;
using Json = nlohmann::ordered_json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<double> Row(double first, double fill) {
  std::vector<double> row(EpisodeCsvColumns().size(), fill);
  row[0] = first;
  return row;
}

TEST(RunFolderTest, FileNamesAndColumns) {
  EXPECT_STREQ(kCheckpointFile, "checkpoint.bin");
  EXPECT_STREQ(kEpisodesFile, "episodes.csv");
  EXPECT_STREQ(kRunFile, "run.json");
  const auto& c = EpisodeCsvColumns();
  ASSERT_EQ(c.size(), 19u);
  EXPECT_EQ(c.front(), "episode");
  EXPECT_EQ(c.back(), "eval_min_user_power_dbm");
  int counts = 0;
  for (const auto& name : c) counts += IsEpisodeCountColumn(name);
  EXPECT_EQ(counts, 4);  // episode, steps, updates, total_steps
  EXPECT_FALSE(IsEpisodeCountColumn("return"));
}

TEST(RunFolderTest, EpisodesCsvWritesCountsAsIntegersAndNanAsEmpty) {
  std::vector<double> row = Row(3, 0.1);
  row[1] = 50;      // steps
  row[2] = -1e-20;  // return
  row.back() = kNaN;
  const std::string csv = EpisodesCsv({row});
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_EQ(header.rfind("episode,steps,return,mean_reward,r1,r2,r3,penalty,", 0), 0u) << header;
  const std::string line = csv.substr(header.size() + 1);
  EXPECT_EQ(line.rfind("3,50,-9.9999999999999995e-21,0.10000000000000001,", 0), 0u) << line;
  EXPECT_EQ(line.substr(line.size() - 4), "01,\n") << line;  // eval_return, then the NaN field
  EXPECT_NE(line.find(",0.10000000000000001,0,0,0.10000000000000001,"), std::string::npos)
      << line;  // updates and total_steps: counts, as integers
  EXPECT_EQ(std::stod(line.substr(5, line.find(',', 5) - 5)), -1e-20);  // 17 digits: exact
  EXPECT_EQ(EpisodesCsv({}), header + "\n");
  EXPECT_EQ(MessageOf<std::invalid_argument>([] {
              EpisodesCsv({Row(1, 0), {1.0, 2.0}});
            }),
            "rows[1]: expected 19 values, got 2");
}

RunDescription SampleRun() {
  RunDescription d;
  d.library_version = "1.2.3";
  d.blas_core = "Haswell";
  d.algorithm = "etd3";
  d.seed = std::numeric_limits<std::uint64_t>::max();
  d.episodes = 500;
  d.observation = "pca_stack";
  d.agent_yaml = "actor_lr: 1.0e-05\ngamma: 0.95\nhuber: true\ndense: [512, 256]\nseed: 0\n";
  d.train_yaml = "episodes: 500\ntune_allocator: false\n";
  d.config_yaml =
      "seed: 0\nenv:\n  area_m: 28000.0\n  carrier_hz: 2.0e+09\n  k: 1.3333333333333333\n"
      "  dem_path: \"\"\n  center: null\n  x: .nan\n  y: -.inf\n  hex: 0x1f\n  word: \"12\"\n"
      "  plus: +1\n  tab: \"a\\tb\"\n";
  return d;
}

TEST(RunFolderTest, RunJsonKeysInOrderAndValuesTyped) {
  const std::string text = RunJson(SampleRun());
  ASSERT_EQ(text.back(), '\n');
  const Json j = Json::parse(text);
  std::vector<std::string> keys;
  for (const auto& kv : j.items()) keys.push_back(kv.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"library", "library_version", "blas_core", "algorithm",
                                            "seed", "episodes", "observation", "agent", "train",
                                            "config", "config_yaml"}));
  EXPECT_EQ(j["library"], "uavrelay");
  EXPECT_EQ(j["seed"].get<std::uint64_t>(), std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(j["agent"]["actor_lr"].get<double>(), 1e-05);
  EXPECT_TRUE(j["agent"]["huber"].is_boolean());
  EXPECT_EQ(j["agent"]["dense"], Json::parse("[512, 256]"));
  EXPECT_TRUE(j["agent"]["seed"].is_number_integer());
  EXPECT_EQ(j["train"]["tune_allocator"], false);
  const Json& env = j["config"]["env"];
  EXPECT_EQ(env["area_m"].get<double>(), 28000.0);
  EXPECT_EQ(env["carrier_hz"].get<double>(), 2e9);
  EXPECT_EQ(env["k"].get<double>(), 4.0 / 3.0);  // round-trip digits
  EXPECT_EQ(env["dem_path"], "");
  EXPECT_TRUE(env["center"].is_null());
  // Not JSON numbers as written: strings, so that every JSON reader takes them.
  for (const char* key : {"x", "y", "hex", "word", "plus"}) {
    EXPECT_TRUE(env[key].is_string()) << key;
  }
  EXPECT_EQ(env["y"], "-.inf");
  EXPECT_EQ(env["word"], "12");  // quoted in the YAML
  EXPECT_EQ(env["tab"], "a\tb");
  EXPECT_EQ(j["config_yaml"], SampleRun().config_yaml);  // exact, escapes and all
  // One key a line, two spaces a level.
  EXPECT_NE(text.find("\n  \"agent\": {\n    \"actor_lr\": 1e-05,\n"), std::string::npos) << text;
}

TEST(RunFolderTest, RunJsonReplacesBytesThatAreNotUtf8AndNamesBadYaml) {
  RunDescription d = SampleRun();
  d.config_yaml =
      "path: \"a\xff"
      "b\"\n";
  const Json j = Json::parse(RunJson(d));
  EXPECT_EQ(j["config"]["path"],
            "a\xEF\xBF\xBD"
            "b");  // U+FFFD
  d.agent_yaml = "a: [1, 2";
  EXPECT_EQ(
      MessageOf<Error>([&] { RunJson(d); }).rfind("run.json: agent options: not valid YAML: ", 0),
      0u);
}

}  // namespace
}  // namespace uavrelay
