// Internal to the configuration: ConfigValue (config_value.hpp) <-> the
// yaml-cpp nodes the one YAML reader takes (yaml_field.hpp), so a value from
// Python follows every rule and message of YAML text.
//
// ValueToNode builds the node a YAML reader would give for the value
// written by a writer that quotes what could be read as another type:
// numbers, bools and strings that read as strings are plain scalars
// (tag "?"), strings that a YAML 1.1 or 1.2 reader would take for a number,
// bool or null ("5", "1e5", "yes", "~", "") are quoted ones (tag "!"), so
// `{"env.users.count": "5"}` fails as "got the string '5'" and
// `{"env.terrain.dem_path": "123"}` stays a string. Doubles are written as
// FormatYamlDouble spells them (shortest round-trip digits), so they read
// back to the same bits.
//
// NodeToValue reads a node as a YAML 1.1 reader (PyYAML's safe_load) reads
// the canonical text of that node (SectionText): plain scalars resolve to
// null, bools, integers and floats, everything else to strings.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>

#include "uavrelay/config/config_value.hpp"

namespace uavrelay::config_internal {

// Throws std::invalid_argument "<path>: nested deeper than 100 levels"
// (kMaxConfigValueDepth); path is the value's key path, "" for a whole
// configuration.
YAML::Node ValueToNode(const ConfigValue& value, const std::string& path);
ConfigValue NodeToValue(const YAML::Node& node);

// The value as one line of YAML flow text ("64", "[1, 2]", "{count: 3}",
// "\"5\""), for messages ("in override 'env.users.count=\"5\"'").
std::string FlowText(const YAML::Node& node);

// Whether a plain scalar s would not read as a string in YAML 1.1 or 1.2:
// empty, a number (.inf and .nan included), a bool (y, yes, on, ...) or
// null (~, null).
bool ReadsAsNonString(const std::string& s);

}  // namespace uavrelay::config_internal
