// AgentOptions: Table 3 defaults, validation and the YAML `agent:` section
// (agent_options.hpp). No LibTorch.
//
// The section is read by the configuration's value reader (yaml_field.hpp):
// the same rules and messages as env.*, behind the same guard against
// malformed input (config_yaml_guard.cpp).
#include "uavrelay/config/agent_options.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "config/config_fields.hpp"
#include "config/field_value.hpp"
#include "config/yaml_field.hpp"
#include "uavrelay/error.hpp"

namespace uavrelay {

namespace {

using config_internal::EmitValue;
using config_internal::Printable;
using config_internal::Value;

[[noreturn]] void Fail(const std::string& path, const std::string& what) {
  throw std::invalid_argument(Printable(path, 200) + ": " + what);
}
std::string Quote(const std::string& s) { return "'" + Printable(s, 60) + "'"; }

// Every YAML field, in the order of agent_options.hpp.
template <typename F, typename... O>
void ForEachAgentField(F&& f, O&... o) {
  f("observation", o.observation...);
  f("actor_lr", o.actor_lr...);
  f("critic_lr", o.critic_lr...);
  f("gamma", o.gamma...);
  f("batch_size", o.batch_size...);
  f("tau", o.tau...);
  f("policy_noise", o.policy_noise...);
  f("noise_clip", o.noise_clip...);
  f("policy_delay", o.policy_delay...);
  f("exploration_noise", o.exploration_noise...);
  f("noise_decay", o.noise_decay...);
  f("noise_min", o.noise_min...);
  f("preactivation_penalty", o.preactivation_penalty...);
  f("reward_shaping", o.reward_shaping...);
  f("huber", o.huber...);
  f("huber_delta", o.huber_delta...);
  f("per", o.per...);
  f("per_alpha", o.per_alpha...);
  f("per_beta0", o.per_beta0...);
  f("per_beta_steps", o.per_beta_steps...);
  f("per_eps", o.per_eps...);
  f("conv_channels", o.conv_channels...);
  f("conv_kernels", o.conv_kernels...);
  f("conv_strides", o.conv_strides...);
  f("dense", o.dense...);
  f("leaky_slope", o.leaky_slope...);
  f("warmup_steps", o.warmup_steps...);
  f("warmup_hold_steps", o.warmup_hold_steps...);
  f("warmup_start", o.warmup_start...);
  f("replay_capacity", o.replay_capacity...);
  f("updates_per_step", o.updates_per_step...);
  f("seed", o.seed...);
  f("threads", o.threads...);
}

// ---- validation ------------------------------------------------------------

void RequireFinitePositive(const char* field, double v) {
  if (!std::isfinite(v) || !(v > 0.0)) {
    Fail(std::string("agent.") + field, "must be > 0, got " + FormatValue(v));
  }
}
void RequireRange(const char* field, double v, double lo, double hi, const char* text) {
  if (!(v >= lo && v <= hi)) {
    Fail(std::string("agent.") + field,
         std::string("must be in ") + text + ", got " + FormatValue(v));
  }
}
void RequireNonNegative(const char* field, double v) {
  if (!std::isfinite(v) || !(v >= 0.0)) {
    Fail(std::string("agent.") + field, "must be >= 0, got " + FormatValue(v));
  }
}
void RequireAtLeast(const char* field, std::int64_t v, std::int64_t lo) {
  if (v < lo) {
    Fail(std::string("agent.") + field,
         "must be >= " + std::to_string(lo) + ", got " + std::to_string(v));
  }
}
void RequireLayerList(const char* field, const std::vector<int>& v) {
  if (v.empty()) Fail(std::string("agent.") + field, "must name at least one layer, got []");
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (v[i] < 1) {
      Fail(std::string("agent.") + field + "[" + std::to_string(i) + "]",
           "must be >= 1, got " + std::to_string(v[i]));
    }
  }
}
void RequireOneOf(const char* field, const std::string& v, const std::vector<std::string>& names) {
  if (std::find(names.begin(), names.end(), v) != names.end()) return;
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  Fail(std::string("agent.") + field, "must be one of " + list + ", got " + Quote(v));
}

bool IsAlgorithm(const std::string& name) {
  const auto& a = AgentAlgorithms();
  return std::find(a.begin(), a.end(), name) != a.end();
}
bool IsFieldName(const std::string& name) {
  const auto& k = AgentOptionKeys();
  return std::find(k.begin(), k.end(), name) != k.end();
}

// Every key path of the section, for "did you mean".
const std::vector<std::string>& KnownPaths() {
  static const std::vector<std::string> paths = [] {
    std::vector<std::string> p;
    for (const auto& k : AgentOptionKeys()) p.push_back("agent." + k);
    for (const auto& a : AgentAlgorithms()) {
      p.push_back("agent." + a);
      for (const auto& k : AgentOptionKeys()) p.push_back("agent." + a + "." + k);
    }
    return p;
  }();
  return paths;
}

// The dot-separated components of `key`, appended to `components`.
void AppendComponents(const std::string& key, const Value& v,
                      std::vector<std::string>* components) {
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = key.find('.', start);
    const std::string part = key.substr(start, dot == std::string::npos ? dot : dot - start);
    if (part.empty()) v.Fail("empty key component");
    components->push_back(part);
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
}

// A leaf: the algorithm ("" for every algorithm), the field and the value.
struct Leaf {
  std::string algorithm;
  std::string field;
  Value value;
};

// The leaves of the value v found at agent.<components...>.
void Collect(const Value& v, const std::vector<std::string>& components,
             std::vector<Leaf>* leaves) {
  const std::size_t n = components.size();
  if (n == 1 && IsFieldName(components[0])) {
    leaves->push_back(Leaf{"", components[0], v});
  } else if (n == 2 && IsAlgorithm(components[0]) && IsFieldName(components[1])) {
    leaves->push_back(Leaf{components[0], components[1], v});
  } else if (n == 0 || (n == 1 && IsAlgorithm(components[0]))) {
    if (v.node.IsNull()) return;
    if (!v.node.IsMap()) v.Fail("expected a mapping, got " + v.Describe());
    for (const auto& entry : config_internal::Entries(v)) {
      std::vector<std::string> child = components;
      AppendComponents(entry.name, entry.value, &child);
      Collect(entry.value, child, leaves);
    }
  } else {
    v.Fail("unknown key" + config_internal::Suggestion(v.path, KnownPaths()));
  }
}

void ReadLeaf(const Leaf& leaf, AgentOptions* target) {
  ForEachAgentField(
      [&](const char* name, auto& field) {
        if (leaf.field == name) config_internal::Read(leaf.value, field);
      },
      *target);
}

}  // namespace

void AgentOptions::Validate() const {
  RequireOneOf("algorithm", algorithm, AgentAlgorithms());
  RequireOneOf("observation", observation, ObservationModes());
  RequireFinitePositive("actor_lr", actor_lr);
  RequireFinitePositive("critic_lr", critic_lr);
  RequireRange("gamma", gamma, 0.0, 1.0, "[0, 1]");
  RequireAtLeast("batch_size", batch_size, 1);
  if (!(tau > 0.0 && tau <= 1.0)) {
    Fail("agent.tau", "must be in (0, 1], got " + FormatValue(tau));
  }
  RequireNonNegative("policy_noise", policy_noise);
  RequireNonNegative("noise_clip", noise_clip);
  RequireAtLeast("policy_delay", policy_delay, 1);
  RequireNonNegative("exploration_noise", exploration_noise);
  if (!(noise_decay > 0.0 && noise_decay <= 1.0)) {
    Fail("agent.noise_decay", "must be in (0, 1], got " + FormatValue(noise_decay));
  }
  RequireNonNegative("noise_min", noise_min);
  RequireNonNegative("preactivation_penalty", preactivation_penalty);
  RequireOneOf("reward_shaping", reward_shaping, {"none", "potential"});
  if (reward_shaping == "potential" && !(gamma < 1.0)) {
    Fail("agent.reward_shaping",
         "potential needs agent.gamma < 1, got gamma " + FormatValue(gamma));
  }
  RequireFinitePositive("huber_delta", huber_delta);
  RequireNonNegative("per_alpha", per_alpha);
  RequireRange("per_beta0", per_beta0, 0.0, 1.0, "[0, 1]");
  RequireAtLeast("per_beta_steps", per_beta_steps, 1);
  RequireFinitePositive("per_eps", per_eps);
  // [] for all three: no convolutions, the map is not an input.
  if (!(conv_channels.empty() && conv_kernels.empty() && conv_strides.empty())) {
    RequireLayerList("conv_channels", conv_channels);
    RequireLayerList("conv_kernels", conv_kernels);
    RequireLayerList("conv_strides", conv_strides);
  }
  if (conv_kernels.size() != conv_channels.size() || conv_strides.size() != conv_channels.size()) {
    Fail("agent.conv_kernels",
         "conv_channels, conv_kernels and conv_strides must have the "
         "same length, got " +
             std::to_string(conv_channels.size()) + ", " + std::to_string(conv_kernels.size()) +
             ", " + std::to_string(conv_strides.size()));
  }
  RequireLayerList("dense", dense);
  RequireNonNegative("leaky_slope", leaky_slope);
  RequireAtLeast("warmup_steps", warmup_steps, 0);
  RequireAtLeast("warmup_hold_steps", warmup_hold_steps, 1);
  RequireOneOf("warmup_start", warmup_start, {"env", "random", "mixed"});
  RequireAtLeast("replay_capacity", replay_capacity, 1);
  if (replay_capacity < batch_size) {
    Fail("agent.replay_capacity", "must be >= batch_size (" + std::to_string(batch_size) +
                                      "), got " + std::to_string(replay_capacity));
  }
  RequireFinitePositive("updates_per_step", updates_per_step);
  RequireAtLeast("threads", threads, 0);
}

bool operator==(const AgentOptions& a, const AgentOptions& b) {
  bool equal = a.algorithm == b.algorithm;
  ForEachAgentField([&](const char*, const auto& x, const auto& y) { equal = equal && x == y; }, a,
                    b);
  return equal;
}

const std::vector<std::string>& AgentAlgorithms() {
  static const std::vector<std::string> names = {"td3", "td3_pca", "etd3"};
  return names;
}

const std::vector<std::string>& AgentOptionKeys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k;
    AgentOptions o;
    ForEachAgentField([&](const char* name, auto&) { k.push_back(name); }, o);
    return k;
  }();
  return keys;
}

AgentOptions DefaultsFor(const std::string& algorithm) {
  AgentOptions o;
  o.algorithm = algorithm;
  // One learning setting for the three (AgentOptions' defaults,
  // docs/learning.md); Table 3's rates are in configs/paper.yaml.
  if (algorithm == "td3") {
    o.observation = "raw";
  } else if (algorithm == "td3_pca") {
    o.observation = "pca";
  } else if (algorithm == "etd3") {
    o.observation = "pca_stack";
    o.per = true;
    o.huber = true;
    o.noise_decay = 0.99;
  } else {
    throw std::invalid_argument("algorithm: must be one of td3, td3_pca, etd3, got " +
                                Quote(algorithm));
  }
  return o;
}

AgentOptions AgentOptionsFromYaml(const std::string& yaml_text_of_agent_section,
                                  const std::string& algorithm) {
  AgentOptions options = DefaultsFor(algorithm);
  YAML::Node root;
  try {
    root = config_internal::LoadYamlValue(yaml_text_of_agent_section);
  } catch (const YAML::Exception& e) {
    Fail("agent", "not valid YAML text: " + Printable(e.msg, 200));
  }
  const config_internal::Origin origin;
  const Value section{"agent", root, &origin, root.Mark()};
  if (root.IsDefined() && !root.IsNull()) {
    config_internal::CheckSectionSize(root, "agent");
    std::vector<Leaf> leaves;
    Collect(section, {}, &leaves);
    // Every value is read (type-checked), the requested algorithm's last.
    for (const auto& leaf : leaves) {
      if (leaf.algorithm.empty()) ReadLeaf(leaf, &options);
    }
    AgentOptions scratch;
    for (const auto& leaf : leaves) {
      if (!leaf.algorithm.empty())
        ReadLeaf(leaf, leaf.algorithm == algorithm ? &options : &scratch);
    }
  }
  options.Validate();
  return options;
}

std::string AgentOptionsToYaml(const AgentOptions& options) {
  std::string out;
  ForEachAgentField([&](const char* name,
                        const auto& v) { out += std::string(name) + ": " + EmitValue(v) + "\n"; },
                    options);
  return out;
}

ConfigValue AgentOptionsToValue(const AgentOptions& options) {
  ConfigValue out = ConfigValue::Map();
  out["algorithm"] = options.algorithm;
  ForEachAgentField(
      [&](const char* name, const auto& v) { out[name] = config_internal::FieldValue(v); },
      options);
  return out;
}

}  // namespace uavrelay

namespace uavrelay::config_internal {

void CheckAgentValue(const Value& v) {
  std::vector<std::string> components;
  if (v.path.size() > 6) uavrelay::AppendComponents(v.path.substr(6), v, &components);  // "agent."
  std::vector<uavrelay::Leaf> leaves;
  uavrelay::Collect(v, components, &leaves);
  AgentOptions scratch;
  for (const auto& leaf : leaves) uavrelay::ReadLeaf(leaf, &scratch);
}

}  // namespace uavrelay::config_internal
