// uavrelay.agent_defaults, agent_options and agent_algorithms: the options
// of the TD3 / TD3-PCA / E-TD3 agents (agent_options.hpp) as plain dicts,
// from the visitor over the options' field list (AgentOptionsToValue).
// Options are set through a configuration's `agent:` section
// ("agent.critic_lr", "agent.etd3.per"), never field by field here, so every
// rule (types, ranges, unknown keys) is the C++ one.
#include "uavrelay/config/agent_options.hpp"

#include <pybind11/stl.h>

#include <string>

#include "bindings.hpp"
#include "python_value.hpp"
#include "uavrelay/config/config.hpp"

namespace py = pybind11;

namespace uavrelay::bindings {
namespace {

py::dict AgentOptionsDict(const AgentOptions& o) {
  return py::dict(ToPython(AgentOptionsToValue(o)));
}

}  // namespace

void RegisterAgentOptions(py::module_& m) {
  m.def(
      "agent_algorithms", [] { return AgentAlgorithms(); },
      "The algorithm names: ['td3', 'td3_pca', 'etd3'].");
  m.def(
      "agent_option_keys", [] { return AgentOptionKeys(); },
      "The agent.<field> names of a configuration's agent section.");
  m.def(
      "agent_defaults",
      [](const std::string& algorithm) { return AgentOptionsDict(DefaultsFor(algorithm)); },
      py::arg("algorithm") = "etd3",
      "The defaults of an algorithm (Table 3 and its switches) as a dict; ValueError for an "
      "unknown name.");
  m.def(
      "agent_options",
      [](const Config& config, const std::string& algorithm) {
        const auto it = config.extra_sections.find("agent");
        const std::string text = it == config.extra_sections.end() ? "" : it->second;
        return AgentOptionsDict(AgentOptionsFromYaml(text, algorithm));
      },
      py::arg("config"), py::arg("algorithm") = "etd3",
      "The options an algorithm trains with under config's agent section (agent.<field>, "
      "then agent.<algorithm>.<field>), validated; ValueError naming the key.");
}

}  // namespace uavrelay::bindings
