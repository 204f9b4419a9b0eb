// ConfigValue <-> yaml-cpp nodes (value_node.hpp).
#include "config/value_node.hpp"

#include <charconv>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string_view>

#include "config/config_fields.hpp"

namespace uavrelay::config_internal {
namespace {

const std::string kIntTag = "tag:yaml.org,2002:int";
const std::string kFloatTag = "tag:yaml.org,2002:float";
const std::string kBoolTag = "tag:yaml.org,2002:bool";
const std::string kNullTag = "tag:yaml.org,2002:null";

bool IsTrue(std::string_view s) {
  for (const char* t : {"true", "True", "TRUE", "yes", "Yes", "YES", "on", "On", "ON"}) {
    if (s == t) return true;
  }
  return false;
}

bool IsFalse(std::string_view s) {
  for (const char* f : {"false", "False", "FALSE", "no", "No", "NO", "off", "Off", "OFF"}) {
    if (s == f) return true;
  }
  return false;
}

// +-.inf, .nan in their three spellings each, as a double, or false.
bool SpecialDouble(std::string_view s, double* out) {
  if (s == ".nan" || s == ".NaN" || s == ".NAN") {
    *out = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  const bool sign = !s.empty() && (s[0] == '-' || s[0] == '+');
  const std::string_view rest = s.substr(sign);
  if (rest != ".inf" && rest != ".Inf" && rest != ".INF") return false;
  *out = s[0] == '-' ? -std::numeric_limits<double>::infinity()
                     : std::numeric_limits<double>::infinity();
  return true;
}

YAML::Node Scalar(const std::string& text, const char* tag) {
  YAML::Node node(text);
  node.SetTag(tag);
  return node;
}

YAML::Node StringNode(const std::string& s) { return Scalar(s, ReadsAsNonString(s) ? "!" : "?"); }

YAML::Node ToNode(const ConfigValue& v, const std::string& path, int depth) {
  if (depth > kMaxConfigValueDepth) {
    throw std::invalid_argument((path.empty() ? "config" : Printable(path, 200)) +
                                ": nested deeper than " + std::to_string(kMaxConfigValueDepth) +
                                " levels");
  }
  switch (v.kind()) {
    case ConfigValue::Kind::kNull:
      return YAML::Node(YAML::NodeType::Null);
    case ConfigValue::Kind::kBool:
      return Scalar(v.AsBool() ? "true" : "false", "?");
    case ConfigValue::Kind::kInt:
      return Scalar(std::to_string(v.AsInt()), "?");
    case ConfigValue::Kind::kUint:
      return Scalar(std::to_string(v.AsUint()), "?");
    case ConfigValue::Kind::kDouble:
      return Scalar(FormatYamlDouble(v.AsDouble()), "?");
    case ConfigValue::Kind::kString:
      return StringNode(v.AsString());
    case ConfigValue::Kind::kList: {
      YAML::Node seq(YAML::NodeType::Sequence);
      const ConfigValue::List& list = v.AsList();
      for (std::size_t i = 0; i < list.size(); ++i) {
        seq.push_back(ToNode(list[i], path + "[" + std::to_string(i) + "]", depth + 1));
      }
      return seq;
    }
    case ConfigValue::Kind::kMap: {
      YAML::Node map(YAML::NodeType::Map);
      for (const auto& [key, child] : v.AsMap()) {
        // "<<" from data is a key, not YAML's merge key.
        YAML::Node key_node = key == "<<" ? Scalar(key, "!") : StringNode(key);
        map.force_insert(key_node, ToNode(child, path.empty() ? key : path + "." + key, depth + 1));
      }
      return map;
    }
  }
  return YAML::Node();
}

// A plain scalar as YAML 1.1 resolves it (the canonical text's spellings).
ConfigValue Plain(const std::string& s) {
  if (IsTrue(s)) return true;
  if (IsFalse(s)) return false;
  double special = 0.0;
  if (SpecialDouble(s, &special)) return special;
  const char* first = s.data() + (!s.empty() && s[0] == '+' ? 1 : 0);
  const char* last = s.data() + s.size();
  if (IsYamlInteger(s)) {
    std::int64_t i = 0;
    if (std::from_chars(first, last, i).ec == std::errc()) return i;
    std::uint64_t u = 0;
    if (std::from_chars(first, last, u).ec == std::errc()) return u;
    // Larger integers fail every typed field, so no stored section holds
    // one; read as a double rather than lose the value.
  }
  if (IsYamlInteger(s) || IsYamlReal(s)) {
    double d = 0.0;
    const auto r = std::from_chars(first, last, d);
    if (r.ec == std::errc() && r.ptr == last) return d;
  }
  return s;
}

ConfigValue TaggedScalar(const YAML::Node& node) {
  const std::string& tag = node.Tag();
  const std::string& s = node.Scalar();
  if (tag == "?") return Plain(s);
  if (tag == kIntTag || tag == kFloatTag) {
    const ConfigValue v = Plain(s);
    if (tag == kIntTag && v.kind() == ConfigValue::Kind::kDouble) return s;
    if (tag == kFloatTag &&
        (v.kind() == ConfigValue::Kind::kInt || v.kind() == ConfigValue::Kind::kUint)) {
      double d = 0.0;
      const char* first = s.data() + (!s.empty() && s[0] == '+' ? 1 : 0);
      std::from_chars(first, s.data() + s.size(), d);
      return d;
    }
    return v;
  }
  if (tag == kBoolTag && (IsTrue(s) || IsFalse(s))) return IsTrue(s);
  if (tag == kNullTag) return ConfigValue();
  return s;  // quoted ("!"), !!str, or an application tag
}

}  // namespace

bool ReadsAsNonString(const std::string& s) {
  if (s.empty() || IsTrue(s) || IsFalse(s) || IsYamlInteger(s) || IsYamlReal(s)) return true;
  double special = 0.0;
  if (SpecialDouble(s, &special)) return true;
  for (const char* word : {"~", "null", "Null", "NULL", "y", "Y", "n", "N"}) {
    if (s == word) return true;
  }
  return false;
}

YAML::Node ValueToNode(const ConfigValue& value, const std::string& path) {
  return ToNode(value, path, 0);
}

ConfigValue NodeToValue(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Scalar:
      return TaggedScalar(node);
    case YAML::NodeType::Sequence: {
      ConfigValue::List list;
      for (const auto& child : node) list.push_back(NodeToValue(child));
      return list;
    }
    case YAML::NodeType::Map: {
      ConfigValue::Map map;
      for (const auto& entry : node) {
        const std::string key = entry.first.IsScalar() ? entry.first.Scalar() : "";
        map.emplace_back(key, NodeToValue(entry.second));
      }
      return map;
    }
    default:
      return ConfigValue();
  }
}

std::string FlowText(const YAML::Node& node) {
  YAML::Emitter out;
  out.SetNullFormat(YAML::LowerNull);
  out.SetSeqFormat(YAML::Flow);
  out.SetMapFormat(YAML::Flow);
  EmitNode(out, node);
  return out.good() ? out.c_str() : "?";
}

}  // namespace uavrelay::config_internal
