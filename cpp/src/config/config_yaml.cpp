// YAML -> Config: the document walker, the scalar readers and the
// overrides (config.hpp; key reference docs/config.md). A ConfigValue
// (a document or an override's value) is read as the node a YAML file with
// the same data gives (value_node.hpp), by the same walker.
//
// A mapping's keys are joined to its path with dots, so nested and dotted
// spellings are the same key ("env: {grid: {cells: 8}}" == "env.grid.cells:
// 8"). Merge keys ("<<: *base") apply first, explicit keys after them.
// Numbers must be plain YAML scalars: '5' (quoted) is a string, 1.0 is not
// an integer, .nan and .inf are numbers (rejected later by Validate).
#include <yaml-cpp/depthguard.h>

#include <set>
#include <stdexcept>

#include "config/config_fields.hpp"
#include "config/value_node.hpp"
#include "config/yaml_field.hpp"
#include "uavrelay/config/config.hpp"
#include "uavrelay/error.hpp"

namespace uavrelay {

namespace {

using config_internal::Entries;
using config_internal::ForEachField;
using config_internal::Origin;
using config_internal::Printable;
using config_internal::Value;

// Applies documents and overrides to a configuration, one layer at a time
// (config.hpp: the PCA selection rule works per layer).
class Loader {
 public:
  explicit Loader(Config& config) : config_(config) {}

  void ApplyDocument(const YAML::Node& root, const std::string& source) {
    layer_.clear();
    const Origin origin{source, ""};
    if (!root.IsNull() && !root.IsMap()) {
      const Value v{"", root, &origin, root.Mark()};
      throw std::invalid_argument((source.empty() ? "config" : Printable(source, 200)) +
                                  ": expected a mapping at the top level, got " + v.Describe());
    }
    Apply("", root, origin, root.Mark(), 0);
    EndLayer();
  }

  // The strings first, then the values, as one layer.
  void ApplyOverrides(const ConfigOverrides& overrides) {
    layer_.clear();
    for (const std::string& text : overrides.text()) ApplyOverride(text);
    for (const ConfigOverride& o : overrides.values()) ApplyOverride(o);
    EndLayer();
  }

 private:
  // A value override reads as the text "key=<value in flow YAML>" would.
  void ApplyOverride(const ConfigOverride& o) {
    const YAML::Node value = config_internal::ValueToNode(o.value, o.key);
    const std::string text = o.key + "=" + config_internal::FlowText(value);
    const std::string key = Trim(o.key);
    if (key.empty()) {
      throw std::invalid_argument("override '" + Printable(text, 200) +
                                  "': expected KEY=VALUE (empty key)");
    }
    Apply(key, value, Origin{"", text}, YAML::Mark::null_mark(), 0);
  }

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
      throw std::invalid_argument(quoted +
                                  ": cannot parse the value as YAML: " + Printable(e.msg, 200));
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
    const Value v{path, node, &origin, mark};
    if (depth > 32) v.Fail("nesting too deep (a merge key that includes itself?)");
    if (config_internal::IsField(path)) {
      ForEachField(
          [&](const char* field_path, auto&& field) {
            if (path == field_path) config_internal::Read(v, field);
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
    if (!config_internal::IsSection(path))
      v.Fail("unknown key" + config_internal::Suggestion(path));
    if (node.IsNull()) return;  // an empty section
    if (!node.IsMap()) v.Fail("expected a mapping, got " + v.Describe());
    const std::string prefix = path.empty() ? "" : path + ".";
    // Merge keys first, so explicit keys win; in a list of merged mappings
    // the first wins, so apply them last to first.
    const std::vector<config_internal::Entry> entries = Entries(v);
    for (const auto& [name, plain, child] : entries) {
      if (name != "<<" || !plain) continue;
      const Value merge{prefix + "<<", child.node, &origin, child.mark};
      if (child.node.IsMap()) {
        Apply(path, child.node, origin, child.mark, depth + 1);
      } else if (child.node.IsSequence()) {
        for (std::size_t i = child.node.size(); i-- > 0;) {
          if (!child.node[i].IsMap()) merge.Fail("expected mappings to merge");
          Apply(path, child.node[i], origin, child.mark, depth + 1);
        }
      } else {
        merge.Fail("expected a mapping or a sequence of mappings to merge, got " +
                   merge.Describe());
      }
    }
    for (const auto& [name, plain, child] : entries) {
      if (name == "<<" && plain) continue;
      Apply(child.path, child.node, origin, child.mark, depth + 1);
    }
  }

  // path is the section itself (replace it) or a dotted path inside it.
  void SetExtra(const std::string& section, const std::string& path, const Value& v) {
    config_internal::CheckSectionSize(v.node, path);
    if (section == "agent") config_internal::CheckAgentValue(v);
    if (section == "train") config_internal::CheckTrainValue(v);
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
                                    ", cannot set " + path + v.origin->Where(v.mark));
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
    const bool chose =
        (named_n && p.n_components) || (named_f && p.fraction) || (named_v && p.variance);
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
                      const ConfigOverrides& overrides) {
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
                                std::to_string(e.mark.column + 1) + ": " + Printable(e.msg, 200));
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

Config ConfigFromValue(const ConfigValue& value, const ConfigOverrides& overrides) {
  Config config;
  try {
    Loader loader(config);
    loader.ApplyDocument(config_internal::ValueToNode(value, ""), "");
    loader.ApplyOverrides(overrides);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument("config: " + Printable(e.msg, 200));
  }
  config.Validate();
  return config;
}

Config WithOverrides(const Config& config, const ConfigOverrides& overrides) {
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
