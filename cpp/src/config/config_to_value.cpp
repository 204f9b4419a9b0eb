// Config -> ConfigValue (ConfigToValue, config.hpp): a visitor over the
// field list (ForEachField) that nests each dotted key path as the YAML
// does, then the extra sections parsed into values.
#include <algorithm>
#include <string>
#include <vector>

#include "config/config_fields.hpp"
#include "config/field_value.hpp"
#include "config/value_node.hpp"
#include "uavrelay/config/config.hpp"

namespace uavrelay {

ConfigValue ConfigToValue(const Config& config) {
  ConfigValue root = ConfigValue::Map();
  config_internal::ForEachField(
      [&](const char* path_chars, const auto& field) {
        const std::string path = path_chars;
        ConfigValue* node = &root;
        std::size_t begin = 0;
        for (std::size_t dot = path.find('.'); dot != std::string::npos;
             begin = dot + 1, dot = path.find('.', begin)) {
          node = &(*node)[path.substr(begin, dot - begin)];
        }
        (*node)[path.substr(begin)] = config_internal::FieldValue(field);
      },
      config);
  // In the order ConfigToYaml writes them.
  for (const std::string& name : config_internal::ExtraSectionOrder(config)) {
    const auto it = config.extra_sections.find(name);
    if (it == config.extra_sections.end()) continue;
    root[name] = config_internal::NodeToValue(config_internal::ParseSectionText(name, it->second));
  }
  return root;
}

}  // namespace uavrelay
