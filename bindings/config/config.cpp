// uavrelay.Config and load_config / default_config / config_from_yaml /
// config_from_dict: the typed configuration (config.hpp) from Python.
//
// Overrides are a dict {"env.grid.cells": 64} (each value written as a YAML
// flow scalar or sequence by a yaml.SafeDumper) or a list of "key=value"
// strings. Dicts are written as YAML by the same dumper, so every rule is
// the C++ one: bad values raise ValueError with its message, unreadable
// files uavrelay.Error.
#include "uavrelay/config/config.hpp"

#include <pybind11/eval.h>
#include <pybind11/stl.h>

#include <limits>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "int_arg.hpp"

namespace py = pybind11;

namespace uavrelay::bindings {
namespace {

py::module_ Yaml() { return py::module_::import("yaml"); }

// path: the dotted key path of v, for messages ("config" at the top).
py::object Plain(py::handle v, int depth = 0, const std::string& path = "config");

// yaml.SafeDumper quoting also the strings a YAML 1.2 reader (yaml-cpp)
// would take for a number, bool or null ("1e5", ".5", "y"), which PyYAML,
// a YAML 1.1 writer, leaves plain.
py::object Dumper() {
  static const py::object* dumper = [] {
    py::dict scope;
    scope["__builtins__"] = py::module_::import("builtins");
    py::exec(R"(
import re
import yaml

class Dumper(yaml.SafeDumper):
    pass

_OTHER = re.compile(
    r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
    r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN)|~|null|Null|NULL|y|Y|n|N"
    r"|true|True|TRUE|false|False|FALSE|yes|Yes|YES|no|No|NO|on|On|ON|off|Off|OFF)$")

def _str(dumper, s):
    return dumper.represent_scalar("tag:yaml.org,2002:str", s,
                                   style="'" if _OTHER.match(s) else None)

Dumper.add_representer(str, _str)
)",
             scope);
    return new py::object(scope["Dumper"]);
  }();
  return *dumper;
}

// yaml.dump with Dumper, on one line (flow) or in block style.
std::string Dump(py::handle data, bool flow, const std::string& path = "config") {
  return py::str(Yaml().attr("dump")(Plain(data, 0, path), py::arg("Dumper") = Dumper(),
                                     py::arg("default_flow_style") = flow,
                                     py::arg("sort_keys") = false, py::arg("allow_unicode") = true,
                                     py::arg("width") = std::numeric_limits<double>::infinity()));
}

// Plain Python data for yaml.dump: tuples become lists, numpy arrays
// and scalars their .tolist(), os.PathLike objects their path string.
py::object Plain(py::handle v, int depth, const std::string& path) {
  if (depth > 100) throw py::value_error(path + ": data nested deeper than 100 levels");
  if (py::isinstance<py::dict>(v)) {
    py::dict out;
    for (auto item : py::reinterpret_borrow<py::dict>(v)) {
      const std::string key = py::str(item.first);
      const std::string child = path == "config" ? key : path + "." + key;
      out[item.first] = Plain(item.second, depth + 1, child.size() > 200 ? path : child);
    }
    return std::move(out);
  }
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    py::list out;
    std::size_t i = 0;
    for (auto item : v) out.append(Plain(item, depth + 1, path + "[" + std::to_string(i++) + "]"));
    return std::move(out);
  }
  if (py::isinstance<py::str>(v) || py::isinstance<py::bool_>(v) || py::isinstance<py::int_>(v) ||
      py::isinstance<py::float_>(v) || v.is_none()) {
    return py::reinterpret_borrow<py::object>(v);
  }
  const py::type t = py::type::of(v);
  const std::string module = py::str(t.attr("__module__"));
  if (module == "numpy" && py::hasattr(v, "tolist")) {
    return Plain(v.attr("tolist")(), depth + 1, path);
  }
  if (py::isinstance(v, py::module_::import("os").attr("PathLike"))) {
    return py::module_::import("os").attr("fspath")(v);
  }
  throw py::type_error(path + ": cannot write a value of type " +
                       std::string(py::str(t.attr("__name__"))) + " as YAML");
}

// One value as YAML text on one line ("64", "[1, 2]", "null", "'5'").
std::string DumpValue(py::handle value, const std::string& path = "config") {
  std::string text = Dump(value, /*flow=*/true, path);
  // yaml.dump ends a scalar document with "\n...\n".
  for (const std::string end : {"\n...\n", "...\n", "\n"}) {
    if (text.size() >= end.size() && text.compare(text.size() - end.size(), end.size(), end) == 0) {
      text.erase(text.size() - end.size());
    }
  }
  return text;
}

std::vector<std::string> ToOverrides(py::handle overrides) {
  std::vector<std::string> out;
  if (overrides.is_none()) return out;
  if (py::isinstance<py::str>(overrides)) return {overrides.cast<std::string>()};
  if (py::isinstance<py::dict>(overrides)) {
    for (auto item : py::reinterpret_borrow<py::dict>(overrides)) {
      if (!py::isinstance<py::str>(item.first)) {
        throw py::type_error("overrides: keys must be dotted key strings, got " +
                             std::string(py::repr(item.first)));
      }
      const std::string key = item.first.cast<std::string>();
      out.push_back(key + "=" + DumpValue(item.second, key.size() > 200 ? "overrides" : key));
    }
    return out;
  }
  if (py::isinstance<py::list>(overrides) || py::isinstance<py::tuple>(overrides)) {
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
  const std::string text = Dump(d, /*flow=*/false);
  return ConfigFromYaml(text, "", ToOverrides(overrides));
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
  py::object node = Yaml().attr("safe_load")(ConfigToYaml(c));
  std::size_t begin = 0;
  while (true) {
    const std::size_t dot = key_path.find('.', begin);
    const std::string name = key_path.substr(begin, dot == std::string::npos ? dot : dot - begin);
    if (!py::isinstance<py::dict>(node) || !node.contains(py::str(name))) {
      throw py::key_error(key_path + ": no such key in the configuration");
    }
    node = node[py::str(name)];
    if (dot == std::string::npos) return node;
    begin = dot + 1;
  }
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
of "key=value" strings. Sections agent, train and experiment are kept as
YAML for their owners. Invalid values raise ValueError naming the key path.)doc")
      .def(py::init([](py::handle overrides) { return DefaultConfig(ToOverrides(overrides)); }),
           py::arg("overrides") = py::none())
      .def("to_yaml", &ConfigToYaml,
           "Every key with its resolved value (null when unset), "
           "plus the extra sections, as YAML text.")
      .def(
          "to_dict", [](const Config& c) { return Yaml().attr("safe_load")(ConfigToYaml(c)); },
          "A nested dict of to_yaml() (yaml.safe_load).")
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
          "extra_sections", [](const Config& c) { return c.extra_sections; },
          "{name: YAML text} of the sections agent, train, experiment present.")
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
        "A Config from a nested dict (keys may also be dotted paths), validated as YAML.");
  m.def(
      "observation_modes", [] { return ObservationModes(); },
      "What the agents observe: ['raw', 'pca', 'pca_stack'] (docs/config.md).");
  m.def(
      "config_keys", [] { return ConfigKeyPaths(); },
      "Every key path of the typed configuration, in the order of docs/config.md.");
}

}  // namespace uavrelay::bindings
