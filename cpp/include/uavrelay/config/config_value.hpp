// A configuration as plain data: a tree of null, bool, integer, double,
// string, list and ordered map values, the shape of JSON (RFC 8259) with
// integers and floating-point numbers kept apart. This is how a
// configuration crosses a language boundary without a text format: the
// Python bindings turn it into dicts, lists, str, int, float, bool and None
// and back (docs/config.md, "Overrides").
//
// Integers are int64, or uint64 for values above INT64_MAX (agent.seed is
// unsigned); a value holds one of the two, never both, so equal numbers
// compare equal. Maps keep their keys in insertion order (ConfigToValue
// writes docs/config.md's order); keys are strings. Doubles are kept as
// they are (a value read back into a Config gives the same bits).
//
// No LibTorch, no yaml-cpp: the readers and visitors that turn values into
// typed configurations and back are in config.hpp, agent_options.hpp and
// train_options.hpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace uavrelay {

class ConfigValue {
 public:
  enum class Kind { kNull, kBool, kInt, kUint, kDouble, kString, kList, kMap };
  using List = std::vector<ConfigValue>;
  using Map = std::vector<std::pair<std::string, ConfigValue>>;

  ConfigValue() = default;  // null
  ConfigValue(std::nullptr_t) {}
  ConfigValue(bool v) : kind_(Kind::kBool), bool_(v) {}
  ConfigValue(int v) : kind_(Kind::kInt), int_(v) {}
  ConfigValue(long v) : kind_(Kind::kInt), int_(v) {}
  ConfigValue(long long v) : kind_(Kind::kInt), int_(v) {}
  ConfigValue(unsigned v) : ConfigValue(static_cast<unsigned long long>(v)) {}
  ConfigValue(unsigned long v) : ConfigValue(static_cast<unsigned long long>(v)) {}
  ConfigValue(unsigned long long v);  // kInt when it fits, else kUint
  ConfigValue(double v) : kind_(Kind::kDouble), double_(v) {}
  ConfigValue(const char* v) : ConfigValue(std::string(v)) {}
  ConfigValue(std::string v) : kind_(Kind::kString), string_(std::move(v)) {}
  ConfigValue(List v) : kind_(Kind::kList), list_(std::move(v)) {}
  ConfigValue(Map v) : kind_(Kind::kMap), map_(std::move(v)) {}

  Kind kind() const { return kind_; }
  bool IsNull() const { return kind_ == Kind::kNull; }
  bool IsMap() const { return kind_ == Kind::kMap; }

  // The value as that kind; std::invalid_argument ("expected an integer,
  // got a string") for another kind.
  bool AsBool() const;
  std::int64_t AsInt() const;
  std::uint64_t AsUint() const;  // a kUint, or a kInt >= 0
  double AsDouble() const;       // a kDouble (integers are not converted)
  const std::string& AsString() const;
  const List& AsList() const;
  const Map& AsMap() const;
  List& MutableList();
  Map& MutableMap();

  // The entry of a map with this key (the first, if a map built by hand
  // repeats it), or nullptr; nullptr for a value that is not a map.
  const ConfigValue* Find(std::string_view key) const;
  // The value at a dotted key path ("env.grid.cells": Find("env"), then
  // "grid", then "cells"), or nullptr when a component is missing.
  const ConfigValue* FindPath(std::string_view dotted_path) const;
  // The entry with this key, appended as null when missing (a null value
  // becomes an empty map first); std::invalid_argument for another kind.
  ConfigValue& operator[](const std::string& key);

  // "null", "a bool", "an integer", "a number", "a string", "a list",
  // "a mapping" (for messages).
  static const char* KindName(Kind kind);

 private:
  Kind kind_ = Kind::kNull;
  bool bool_ = false;
  std::int64_t int_ = 0;
  std::uint64_t uint_ = 0;
  double double_ = 0.0;
  std::string string_;
  List list_;
  Map map_;
};

// Same kind and value, element by element (maps in order); doubles by ==,
// so a NaN differs from itself.
bool operator==(const ConfigValue& a, const ConfigValue& b);
inline bool operator!=(const ConfigValue& a, const ConfigValue& b) { return !(a == b); }

// The deepest nesting a value may have when it becomes a configuration
// (ConfigFromValue) or comes from Python (the bindings' converter).
inline constexpr int kMaxConfigValueDepth = 100;

}  // namespace uavrelay
