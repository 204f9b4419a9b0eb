// The run folder's writers (io/run_folder.hpp): run.json through
// nlohmann-json, episodes.csv by hand (one number format per column).
#include "uavrelay/io/run_folder.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

#include "uavrelay/error.hpp"

namespace uavrelay {

namespace {

using Json = nlohmann::ordered_json;  // keys in the order written

// A JSON number as JSON writes it (RFC 8259, section 6).
bool IsJsonNumber(const std::string& s) {
  static const std::regex number(R"(-?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?)");
  return std::regex_match(s, number);
}

Json ScalarJson(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return nullptr;
  const std::string& s = node.Scalar();
  // "?" is a plain scalar; quoted ones ("!") stay strings.
  const bool plain = node.Tag() == "?" || node.Tag() == "tag:yaml.org,2002:int" ||
                     node.Tag() == "tag:yaml.org,2002:float";
  if (plain) {
    if (s == "true") return true;
    if (s == "false") return false;
    if (IsJsonNumber(s)) return Json::parse(s);
  }
  return s;
}

Json YamlJson(const YAML::Node& node) {
  if (node.IsMap()) {
    Json out = Json::object();
    for (const auto& kv : node) out[kv.first.Scalar()] = YamlJson(kv.second);
    return out;
  }
  if (node.IsSequence()) {
    Json out = Json::array();
    for (const auto& item : node) out.push_back(YamlJson(item));
    return out;
  }
  return ScalarJson(node);
}

Json YamlTextJson(const std::string& yaml, const char* what) {
  try {
    return YamlJson(YAML::Load(yaml));
  } catch (const YAML::Exception& e) {
    throw Error(std::string(kRunFile) + ": " + what + ": not valid YAML: " + e.msg);
  }
}

}  // namespace

const std::vector<std::string>& EpisodeCsvColumns() {
  static const std::vector<std::string> columns = {"episode",
                                                   "steps",
                                                   "return",
                                                   "mean_reward",
                                                   "r1",
                                                   "r2",
                                                   "r3",
                                                   "penalty",
                                                   "min_user_power_dbm",
                                                   "mean_user_power_dbm",
                                                   "coverage",
                                                   "critic_loss",
                                                   "actor_loss",
                                                   "updates",
                                                   "total_steps",
                                                   "sigma",
                                                   "wall_time_s",
                                                   "eval_return",
                                                   "eval_min_user_power_dbm"};
  return columns;
}

bool IsEpisodeCountColumn(const std::string& column) {
  return column == "episode" || column == "steps" || column == "updates" || column == "total_steps";
}

std::string EpisodesCsv(const std::vector<std::vector<double>>& rows) {
  std::string out;
  const auto& columns = EpisodeCsvColumns();
  for (std::size_t i = 0; i < columns.size(); ++i) out += (i ? "," : "") + columns[i];
  out += "\n";
  char buf[64];
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const std::vector<double>& v = rows[r];
    if (v.size() != columns.size()) {
      throw std::invalid_argument("rows[" + std::to_string(r) + "]: expected " +
                                  std::to_string(columns.size()) + " values, got " +
                                  std::to_string(v.size()));
    }
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (i) out += ",";
      if (!std::isfinite(v[i])) continue;  // NaN: empty field
      if (IsEpisodeCountColumn(columns[i])) {
        std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(v[i]));
      } else {
        std::snprintf(buf, sizeof buf, "%.17g", v[i]);
      }
      out += buf;
    }
    out += "\n";
  }
  return out;
}

std::string RunJson(const RunDescription& run) {
  Json j = Json::object();
  j["library"] = "uavrelay";
  j["library_version"] = run.library_version;
  j["blas_core"] = run.blas_core;
  j["algorithm"] = run.algorithm;
  j["seed"] = run.seed;
  j["episodes"] = run.episodes;
  j["observation"] = run.observation;
  j["agent"] = YamlTextJson(run.agent_yaml, "agent options");
  j["train"] = YamlTextJson(run.train_yaml, "train options");
  j["config"] = YamlTextJson(run.config_yaml, "configuration");
  j["config_yaml"] = run.config_yaml;
  if (!run.init_from.empty()) j["init_from"] = run.init_from;
  // Bytes that are not UTF-8 (a path) become U+FFFD rather than an exception.
  return j.dump(2, ' ', /*ensure_ascii=*/false, Json::error_handler_t::replace) + "\n";
}

}  // namespace uavrelay
