// Internal (no LibTorch): typed readers and writers of YAML scalars for the
// agents' and trainer's configuration sections (`agent:`, `train:`), with
// the core configuration's rules (config_yaml.cpp, docs/config.md): numbers
// are plain scalars ('5' quoted is a string, 1.0 is not an integer),
// booleans are true / false. Errors are std::invalid_argument
// "<full key path>: <problem>".
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "config/config_fields.hpp"

namespace uavrelay::rl::yaml_fields {

[[noreturn]] void Fail(const std::string& path, const std::string& what);
// 'text', shortened and made printable.
std::string Quote(const std::string& s);

// A value and the full key path it was found at.
struct Value {
  std::string path;
  YAML::Node node;

  // "null", "a sequence", "a mapping", "'abc'" or "the string 'abc'".
  std::string Describe() const;
  // A plain (untagged) or !!int / !!float scalar.
  bool Numeric() const;
};

// Reads v into out, or Fail naming v.path.
void Read(const Value& v, int& out);
void Read(const Value& v, std::int64_t& out);
void Read(const Value& v, std::uint64_t& out);
void Read(const Value& v, double& out);  // .nan and .inf are read (Validate rejects)
void Read(const Value& v, bool& out);
void Read(const Value& v, std::string& out);  // non-empty
void Read(const Value& v, std::vector<int>& out);

// Levenshtein distance, for "did you mean" suggestions.
std::size_t EditDistance(const std::string& a, const std::string& b);

// The YAML text of a value (canonical spelling, as ConfigToYaml writes).
template <typename T>
std::string EmitValue(const T& v) {
  if constexpr (std::is_same_v<T, double>) {
    return config_internal::FormatYamlDouble(v);
  } else if constexpr (std::is_same_v<T, bool>) {
    return v ? "true" : "false";
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (config_internal::PlainSafe(v)) return v;
    YAML::Emitter out;
    out << YAML::DoubleQuoted << v;
    return out.c_str();
  } else if constexpr (std::is_same_v<T, std::vector<int>>) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
    return s + "]";
  } else {
    return std::to_string(v);
  }
}

}  // namespace uavrelay::rl::yaml_fields
