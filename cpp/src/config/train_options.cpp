// TrainOptions: defaults, validation and the YAML `train:` section
// (train_options.hpp). No LibTorch.
#include "uavrelay/config/train_options.hpp"

#include <yaml-cpp/yaml.h>

#include <stdexcept>
#include <string>

#include "config/config_fields.hpp"
#include "config/field_value.hpp"
#include "config/yaml_field.hpp"

namespace uavrelay {

namespace {

using config_internal::EmitValue;
using config_internal::Value;

[[noreturn]] void Fail(const std::string& path, const std::string& what) {
  throw std::invalid_argument(config_internal::Printable(path, 200) + ": " + what);
}

template <typename F, typename... O>
void ForEachTrainField(F&& f, O&... o) {
  f("episodes", o.episodes...);
  f("eval_every", o.eval_every...);
  f("eval_episodes", o.eval_episodes...);
  f("checkpoint_every", o.checkpoint_every...);
  f("tune_allocator", o.tune_allocator...);
  f("num_envs", o.num_envs...);
  f("env_threads", o.env_threads...);
}

void RequireAtLeast(const char* field, std::int64_t v, std::int64_t lo) {
  if (v < lo) {
    Fail(std::string("train.") + field,
         "must be >= " + std::to_string(lo) + ", got " + std::to_string(v));
  }
}

const std::vector<std::string>& KnownPaths() {
  static const std::vector<std::string> paths = [] {
    std::vector<std::string> p;
    for (const auto& k : TrainOptionKeys()) p.push_back("train." + k);
    return p;
  }();
  return paths;
}

// Reads the value v found at v.path ("train" or "train.<field>").
void Apply(const Value& v, TrainOptions* options) {
  if (v.path == "train") {
    if (v.node.IsNull()) return;
    if (!v.node.IsMap()) v.Fail("expected a mapping, got " + v.Describe());
    for (const auto& entry : config_internal::Entries(v)) Apply(entry.value, options);
    return;
  }
  bool known = false;
  ForEachTrainField(
      [&](const char* name, auto& field) {
        if (v.path == std::string("train.") + name) {
          config_internal::Read(v, field);
          known = true;
        }
      },
      *options);
  if (!known) v.Fail("unknown key" + config_internal::Suggestion(v.path, KnownPaths()));
}

}  // namespace

void TrainOptions::Validate() const {
  RequireAtLeast("episodes", episodes, 1);
  RequireAtLeast("eval_every", eval_every, 0);
  RequireAtLeast("eval_episodes", eval_episodes, 1);
  RequireAtLeast("checkpoint_every", checkpoint_every, 0);
  RequireAtLeast("num_envs", num_envs, 1);
  RequireAtLeast("env_threads", env_threads, 1);
}

bool operator==(const TrainOptions& a, const TrainOptions& b) {
  bool equal = true;
  ForEachTrainField([&](const char*, const auto& x, const auto& y) { equal = equal && x == y; }, a,
                    b);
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
    config_internal::CheckSectionSize(root, "train");
    const config_internal::Origin origin;
    Apply(Value{"train", root, &origin, root.Mark()}, &options);
  }
  options.Validate();
  return options;
}

std::string TrainOptionsToYaml(const TrainOptions& options) {
  std::string out;
  ForEachTrainField([&](const char* name,
                        const auto& v) { out += std::string(name) + ": " + EmitValue(v) + "\n"; },
                    options);
  return out;
}

ConfigValue TrainOptionsToValue(const TrainOptions& options) {
  ConfigValue out = ConfigValue::Map();
  ForEachTrainField(
      [&](const char* name, const auto& v) { out[name] = config_internal::FieldValue(v); },
      options);
  return out;
}

}  // namespace uavrelay

namespace uavrelay::config_internal {

void CheckTrainValue(const Value& v) {
  TrainOptions scratch;
  uavrelay::Apply(v, &scratch);
}

}  // namespace uavrelay::config_internal
