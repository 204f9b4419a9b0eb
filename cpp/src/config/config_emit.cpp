// Config -> YAML (ConfigToYaml) and the text form of the extra sections.
//
// Every key is written with its resolved value, null for unset optionals,
// so that ConfigFromYaml(ConfigToYaml(c)) == c. Numbers are written so that
// YAML 1.1 readers (PyYAML) see the same types: floats always carry a '.'
// ("28000.0", "1.0e-05"), strings that would read as another type are
// quoted.
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <utility>
#include <vector>

#include "config/config_fields.hpp"
#include "uavrelay/config/config.hpp"

namespace uavrelay {
namespace config_internal {

void CheckSectionSize(const YAML::Node& node, const std::string& path) {
  std::vector<std::pair<YAML::Node, int>> stack = {{node, 1}};
  long count = 0;
  while (!stack.empty()) {
    auto [n, depth] = stack.back();
    stack.pop_back();
    if (depth > kMaxSectionDepth) {
      throw std::invalid_argument(Printable(path, 200) + ": nesting deeper than " +
                                  std::to_string(kMaxSectionDepth) + " levels");
    }
    if (++count > kMaxSectionNodes) {
      throw std::invalid_argument(Printable(path, 200) + ": more than " +
                                  std::to_string(kMaxSectionNodes) +
                                  " YAML nodes (aliases resolved)");
    }
    if (n.IsSequence()) {
      for (const auto& child : n) stack.emplace_back(child, depth + 1);
    } else if (n.IsMap()) {
      for (const auto& entry : n) {
        stack.emplace_back(entry.first, depth + 1);
        stack.emplace_back(entry.second, depth + 1);
      }
    }
  }
}

namespace {

// The canonical spelling of a plain scalar: null, true / false (YAML 1.1
// bools too: yes, no, on, off), integers in decimal, floats as
// FormatYamlDouble writes them; nullopt for a string.
std::optional<std::string> CanonicalPlain(const std::string& s) {
  static const char* kTrue[] = {"true", "True", "TRUE", "yes", "Yes", "YES", "on", "On", "ON"};
  static const char* kFalse[] = {"false", "False", "FALSE", "no", "No", "NO", "off", "Off", "OFF"};
  for (const char* t : kTrue) {
    if (s == t) return std::string("true");
  }
  for (const char* f : kFalse) {
    if (s == f) return std::string("false");
  }
  const std::size_t sign = !s.empty() && (s[0] == '-' || s[0] == '+');
  const std::string_view rest = std::string_view(s).substr(sign);
  if (rest == ".inf" || rest == ".Inf" || rest == ".INF") {
    return std::string(s[0] == '-' ? "-.inf" : ".inf");
  }
  if (s == ".nan" || s == ".NaN" || s == ".NAN") return std::string(".nan");
  const char* first = s.data() + (sign && s[0] == '+' ? 1 : 0);
  const char* last = s.data() + s.size();
  if (IsYamlInteger(s)) {
    std::int64_t i = 0;
    const auto r = std::from_chars(first, last, i);
    return r.ec == std::errc() ? std::to_string(i) : s;
  }
  if (IsYamlReal(s)) {
    double d = 0.0;
    const auto r = std::from_chars(first, last, d);
    return r.ec == std::errc() && r.ptr == last ? FormatYamlDouble(d) : s;
  }
  return std::nullopt;
}

// A collection of scalars only (written in flow style).
bool Flat(const YAML::Node& node) {
  for (const auto& child : node) {
    const YAML::Node& n = node.IsMap() ? child.second : static_cast<const YAML::Node&>(child);
    if (n.IsMap() || n.IsSequence()) return false;
    if (node.IsMap() && (child.first.IsMap() || child.first.IsSequence())) return false;
  }
  return true;
}

}  // namespace

std::vector<std::string> ExtraSectionOrder(const Config& config) {
  std::vector<std::string> names = ExtraConfigSections();
  for (const auto& entry : config.extra_sections) {
    if (std::find(names.begin(), names.end(), entry.first) == names.end()) {
      names.push_back(entry.first);
    }
  }
  return names;
}

void EmitNode(YAML::Emitter& out, const YAML::Node& node) {
  const std::string& tag = node.Tag();
  const bool core = tag.empty() || tag == "?" || tag == "!";
  if (!core) out << YAML::VerbatimTag(tag);
  switch (node.Type()) {
    case YAML::NodeType::Sequence:
      if (node.size() == 0 || Flat(node)) out << YAML::Flow;
      out << YAML::BeginSeq;
      for (const auto& child : node) EmitNode(out, child);
      out << YAML::EndSeq;
      break;
    case YAML::NodeType::Map:
      if (node.size() == 0) out << YAML::Flow;
      out << YAML::BeginMap;
      for (const auto& entry : node) {
        out << YAML::Key;
        EmitNode(out, entry.first);
        out << YAML::Value;
        EmitNode(out, entry.second);
      }
      out << YAML::EndMap;
      break;
    case YAML::NodeType::Scalar: {
      const std::string& s = node.Scalar();
      if (!core) {
        out << s;
        break;
      }
      // Plain scalars in their canonical spelling; strings (quoted in the
      // source, or plain but not a number, bool or null) plain when no
      // reader could take them for anything else, else double-quoted.
      const std::optional<std::string> plain = tag == "?" ? CanonicalPlain(s) : std::nullopt;
      if (plain) {
        out << *plain;
      } else {
        if (!PlainSafe(s)) out << YAML::DoubleQuoted;
        out << s;
      }
      break;
    }
    default:
      out << YAML::Null;
  }
}

std::string SectionText(const YAML::Node& node, const std::string& path) {
  YAML::Emitter out;
  out.SetNullFormat(YAML::LowerNull);
  EmitNode(out, node);
  if (!out.good()) {
    throw std::invalid_argument(Printable(path, 200) +
                                ": cannot write as YAML: " + out.GetLastError());
  }
  std::string text = out.c_str();
  if (!IsUtf8(text)) throw std::invalid_argument(Printable(path, 200) + ": must be UTF-8 text");
  return text;
}

YAML::Node ParseSectionText(const std::string& name, const std::string& text) {
  YAML::Node node;
  try {
    node = LoadYamlValue(text);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(Printable(name, 200) +
                                ": not valid YAML text: " + Printable(e.msg, 200));
  }
  CheckSectionSize(node, name);
  return node;
}

}  // namespace config_internal

namespace {

using config_internal::FormatYamlDouble;
using config_internal::NullableString;
using config_internal::PlainSafe;

void Emit(YAML::Emitter& out, std::int64_t v) { out << v; }
void Emit(YAML::Emitter& out, int v) { out << v; }
void Emit(YAML::Emitter& out, bool v) { out << (v ? "true" : "false"); }
void Emit(YAML::Emitter& out, double v) { out << FormatYamlDouble(v); }
void Emit(YAML::Emitter& out, const std::string& v) {
  if (!PlainSafe(v)) out << YAML::DoubleQuoted;
  out << v;
}
void Emit(YAML::Emitter& out, NullableString<const std::string> v) { Emit(out, v.value); }
void Emit(YAML::Emitter& out, const std::vector<int>& v) {
  out << YAML::Flow << YAML::BeginSeq;
  for (int x : v) out << x;
  out << YAML::EndSeq;
}
void Emit(YAML::Emitter& out, const std::vector<std::string>& v) {
  out << YAML::Flow << YAML::BeginSeq;
  for (const std::string& x : v) Emit(out, x);
  out << YAML::EndSeq;
}
void Emit(YAML::Emitter& out, const std::array<double, 2>& v) {
  out << YAML::Flow << YAML::BeginSeq << FormatYamlDouble(v[0]) << FormatYamlDouble(v[1])
      << YAML::EndSeq;
}
template <typename T>
void Emit(YAML::Emitter& out, const std::optional<T>& v) {
  if (v) {
    Emit(out, *v);
  } else {
    out << YAML::Null;
  }
}

}  // namespace

std::string ConfigToYaml(const Config& config) {
  YAML::Emitter out;
  out.SetNullFormat(YAML::LowerNull);
  out << YAML::Comment("uavrelay configuration, every key resolved (docs/config.md)");
  out << YAML::BeginMap;
  std::vector<std::string> open;  // the sections currently open
  config_internal::ForEachField(
      [&](const char* path_chars, auto&& value) {
        std::vector<std::string> parts;
        const std::string path = path_chars;
        for (std::size_t b = 0, dot;; b = dot + 1) {
          dot = path.find('.', b);
          parts.push_back(path.substr(b, dot == std::string::npos ? dot : dot - b));
          if (dot == std::string::npos) break;
        }
        const std::string leaf = parts.back();
        parts.pop_back();
        std::size_t common = 0;
        while (common < open.size() && common < parts.size() && open[common] == parts[common]) {
          ++common;
        }
        for (; open.size() > common; open.pop_back()) out << YAML::EndMap;
        for (; open.size() < parts.size(); open.push_back(parts[open.size()])) {
          out << YAML::Key << parts[open.size()] << YAML::Value << YAML::BeginMap;
        }
        out << YAML::Key << leaf << YAML::Value;
        Emit(out, value);
      },
      config);
  for (; !open.empty(); open.pop_back()) out << YAML::EndMap;
  for (const std::string& name : config_internal::ExtraSectionOrder(config)) {
    const auto it = config.extra_sections.find(name);
    if (it == config.extra_sections.end()) continue;
    out << YAML::Key << name << YAML::Value;
    config_internal::EmitNode(out, config_internal::ParseSectionText(name, it->second));
  }
  out << YAML::EndMap;
  if (!out.good())
    throw std::invalid_argument("config: cannot write as YAML: " + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

}  // namespace uavrelay
