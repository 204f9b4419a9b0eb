// Internal (no LibTorch): the one reader of YAML values for every section
// of a configuration (env.*, agent.*, train.*; docs/config.md), so that each
// key follows the same rules and its errors read the same way:
//   - numbers are plain YAML 1.2 core scalars: '5' (quoted) is a string,
//     1.0 is not an integer, .nan / .inf / -.inf are numbers (Validate
//     rejects them where they are not allowed), -.nan is not;
//   - booleans are true / false (and True, TRUE, False, FALSE);
//   - strings are scalars of valid UTF-8;
//   - errors are std::invalid_argument "<key path>: expected <what>, got
//     <value> (<file>, line L, column C)", or "(in override 'k=v')".
#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "config/config_fields.hpp"

namespace uavrelay::config_internal {

// Where a value came from, for messages: " (source, line 3, column 7)",
// " (line 3, column 7)" for text without a name, or " (in override 'k=v')".
struct Origin {
  std::string source;    // file name or empty
  std::string override;  // the override text, when it is one
  std::string Where(const YAML::Mark& mark) const;
};

// One value being read: its full key path, node, origin and the mark of its
// key (null values carry no useful mark of their own).
struct Value {
  std::string path;
  YAML::Node node;
  const Origin* origin;
  YAML::Mark mark;

  [[noreturn]] void Fail(const std::string& what) const;
  // "null", "a sequence", "a mapping", "'abc'" or "the string 'abc'"
  // (quoted or tagged).
  std::string Describe() const;
  // A plain (untagged) or !!int / !!float scalar.
  bool Numeric() const;
  // An element or entry of this value, at its own mark when it has one.
  Value At(const YAML::Node& child, const std::string& child_path,
           const YAML::Mark& child_mark) const;
};

// Reads v into out, or Fail naming v.path.
void Read(const Value& v, int& out);
void Read(const Value& v, std::int64_t& out);
void Read(const Value& v, std::uint64_t& out);  // >= 0
void Read(const Value& v, double& out);
void Read(const Value& v, bool& out);
void Read(const Value& v, std::string& out);
void Read(const Value& v, NullableString<std::string> out);  // null = ""
void Read(const Value& v, std::vector<int>& out);
void Read(const Value& v, std::vector<std::string>& out);
void Read(const Value& v, std::array<double, 2>& out);
template <typename T>
void Read(const Value& v, std::optional<T>& out) {
  if (v.node.IsNull()) {
    out.reset();
    return;
  }
  T x{};
  Read(v, x);
  out = x;
}

// The entries of a mapping value, each with its path (v.path + "." + key)
// and the mark of its key. Fails on keys that are not non-empty scalars and
// on duplicate keys (plain "<<" merge keys aside).
struct Entry {
  std::string name;
  bool plain;  // the key is an untagged plain scalar ("<<" is a merge key)
  Value value;
};
std::vector<Entry> Entries(const Value& v);

// " (did you mean agent.actor_lr?)": the known key within edit distance 2
// of path (the nearest), else the known keys with path's last component
// when there are 1 to 3 of them, else "".
std::string Suggestion(const std::string& path, const std::vector<std::string>& known);

// The YAML text of a value, in the spelling ConfigToYaml writes.
template <typename T>
std::string EmitValue(const T& v) {
  if constexpr (std::is_same_v<T, double>) {
    return FormatYamlDouble(v);
  } else if constexpr (std::is_same_v<T, bool>) {
    return v ? "true" : "false";
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (PlainSafe(v)) return v;
    YAML::Emitter out;
    out << YAML::DoubleQuoted << v;
    return out.c_str();
  } else if constexpr (std::is_same_v<T, std::vector<int>>) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
    return s + "]";
  } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + EmitValue(v[i]);
    return s + "]";
  } else {
    return std::to_string(v);
  }
}

// The typed readers of the extra sections (agent_options.cpp,
// train_options.cpp), for the configuration's loader: each reads a value
// found at v.path inside its section ("agent", "agent.etd3",
// "agent.etd3.tau") into scratch options, so a wrong type or an unknown key
// fails where the file says it, with line and column.
void CheckAgentValue(const Value& v);
void CheckTrainValue(const Value& v);

}  // namespace uavrelay::config_internal
