// TrainOptions: defaults, validation and the YAML `train:` section
// (train_options.hpp). No LibTorch.
#include "uavrelay/config/train_options.hpp"

#include <string>

#include <yaml-cpp/yaml.h>

#include "config/config_fields.hpp"
#include "config/yaml_fields.hpp"

namespace uavrelay::rl {

namespace {

using yaml_fields::EditDistance;
using yaml_fields::EmitValue;
using yaml_fields::Fail;
using yaml_fields::Read;
using yaml_fields::Value;

template <typename F, typename... O>
void ForEachTrainField(F&& f, O&... o) {
  f("episodes", o.episodes...);
  f("eval_every", o.eval_every...);
  f("eval_episodes", o.eval_episodes...);
  f("checkpoint_every", o.checkpoint_every...);
}

void RequireAtLeast(const char* field, std::int64_t v, std::int64_t lo) {
  if (v < lo) {
    Fail(std::string("train.") + field,
         "must be >= " + std::to_string(lo) + ", got " + std::to_string(v));
  }
}

std::string Suggestion(const std::string& path) {
  std::string best;
  std::size_t best_d = 3;
  for (const auto& k : TrainOptionKeys()) {
    const std::size_t d = EditDistance(path, "train." + k);
    if (d < best_d) {
      best_d = d;
      best = "train." + k;
    }
  }
  return best.empty() ? "" : " (did you mean " + best + "?)";
}

void Apply(const YAML::Node& map, const std::string& prefix, TrainOptions* options) {
  for (const auto& kv : map) {
    if (!kv.first.IsScalar()) Fail(prefix, "keys must be strings");
    const std::string path = prefix + "." + kv.first.Scalar();
    bool known = false;
    ForEachTrainField(
        [&](const char* name, auto& field) {
          if (path == std::string("train.") + name) {
            Read(Value{path, kv.second}, field);
            known = true;
          }
        },
        *options);
    if (!known) Fail(path, "unknown key" + Suggestion(path));
  }
}

}  // namespace

void TrainOptions::Validate() const {
  RequireAtLeast("episodes", episodes, 1);
  RequireAtLeast("eval_every", eval_every, 0);
  RequireAtLeast("eval_episodes", eval_episodes, 1);
  RequireAtLeast("checkpoint_every", checkpoint_every, 0);
}

bool operator==(const TrainOptions& a, const TrainOptions& b) {
  bool equal = true;
  ForEachTrainField([&](const char*, const auto& x, const auto& y) { equal = equal && x == y; },
                    a, b);
  return equal;
}

const std::vector<std::string>& TrainOptionKeys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k;
    TrainOptions o;
    ForEachTrainField([&](const char* name, auto&) { k.push_back(name); }, o);
    return k;
  }();
  return keys;
}

TrainOptions TrainOptionsFromYaml(const std::string& yaml_text_of_train_section) {
  TrainOptions options;
  YAML::Node root;
  try {
    root = config_internal::LoadYamlValue(yaml_text_of_train_section);
  } catch (const YAML::Exception& e) {
    Fail("train", "not valid YAML text: " + config_internal::Printable(e.msg, 200));
  }
  if (root.IsDefined() && !root.IsNull()) {
    if (!root.IsMap()) Fail("train", "must be a mapping, got " + Value{"train", root}.Describe());
    config_internal::CheckSectionSize(root, "train");
    Apply(root, "train", &options);
  }
  options.Validate();
  return options;
}

std::string TrainOptionsToYaml(const TrainOptions& options) {
  std::string out;
  ForEachTrainField(
      [&](const char* name, const auto& v) { out += std::string(name) + ": " + EmitValue(v) + "\n"; },
      options);
  return out;
}

}  // namespace uavrelay::rl
