// ConfigValue (config_value.hpp): accessors, lookup and equality.
#include "uavrelay/config/config_value.hpp"

#include <limits>
#include <stdexcept>

namespace uavrelay {
namespace {

using Kind = ConfigValue::Kind;

[[noreturn]] void WrongKind(Kind expected, Kind got) {
  throw std::invalid_argument(std::string("ConfigValue: expected ") +
                              ConfigValue::KindName(expected) + ", got " +
                              ConfigValue::KindName(got));
}

}  // namespace

ConfigValue::ConfigValue(unsigned long long v) {
  if (v <= static_cast<unsigned long long>(std::numeric_limits<std::int64_t>::max())) {
    kind_ = Kind::kInt;
    int_ = static_cast<std::int64_t>(v);
  } else {
    kind_ = Kind::kUint;
    uint_ = v;
  }
}

bool ConfigValue::AsBool() const {
  if (kind_ != Kind::kBool) WrongKind(Kind::kBool, kind_);
  return bool_;
}

std::int64_t ConfigValue::AsInt() const {
  if (kind_ != Kind::kInt) WrongKind(Kind::kInt, kind_);
  return int_;
}

std::uint64_t ConfigValue::AsUint() const {
  if (kind_ == Kind::kUint) return uint_;
  if (kind_ == Kind::kInt && int_ >= 0) return static_cast<std::uint64_t>(int_);
  if (kind_ == Kind::kInt) throw std::invalid_argument("ConfigValue: expected an integer >= 0");
  WrongKind(Kind::kInt, kind_);
}

double ConfigValue::AsDouble() const {
  if (kind_ != Kind::kDouble) WrongKind(Kind::kDouble, kind_);
  return double_;
}

const std::string& ConfigValue::AsString() const {
  if (kind_ != Kind::kString) WrongKind(Kind::kString, kind_);
  return string_;
}

const ConfigValue::List& ConfigValue::AsList() const {
  if (kind_ != Kind::kList) WrongKind(Kind::kList, kind_);
  return list_;
}

const ConfigValue::Map& ConfigValue::AsMap() const {
  if (kind_ != Kind::kMap) WrongKind(Kind::kMap, kind_);
  return map_;
}

ConfigValue::List& ConfigValue::MutableList() {
  if (kind_ != Kind::kList) WrongKind(Kind::kList, kind_);
  return list_;
}

ConfigValue::Map& ConfigValue::MutableMap() {
  if (kind_ != Kind::kMap) WrongKind(Kind::kMap, kind_);
  return map_;
}

const ConfigValue* ConfigValue::Find(std::string_view key) const {
  if (kind_ != Kind::kMap) return nullptr;
  for (const auto& [name, value] : map_) {
    if (name == key) return &value;
  }
  return nullptr;
}

const ConfigValue* ConfigValue::FindPath(std::string_view dotted_path) const {
  const ConfigValue* node = this;
  std::size_t begin = 0;
  while (node != nullptr) {
    const std::size_t dot = dotted_path.find('.', begin);
    node = node->Find(dotted_path.substr(begin, dot == std::string_view::npos ? dot : dot - begin));
    if (dot == std::string_view::npos) return node;
    begin = dot + 1;
  }
  return nullptr;
}

ConfigValue& ConfigValue::operator[](const std::string& key) {
  if (kind_ == Kind::kNull) kind_ = Kind::kMap;
  if (kind_ != Kind::kMap) WrongKind(Kind::kMap, kind_);
  for (auto& [name, value] : map_) {
    if (name == key) return value;
  }
  map_.emplace_back(key, ConfigValue());
  return map_.back().second;
}

const char* ConfigValue::KindName(Kind kind) {
  switch (kind) {
    case Kind::kNull:
      return "null";
    case Kind::kBool:
      return "a bool";
    case Kind::kInt:
    case Kind::kUint:
      return "an integer";
    case Kind::kDouble:
      return "a number";
    case Kind::kString:
      return "a string";
    case Kind::kList:
      return "a list";
    case Kind::kMap:
      return "a mapping";
  }
  return "?";
}

bool operator==(const ConfigValue& a, const ConfigValue& b) {
  if (a.kind() != b.kind()) return false;
  switch (a.kind()) {
    case Kind::kNull:
      return true;
    case Kind::kBool:
      return a.AsBool() == b.AsBool();
    case Kind::kInt:
      return a.AsInt() == b.AsInt();
    case Kind::kUint:
      return a.AsUint() == b.AsUint();
    case Kind::kDouble:
      return a.AsDouble() == b.AsDouble();
    case Kind::kString:
      return a.AsString() == b.AsString();
    case Kind::kList:
      return a.AsList() == b.AsList();
    case Kind::kMap:
      return a.AsMap() == b.AsMap();
  }
  return false;
}

}  // namespace uavrelay
