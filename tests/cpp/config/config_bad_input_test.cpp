// Bad configuration text, files and overrides raise std::invalid_argument or
// uavrelay::Error naming the problem (the file, the key and the value), and a
// good configuration still loads afterwards.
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
#include "terrain/gdal_test_rasters.hpp"
#include "test_messages.hpp"
#include "uavrelay/config/config.hpp"
#include "uavrelay/error.hpp"

namespace uavrelay {
namespace {

using test::Contains;
using test::MessageOf;
using test::WriteFile;
using testing_gdal::TempDir;

void ExpectGoodConfigLoads() {
  EXPECT_EQ(ConfigFromYaml("env:\n  grid:\n    cells: 8\n").env.cells, 8);
}

std::string Repeat(const std::string& s, int n) {
  std::string out;
  out.reserve(s.size() * n);
  for (int i = 0; i < n; ++i) out += s;
  return out;
}

std::string BillionLaughs() {
  std::string text = "a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol, lol]\n";
  for (int i = 1; i < 10; ++i) {
    text += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) text += (k ? ", *a" : "*a") + std::to_string(i - 1);
    text += "]\n";
  }
  return text + "env: {grid: {cells: *a9}}\n";
}

struct YamlCase {
  const char* name;
  std::string text;
  std::vector<std::string> words;
};

std::vector<YamlCase> BadYaml() {
  std::string junk;
  for (int i = 0; i < 1024; ++i) junk += static_cast<char>(i % 256);
  return {
      {"wrong_type", "env:\n  grid:\n    cells: abc\n", {"env.grid.cells", "abc"}},
      {"quoted_number", "env:\n  grid:\n    cells: '8'\n", {"env.grid.cells"}},
      {"mapping_for_number", "env:\n  area_m: {x: 1}\n", {"env.area_m", "mapping"}},
      {"unknown_key", "env:\n  grdi:\n    cells: 8\n", {"env.grdi", "unknown"}},
      {"huge_float", "env:\n  area_m: 1e400\n", {"env.area_m", "1e400"}},
      {"huge_int", "env:\n  grid:\n    cells: 1180591620717411303424\n", {"env.grid.cells"}},
      {"seed_overflow", "seed: 18446744073709551616\n", {"seed"}},
      {"nan", "env:\n  area_m: .nan\n", {"env.area_m"}},
      {"negative_cells", "env:\n  grid:\n    cells: -8\n", {"env.grid.cells"}},
      {"deep_lists",
       "env:\n  grid:\n    cells: " + Repeat("[", 10000) + Repeat("]", 10000) + "\n",
       {"deep"}},
      {"deep_maps",
       "env:\n  grid:\n    cells: " + Repeat("{a: ", 10000) + "1" + Repeat("}", 10000),
       {"deep"}},
      {"billion_laughs", BillionLaughs(), {"a0"}},
      {"self_merge", "env: &e\n  <<: *e\n", {"env"}},
      {"undefined_alias", "env: *nope\n", {"line 1"}},
      {"top_level_list", "- 1\n- 2\n", {"top level"}},
      {"two_documents", "seed: 1\n---\nseed: 2\n", {"document"}},
      {"duplicate_key", "seed: 1\nseed: 2\n", {"seed", "duplicate"}},
      {"stray_comma", ",\n", {"line 1"}},
      {"unclosed_flow", "env: {grid: {cells: 8\n", {"line"}},
      {"binary_junk", junk, {"config"}},
      {"invalid_utf8", "env:\n  observation:\n    mode: \xff\xfe\n", {"env.observation.mode"}},
  };
}

TEST(ConfigBadInputTest, MalformedYamlText) {
  for (const YamlCase& c : BadYaml()) {
    SCOPED_TRACE(c.name);
    const std::string message = MessageOf<std::invalid_argument>([&] { ConfigFromYaml(c.text); });
    for (const std::string& word : c.words) EXPECT_TRUE(Contains(message, word)) << message;
    EXPECT_LT(message.size(), 2000u);
    ExpectGoodConfigLoads();
  }
}

TEST(ConfigBadInputTest, MalformedYamlFilesNameTheFile) {
  TempDir dir;
  for (const YamlCase& c : BadYaml()) {
    SCOPED_TRACE(c.name);
    const std::string path = dir.File(std::string(c.name) + ".yaml");
    WriteFile(path, c.text);
    const std::string message = MessageOf<std::invalid_argument>([&] { LoadConfig(path); });
    // Parse errors name the file; range checks after parsing (Validate)
    // name the field.
    EXPECT_TRUE(Contains(message, c.name) || Contains(message, c.words[0])) << message;
    ExpectGoodConfigLoads();
  }
}

TEST(ConfigBadInputTest, ConfigPathsThatAreNotFiles) {
  TempDir dir;
  const std::string missing = dir.File("missing.yaml");
  EXPECT_TRUE(Contains(MessageOf<Error>([&] { LoadConfig(missing); }), "missing.yaml"));
  const std::string folder = dir.File("folder.yaml");
  std::filesystem::create_directories(folder);
  EXPECT_TRUE(Contains(MessageOf<Error>([&] { LoadConfig(folder); }), "folder.yaml"));
  const std::string empty = dir.File("empty.yaml");
  WriteFile(empty, "");
  EXPECT_EQ(LoadConfig(empty), Config());
}

TEST(ConfigBadInputTest, BadOverrides) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"env.grid.cells=abc", "env.grid.cells"},
      {"env.grid.cells=1180591620717411303424", "env.grid.cells"},
      {"env.area_m=1e400", "env.area_m"},
      {"env.area_m=.inf", "env.area_m"},
      {"env.nope=1", "env.nope"},
      {"env.grid.cells", "KEY=VALUE"},
      {"=5", "empty key"},
      {"env.grid.cells=" + Repeat("[", 10000), "env.grid.cells"},
  };
  for (const auto& [text, word] : cases) {
    SCOPED_TRACE(text.substr(0, 60));
    const std::string message = MessageOf<std::invalid_argument>([&] { DefaultConfig({text}); });
    EXPECT_TRUE(Contains(message, word)) << message;
  }
  ExpectGoodConfigLoads();
}

}  // namespace
}  // namespace uavrelay
