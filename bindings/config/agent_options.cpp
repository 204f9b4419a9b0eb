// uavrelay.agent_defaults, agent_options and agent_algorithms: the options
// of the TD3 / TD3-PCA / E-TD3 agents (agent_options.hpp) as plain dicts.
// Options are set through a configuration's `agent:` section
// ("agent.critic_lr", "agent.etd3.per"), never field by field here, so every
// rule (types, ranges, unknown keys) is the C++ one.
#include "uavrelay/config/agent_options.hpp"

#include <pybind11/stl.h>

#include <stdexcept>
#include <string>

#include "bindings.hpp"
#include "uavrelay/config/config.hpp"

namespace py = pybind11;

namespace uavrelay::bindings {

py::dict AgentOptionsDict(const rl::AgentOptions& o) {
  py::dict d;
  d["algorithm"] = o.algorithm;
  d["observation"] = o.observation;
  d["actor_lr"] = o.actor_lr;
  d["critic_lr"] = o.critic_lr;
  d["gamma"] = o.gamma;
  d["batch_size"] = o.batch_size;
  d["tau"] = o.tau;
  d["policy_noise"] = o.policy_noise;
  d["noise_clip"] = o.noise_clip;
  d["policy_delay"] = o.policy_delay;
  d["exploration_noise"] = o.exploration_noise;
  d["noise_decay"] = o.noise_decay;
  d["noise_min"] = o.noise_min;
  d["preactivation_penalty"] = o.preactivation_penalty;
  d["huber"] = o.huber;
  d["huber_delta"] = o.huber_delta;
  d["per"] = o.per;
  d["per_alpha"] = o.per_alpha;
  d["per_beta0"] = o.per_beta0;
  d["per_beta_steps"] = o.per_beta_steps;
  d["per_eps"] = o.per_eps;
  d["conv_channels"] = o.conv_channels;
  d["conv_kernels"] = o.conv_kernels;
  d["conv_strides"] = o.conv_strides;
  d["dense"] = o.dense;
  d["leaky_slope"] = o.leaky_slope;
  d["warmup_steps"] = o.warmup_steps;
  d["warmup_hold_steps"] = o.warmup_hold_steps;
  d["warmup_start"] = o.warmup_start;
  d["reward_shaping"] = o.reward_shaping;
  d["replay_capacity"] = o.replay_capacity;
  d["updates_per_step"] = o.updates_per_step;
  d["seed"] = o.seed;
  d["threads"] = o.threads;
  // A field added to AgentOptions must be added here too.
  for (const std::string& key : rl::AgentOptionKeys()) {
    if (!d.contains(key)) {
      throw std::logic_error("AgentOptionsDict: field '" + key + "' is not converted");
    }
  }
  return d;
}

void RegisterAgentOptions(py::module_& m) {
  m.def(
      "agent_algorithms", [] { return rl::AgentAlgorithms(); },
      "The algorithm names: ['td3', 'td3_pca', 'etd3'].");
  m.def(
      "agent_option_keys", [] { return rl::AgentOptionKeys(); },
      "The agent.<field> names of a configuration's agent section.");
  m.def(
      "agent_defaults",
      [](const std::string& algorithm) { return AgentOptionsDict(rl::DefaultsFor(algorithm)); },
      py::arg("algorithm") = "etd3",
      "The defaults of an algorithm (Table 3 and its switches) as a dict; ValueError for an "
      "unknown name.");
  m.def(
      "agent_options",
      [](const Config& config, const std::string& algorithm) {
        const auto it = config.extra_sections.find("agent");
        const std::string text = it == config.extra_sections.end() ? "" : it->second;
        return AgentOptionsDict(rl::AgentOptionsFromYaml(text, algorithm));
      },
      py::arg("config"), py::arg("algorithm") = "etd3",
      "The options an algorithm trains with under config's agent section (agent.<field>, "
      "then agent.<algorithm>.<field>), validated; ValueError naming the key.");
}

}  // namespace uavrelay::bindings
