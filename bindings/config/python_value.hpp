// ConfigValue (config_value.hpp) <-> Python data, for the configuration's
// binding files (config.cpp, agent_options.cpp, train_options.cpp).
//
// To Python: dict (insertion order kept), list, str, int, float, bool, None.
// From Python: the same, and tuples as lists, numpy scalars and arrays as
// their .tolist(), os.PathLike objects as os.fspath() gives them. Dict keys
// become their str(). Errors name the key path of the value ("env.grid.cells",
// "agent.dense[1]"; "config" for the whole): TypeError for a type a
// configuration cannot hold, ValueError past kMaxConfigValueDepth levels and
// for integers outside [-2^63, 2^64).
#pragma once

#include <pybind11/pybind11.h>

#include <cstdint>
#include <string>

#include "uavrelay/config/config_value.hpp"

namespace uavrelay::bindings {

inline pybind11::object ToPython(const ConfigValue& v) {
  namespace py = pybind11;
  switch (v.kind()) {
    case ConfigValue::Kind::kNull:
      return py::none();
    case ConfigValue::Kind::kBool:
      return py::bool_(v.AsBool());
    case ConfigValue::Kind::kInt:
      return py::int_(v.AsInt());
    case ConfigValue::Kind::kUint:
      return py::int_(v.AsUint());
    case ConfigValue::Kind::kDouble:
      return py::float_(v.AsDouble());
    case ConfigValue::Kind::kString:
      return py::str(v.AsString());
    case ConfigValue::Kind::kList: {
      py::list out;
      for (const ConfigValue& x : v.AsList()) out.append(ToPython(x));
      return std::move(out);
    }
    case ConfigValue::Kind::kMap: {
      py::dict out;
      for (const auto& [key, x] : v.AsMap()) out[py::str(key)] = ToPython(x);
      return std::move(out);
    }
  }
  return py::none();
}

// A Python int as an int64 or uint64 value; ValueError outside both.
inline ConfigValue IntToValue(pybind11::handle v, const std::string& path) {
  int overflow = 0;
  const long long x = PyLong_AsLongLongAndOverflow(v.ptr(), &overflow);
  if (overflow == 0) {
    if (x == -1 && PyErr_Occurred()) throw pybind11::error_already_set();
    return ConfigValue(x);
  }
  if (overflow > 0) {
    const unsigned long long u = PyLong_AsUnsignedLongLong(v.ptr());
    if (!PyErr_Occurred()) return ConfigValue(u);
    PyErr_Clear();
  }
  std::string digits = pybind11::str(v);
  if (digits.size() > 60) digits = digits.substr(0, 60) + "...";
  throw pybind11::value_error(path + ": integer out of range, got " + digits);
}

// path: the dotted key path of v, for messages ("config" at the top).
inline ConfigValue ToConfigValue(pybind11::handle v, const std::string& path = "config",
                                 int depth = 0) {
  namespace py = pybind11;
  if (depth > kMaxConfigValueDepth) {
    throw py::value_error(path + ": data nested deeper than " +
                          std::to_string(kMaxConfigValueDepth) + " levels");
  }
  if (py::isinstance<py::dict>(v)) {
    ConfigValue::Map out;
    for (auto item : py::reinterpret_borrow<py::dict>(v)) {
      const std::string key = py::str(item.first);
      const std::string child = path == "config" ? key : path + "." + key;
      out.emplace_back(key,
                       ToConfigValue(item.second, child.size() > 200 ? path : child, depth + 1));
    }
    return out;
  }
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    ConfigValue::List out;
    std::size_t i = 0;
    for (auto item : v) {
      out.push_back(ToConfigValue(item, path + "[" + std::to_string(i++) + "]", depth + 1));
    }
    return out;
  }
  if (v.is_none()) return ConfigValue();
  if (py::isinstance<py::bool_>(v)) return ConfigValue(v.cast<bool>());
  if (py::isinstance<py::int_>(v)) return IntToValue(v, path);
  if (py::isinstance<py::float_>(v)) return ConfigValue(v.cast<double>());
  if (py::isinstance<py::str>(v)) return ConfigValue(v.cast<std::string>());
  const py::type t = py::type::of(v);
  const std::string module = py::str(t.attr("__module__"));
  if (module == "numpy" && py::hasattr(v, "tolist")) {
    return ToConfigValue(v.attr("tolist")(), path, depth + 1);
  }
  const py::module_ os = py::module_::import("os");
  if (py::isinstance(v, os.attr("PathLike"))) {
    return ToConfigValue(os.attr("fspath")(v), path, depth + 1);
  }
  throw py::type_error(path + ": cannot write a value of type " +
                       std::string(py::str(t.attr("__name__"))) + " into a configuration");
}

}  // namespace uavrelay::bindings
