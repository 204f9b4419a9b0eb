// YAML -> Config: the document walker, the scalar readers and the
// "dotted.key=value" overrides (config.hpp; key reference docs/config.md).
//
// A mapping's keys are joined to its path with dots, so nested and dotted
// spellings are the same key ("env: {grid: {cells: 8}}" == "env.grid.cells:
// 8"). Merge keys ("<<: *base") apply first, explicit keys after them.
// Numbers must be plain YAML scalars: '5' (quoted) is a string, 1.0 is not
// an integer, .nan and .inf are numbers (rejected later by Validate).
#include <algorithm>
#include <charconv>
#include <limits>
#include <set>
#include <stdexcept>
#include <string_view>

#include <yaml-cpp/depthguard.h>

#include "config/config_fields.hpp"
#include "uavrelay/config/config.hpp"
#include "uavrelay/error.hpp"

namespace uavrelay {

namespace {

using config_internal::ForEachField;
using config_internal::NullableString;
using config_internal::Printable;

const std::string kIntTag = "tag:yaml.org,2002:int";
const std::string kFloatTag = "tag:yaml.org,2002:float";

// Where a value came from, for messages: " (source, line 3, column 7)" or
// " (in override 'k=v')".
struct Origin {
  std::string source;    // file name or empty
  std::string override;  // the override text, when it is one
  std::string Where(const YAML::Mark& mark) const {
    if (!override.empty()) return " (in override '" + Printable(override, 200) + "')";
    const std::string name = Printable(source, 200);
    if (mark.is_null() || mark.line < 0) return name.empty() ? "" : " (" + name + ")";
    return " (" + (name.empty() ? "" : name + ", ") + "line " +
           std::to_string(mark.line + 1) + ", column " + std::to_string(mark.column + 1) + ")";
  }
};

// One value being read: its key path, node and origin.
struct Value {
  std::string path;
  YAML::Node node;
  const Origin& origin;
  YAML::Mark mark;  // of the key (null values carry no useful mark)

  [[noreturn]] void Fail(const std::string& what) const {
    throw std::invalid_argument(Printable(path, 200) + ": " + what + origin.Where(mark));
  }
  std::string Describe() const {
    if (!node.IsDefined() || node.IsNull()) return "null";
    if (node.IsSequence()) return "a sequence";
    if (node.IsMap()) return "a mapping";
    const std::string text = "'" + Printable(node.Scalar(), 60) + "'";
    return node.Tag() == "?" ? text : "the string " + text;
  }
  // A plain (unquoted, untagged or int/float-tagged) scalar.
  bool Numeric() const {
    return node.IsScalar() && (node.Tag() == "?" || node.Tag() == kIntTag || node.Tag() == kFloatTag);
  }
  Value At(const YAML::Node& element, const std::string& element_path) const {
    const YAML::Mark m = element.Mark().is_null() ? mark : element.Mark();
    return Value{element_path, element, origin, m};
  }
};

std::int64_t ReadInteger(const Value& v, std::int64_t lo, std::int64_t hi) {
  if (!v.Numeric()) v.Fail("expected an integer, got " + v.Describe());
  const std::string& s = v.node.Scalar();
  if (!config_internal::IsYamlInteger(s)) v.Fail("expected an integer, got " + v.Describe());
  const char* first = s.data() + (s[0] == '+' ? 1 : 0);
  std::int64_t x = 0;
  const auto r = std::from_chars(first, s.data() + s.size(), x);
  if (r.ec != std::errc() || x < lo || x > hi) {
    v.Fail("integer out of range, got " + Printable(s, 60));
  }
  return x;
}

double ReadNumber(const Value& v) {
  if (!v.Numeric()) v.Fail("expected a number, got " + v.Describe());
  const std::string& s = v.node.Scalar();
  if (s == ".nan" || s == ".NaN" || s == ".NAN") return std::numeric_limits<double>::quiet_NaN();
  const std::size_t sign = !s.empty() && (s[0] == '-' || s[0] == '+');
  const std::string_view rest = std::string_view(s).substr(sign);
  if (rest == ".inf" || rest == ".Inf" || rest == ".INF") {
    return s[0] == '-' ? -std::numeric_limits<double>::infinity()
                       : std::numeric_limits<double>::infinity();
  }
  if (!config_internal::IsYamlReal(s)) v.Fail("expected a number, got " + v.Describe());
  const char* first = s.data() + (s[0] == '+' ? 1 : 0);
  double x = 0.0;
  const auto r = std::from_chars(first, s.data() + s.size(), x);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) {
    v.Fail("number out of range, got " + Printable(s, 60));
  }
  return x;
}

void Read(const Value& v, std::int64_t& out) { out = ReadInteger(v, INT64_MIN, INT64_MAX); }
void Read(const Value& v, int& out) {
  out = static_cast<int>(ReadInteger(v, std::numeric_limits<int>::min(),
                                     std::numeric_limits<int>::max()));
}
void Read(const Value& v, double& out) { out = ReadNumber(v); }
void Read(const Value& v, bool& out) {
  const std::string s = v.node.IsScalar() ? v.node.Scalar() : "";
  if (v.Numeric() && (s == "true" || s == "True" || s == "TRUE")) {
    out = true;
  } else if (v.Numeric() && (s == "false" || s == "False" || s == "FALSE")) {
    out = false;
  } else {
    v.Fail("expected true or false, got " + v.Describe());
  }
}
void Read(const Value& v, std::string& out) {
  if (!v.node.IsScalar()) v.Fail("expected a string, got " + v.Describe());
  if (!config_internal::IsUtf8(v.node.Scalar())) {
    v.Fail("must be valid UTF-8, got " + v.Describe());
  }
  out = v.node.Scalar();
}
void Read(const Value& v, NullableString<std::string> out) {
  if (v.node.IsNull()) {
    out.value.clear();
  } else {
    Read(v, out.value);
  }
}
void Read(const Value& v, std::vector<int>& out) {
  if (!v.node.IsSequence()) v.Fail("expected a sequence of integers, got " + v.Describe());
  std::vector<int> values;
  for (std::size_t i = 0; i < v.node.size(); ++i) {
    const std::string p = v.path + "[" + std::to_string(i) + "]";
    int x = 0;
    Read(v.At(v.node[i], p), x);
    values.push_back(x);
  }
  out = std::move(values);
}
void Read(const Value& v, std::array<double, 2>& out) {
  if (!v.node.IsSequence() || v.node.size() != 2) {
    v.Fail("expected null or a sequence of 2 numbers, got " + v.Describe() +
           (v.node.IsSequence() ? " of " + std::to_string(v.node.size()) : ""));
  }
  for (std::size_t i = 0; i < 2; ++i) {
    out[i] = ReadNumber(v.At(v.node[i], v.path + "[" + std::to_string(i) + "]"));
  }
}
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

// Applies documents and overrides to a configuration, one layer at a time
// (config.hpp: the PCA selection rule works per layer).
class Loader {
 public:
  explicit Loader(Config& config) : config_(config) {}

  void ApplyDocument(const YAML::Node& root, const std::string& source) {
    layer_.clear();
    const Origin origin{source, ""};
    if (!root.IsNull() && !root.IsMap()) {
      const Value v{"", root, origin, root.Mark()};
      throw std::invalid_argument((source.empty() ? "config" : Printable(source, 200)) +
                                  ": expected a mapping at the top level, got " + v.Describe());
    }
    Apply("", root, origin, root.Mark(), 0);
    EndLayer();
  }

  void ApplyOverrides(const std::vector<std::string>& overrides) {
    layer_.clear();
    for (const std::string& text : overrides) ApplyOverride(text);
    EndLayer();
  }

 private:
  void ApplyOverride(const std::string& text) {
    const std::string quoted = "override '" + Printable(text, 200) + "'";
    const std::size_t eq = text.find('=');
    if (eq == std::string::npos) throw std::invalid_argument(quoted + ": expected KEY=VALUE");
    const std::string key = Trim(text.substr(0, eq));
    if (key.empty()) throw std::invalid_argument(quoted + ": expected KEY=VALUE (empty key)");
    YAML::Node value;
    try {
      value = config_internal::LoadYamlValue(text.substr(eq + 1));
    } catch (const YAML::DeepRecursion&) {
      throw std::invalid_argument(quoted + ": the value nests too deep");
    } catch (const YAML::Exception& e) {
      throw std::invalid_argument(quoted + ": cannot parse the value as YAML: " +
                                  Printable(e.msg, 200));
    }
    Apply(key, value, Origin{"", text}, YAML::Mark::null_mark(), 0);
  }

  static std::string Trim(const std::string& s) {
    const std::size_t b = s.find_first_not_of(" \t");
    if (b == std::string::npos) return "";
    return s.substr(b, s.find_last_not_of(" \t") - b + 1);
  }

  void Apply(const std::string& path, const YAML::Node& node, const Origin& origin,
             const YAML::Mark& mark, int depth) {
    const Value v{path, node, origin, mark};
    if (depth > 32) v.Fail("nesting too deep (a merge key that includes itself?)");
    if (config_internal::IsField(path)) {
      ForEachField(
          [&](const char* field_path, auto&& field) {
            if (path == field_path) Read(v, field);
          },
          config_);
      layer_.insert(path);
      return;
    }
    for (const std::string& section : ExtraConfigSections()) {
      if (path == section || path.rfind(section + ".", 0) == 0) {
        SetExtra(section, path, v);
        return;
      }
    }
    if (!config_internal::IsSection(path)) v.Fail("unknown key" + config_internal::Suggestion(path));
    if (node.IsNull()) return;  // an empty section
    if (!node.IsMap()) v.Fail("expected a mapping, got " + v.Describe());
    const std::string prefix = path.empty() ? "" : path + ".";
    // Merge keys first, so explicit keys win; in a list of merged mappings
    // the first wins, so apply them last to first.
    for (const auto& entry : node) {
      if (!entry.first.IsScalar() || entry.first.Scalar() != "<<" || entry.first.Tag() != "?") {
        continue;
      }
      const Value merge{prefix + "<<", entry.second, origin, entry.first.Mark()};
      if (entry.second.IsMap()) {
        Apply(path, entry.second, origin, entry.first.Mark(), depth + 1);
      } else if (entry.second.IsSequence()) {
        for (std::size_t i = entry.second.size(); i-- > 0;) {
          if (!entry.second[i].IsMap()) merge.Fail("expected mappings to merge");
          Apply(path, entry.second[i], origin, entry.first.Mark(), depth + 1);
        }
      } else {
        merge.Fail("expected a mapping or a sequence of mappings to merge, got " +
                   merge.Describe());
      }
    }
    std::set<std::string> seen;
    for (const auto& entry : node) {
      const YAML::Mark key_mark = entry.first.Mark();
      if (!entry.first.IsScalar() || entry.first.Scalar().empty()) {
        const Value key{path.empty() ? "config" : path, entry.first, origin, key_mark};
        key.Fail("keys must be non-empty strings, got " + key.Describe());
      }
      const std::string& name = entry.first.Scalar();
      if (name == "<<" && entry.first.Tag() == "?") continue;
      const std::string child = prefix + name;
      if (!seen.insert(name).second) {
        Value{child, entry.second, origin, key_mark}.Fail("duplicate key");
      }
      Apply(child, entry.second, origin, key_mark, depth + 1);
    }
  }

  // path is the section itself (replace it) or a dotted path inside it.
  void SetExtra(const std::string& section, const std::string& path, const Value& v) {
    config_internal::CheckSectionSize(v.node, path);
    if (path == section) {
      config_.extra_sections[section] = config_internal::SectionText(v.node, path);
      return;
    }
    YAML::Node root(YAML::NodeType::Map);
    const auto it = config_.extra_sections.find(section);
    if (it != config_.extra_sections.end()) {
      root = config_internal::ParseSectionText(section, it->second);
      if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
    }
    YAML::Node cur;
    cur.reset(root);
    std::string at = section;
    std::size_t begin = section.size() + 1;
    while (true) {
      if (!cur.IsMap()) {
        throw std::invalid_argument(at + ": is " + Value{at, cur, v.origin, v.mark}.Describe() +
                                    ", cannot set " + path + v.origin.Where(v.mark));
      }
      const std::size_t dot = path.find('.', begin);
      const std::string name = path.substr(begin, dot == std::string::npos ? dot : dot - begin);
      if (name.empty()) v.Fail("empty key component");
      if (dot == std::string::npos) {
        cur[name] = v.node;
        break;
      }
      YAML::Node next = cur[name];
      if (!next.IsDefined() || next.IsNull()) {
        cur[name] = YAML::Node(YAML::NodeType::Map);
        next.reset(cur[name]);
      }
      at = path.substr(0, dot);
      cur.reset(next);
      begin = dot + 1;
    }
    config_internal::CheckSectionSize(root, section);
    config_.extra_sections[section] = config_internal::SectionText(root, section);
  }

  // Within one layer, a PCA selection given a value clears those the layer
  // does not name (config.hpp).
  void EndLayer() {
    PcaConfig& p = config_.env.pca;
    const bool named_n = layer_.count("env.pca.n_components") > 0;
    const bool named_f = layer_.count("env.pca.fraction") > 0;
    const bool named_v = layer_.count("env.pca.variance") > 0;
    const bool chose = (named_n && p.n_components) || (named_f && p.fraction) ||
                       (named_v && p.variance);
    if (!chose) return;
    if (!named_n) p.n_components.reset();
    if (!named_f) p.fraction.reset();
    if (!named_v) p.variance.reset();
  }

  Config& config_;
  std::set<std::string> layer_;  // key paths the current layer set
};

std::string SourceName(const std::string& source) {
  return source.empty() ? "config" : Printable(source, 200);
}

}  // namespace

Config ConfigFromYaml(const std::string& yaml, const std::string& source,
                      const std::vector<std::string>& overrides) {
  std::vector<YAML::Node> documents;
  try {
    documents = config_internal::LoadYamlDocuments(yaml);
  } catch (const YAML::DeepRecursion& e) {
    throw std::invalid_argument(SourceName(source) + ": YAML nesting too deep at line " +
                                std::to_string(e.mark.line + 1) + ", column " +
                                std::to_string(e.mark.column + 1));
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(SourceName(source) + ": YAML syntax error at line " +
                                std::to_string(e.mark.line + 1) + ", column " +
                                std::to_string(e.mark.column + 1) + ": " +
                                Printable(e.msg, 200));
  }
  if (documents.size() > 1) {
    throw std::invalid_argument(SourceName(source) + ": expected one YAML document, got " +
                                std::to_string(documents.size()));
  }
  Config config;
  try {
    Loader loader(config);
    if (!documents.empty()) loader.ApplyDocument(documents[0], source);
    loader.ApplyOverrides(overrides);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(SourceName(source) + ": " + Printable(e.msg, 200));
  }
  config.Validate();
  return config;
}

Config WithOverrides(const Config& config, const std::vector<std::string>& overrides) {
  Config out = config;
  try {
    Loader(out).ApplyOverrides(overrides);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument("overrides: " + Printable(e.msg, 200));
  }
  out.Validate();
  return out;
}

}  // namespace uavrelay
