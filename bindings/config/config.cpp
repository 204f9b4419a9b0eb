// uavrelay.Config and load_config / default_config / config_from_yaml /
// config_from_dict: the typed configuration (config.hpp) from Python.
//
// A configuration crosses as plain data: dicts, lists and scalars
// converted to and from ConfigValue (python_value.hpp), read by the
// C++ YAML reader's rules (ConfigFromValue) and written by the visitor over
// its field list (ConfigToValue); no YAML text on the way, so PyYAML is not
// needed. Overrides are a dict {"env.grid.cells": 64} or a list of
// "key=value" strings. Bad values raise ValueError with the C++ message,
// unreadable files uavrelay.Error.
#include "uavrelay/config/config.hpp"

#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "bindings.hpp"
#include "int_arg.hpp"
#include "python_value.hpp"

namespace py = pybind11;

namespace uavrelay::bindings {
namespace {

// Overrides from Python: None, a dict {"env.grid.cells": 64} (values
// converted to ConfigValue), a "key=value" string or a list of them.
ConfigOverrides ToOverrides(py::handle overrides) {
  if (overrides.is_none()) return {};
  if (py::isinstance<py::str>(overrides)) return {overrides.cast<std::string>()};
  if (py::isinstance<py::dict>(overrides)) {
    std::vector<ConfigOverride> out;
    for (auto item : py::reinterpret_borrow<py::dict>(overrides)) {
      if (!py::isinstance<py::str>(item.first)) {
        throw py::type_error("overrides: keys must be dotted key strings, got " +
                             std::string(py::repr(item.first)));
      }
      const std::string key = item.first.cast<std::string>();
      out.push_back(
          ConfigOverride{key, ToConfigValue(item.second, key.size() > 200 ? "overrides" : key)});
    }
    return out;
  }
  if (py::isinstance<py::list>(overrides) || py::isinstance<py::tuple>(overrides)) {
    std::vector<std::string> out;
    for (auto item : overrides) {
      if (!py::isinstance<py::str>(item)) {
        throw py::type_error("overrides: expected 'key=value' strings, got " +
                             std::string(py::repr(item)));
      }
      out.push_back(item.cast<std::string>());
    }
    return out;
  }
  throw py::type_error(
      "overrides: expected None, a dict {key: value} or a list of "
      "'key=value' strings, got " +
      std::string(py::str(py::type::of(overrides).attr("__name__"))));
}

std::string ToPath(py::handle path) {
  return py::str(py::module_::import("os").attr("fspath")(path));
}

Config FromDict(py::handle d, py::handle overrides) {
  if (!py::isinstance<py::dict>(d)) {
    throw py::type_error("config_from_dict: expected a dict, got " +
                         std::string(py::str(py::type::of(d).attr("__name__"))));
  }
  const ConfigValue value = ToConfigValue(d);
  return ConfigFromValue(value, ToOverrides(overrides));
}

Config FromAny(py::handle x, py::handle overrides) {
  if (x.is_none()) return DefaultConfig(ToOverrides(overrides));
  if (py::isinstance<Config>(x))
    return WithOverrides(x.cast<const Config&>(), ToOverrides(overrides));
  if (py::isinstance<py::dict>(x)) return FromDict(x, overrides);
  if (py::isinstance<py::str>(x) || py::isinstance(x, py::module_::import("os").attr("PathLike"))) {
    return LoadConfig(ToPath(x), ToOverrides(overrides));
  }
  throw py::type_error(
      "config: expected None, a uavrelay.Config, a dict or the path of a YAML "
      "file, got " +
      std::string(py::str(py::type::of(x).attr("__name__"))));
}

py::object Get(const Config& c, const std::string& key_path) {
  const ConfigValue all = ConfigToValue(c);
  const ConfigValue* v = all.FindPath(key_path);
  if (v == nullptr) throw py::key_error(key_path + ": no such key in the configuration");
  return ToPython(*v);
}

std::string Repr(const Config& c) {
  std::string s = "uavrelay.Config(seed=" + std::to_string(c.seed) +
                  ", env.grid.cells=" + std::to_string(c.env.cells) +
                  ", env.users.count=" + std::to_string(c.env.users.count) +
                  ", env.uavs.count=" + std::to_string(c.env.uavs.count) +
                  ", env.episode.steps=" + std::to_string(c.env.episode.steps) +
                  ", env.observation.mode='" + c.env.observation.mode + "'";
  if (!c.extra_sections.empty()) {
    s += ", sections=[";
    bool first = true;
    for (const auto& entry : c.extra_sections) {
      s += (first ? "" : ", ") + entry.first;
      first = false;
    }
    s += "]";
  }
  return s + ")";
}

}  // namespace

void RegisterConfig(py::module_& m) {
  py::class_<Config>(m, "Config", R"doc(
The typed configuration of an experiment (Table 2, Table 3 and the paper's
text); keys are dotted paths (docs/config.md). Config(overrides=None) is the
default configuration with overrides, a dict {"env.grid.cells": 64} or a list
of "key=value" strings. Sections agent and train are kept for their owners
(agent_options, train_options). Invalid values raise ValueError naming the
key path.)doc")
      .def(py::init([](py::handle overrides) { return DefaultConfig(ToOverrides(overrides)); }),
           py::arg("overrides") = py::none())
      .def("to_yaml", &ConfigToYaml,
           "Every key with its resolved value (null when unset), "
           "plus the extra sections, as YAML text.")
      .def(
          "to_dict", [](const Config& c) { return ToPython(ConfigToValue(c)); },
          "Every key with its resolved value as nested dicts, in the order of to_yaml(), "
          "the extra sections included (what yaml.safe_load(to_yaml()) gives).")
      .def("get", &Get, py::arg("key_path"),
           "The value at a dotted key path ('env.grid.cells'; a section gives a dict); "
           "KeyError for unknown paths.")
      .def_property(
          "seed", [](const Config& c) { return c.seed; },
          [](Config& c, const IntArg& seed) {
            Config next = c;
            next.seed = seed.As<std::int64_t>("seed");
            next.Validate();
            c = std::move(next);
          },
          "The run's seed (>= 0).")
      .def_property_readonly(
          "extra_sections",
          [](const Config& c) {
            py::dict out;
            const ConfigValue all = ConfigToValue(c);
            for (const auto& entry : c.extra_sections) {
              out[py::str(entry.first)] = ToPython(*all.Find(entry.first));
            }
            return out;
          },
          "{name: content as a dict} of the sections agent and train present.")
      .def(
          "with_overrides",
          [](const Config& c, py::handle overrides) {
            return WithOverrides(c, ToOverrides(overrides));
          },
          py::arg("overrides"),
          "A new Config with overrides (a dict {key: value} or a list of 'key=value').")
      .def("copy", [](const Config& c) { return c; })
      .def("__copy__", [](const Config& c) { return c; })
      .def(
          "__deepcopy__", [](const Config& c, py::handle) { return c; }, py::arg("memo"))
      .def("__eq__",
           [](const Config& a, py::handle b) -> py::object {
             if (!py::isinstance<Config>(b))
               return py::reinterpret_borrow<py::object>(Py_NotImplemented);
             return py::bool_(a == b.cast<const Config&>());
           })
      .def("__repr__", &Repr)
      .def(py::pickle([](const Config& c) { return ConfigToYaml(c); },
                      [](const std::string& text) { return ConfigFromYaml(text, "pickle"); }))
      .def_static("from_any", &FromAny, py::arg("config"), py::arg("overrides") = py::none(),
                  "A Config from None (defaults), a Config (copied), a dict, or the path of a "
                  "YAML file (str or os.PathLike), with optional overrides.");

  m.def(
      "load_config",
      [](py::handle path, py::handle overrides) {
        return LoadConfig(ToPath(path), ToOverrides(overrides));
      },
      py::arg("path"), py::arg("overrides") = py::none(),
      "Read a YAML configuration file; uavrelay.Error when it cannot be read, ValueError "
      "for invalid content.");
  m.def(
      "default_config", [](py::handle overrides) { return DefaultConfig(ToOverrides(overrides)); },
      py::arg("overrides") = py::none(), "The default configuration (Table 2), with overrides.");
  m.def(
      "config_from_yaml",
      [](const std::string& text, const std::string& source, py::handle overrides) {
        return ConfigFromYaml(text, source, ToOverrides(overrides));
      },
      py::arg("text"), py::arg("source") = "", py::arg("overrides") = py::none(),
      "Parse YAML text; source names it in messages.");
  m.def("config_from_dict", &FromDict, py::arg("d"), py::arg("overrides") = py::none(),
        "A Config from a nested dict (keys may also be dotted paths), read by the rules and "
        "messages of the YAML reader.");
  m.def(
      "observation_modes", [] { return ObservationModes(); },
      "What the agents observe: ['raw', 'pca', 'pca_stack'] (docs/config.md).");
  m.def(
      "config_keys", [] { return ConfigKeyPaths(); },
      "Every key path of the typed configuration, in the order of docs/config.md.");
}

}  // namespace uavrelay::bindings
