// Internal to the configuration: the ConfigValue of one typed field, for
// the visitors over the field lists (ConfigToValue over ForEachField,
// AgentOptionsToValue over ForEachAgentField, TrainOptionsToValue over the
// train fields). A value is what ConfigToYaml writes for the field, read by
// a YAML reader: unset optionals are null, raster paths strings ("" when
// unset), lists of numbers lists.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "config/config_fields.hpp"
#include "uavrelay/config/config_value.hpp"

namespace uavrelay::config_internal {

template <typename T>
ConfigValue FieldValue(const T& v) {
  return ConfigValue(v);
}

template <typename S>
ConfigValue FieldValue(NullableString<S> v) {
  return ConfigValue(std::string(v.value));
}

template <typename T>
ConfigValue FieldValue(const std::vector<T>& v) {
  ConfigValue::List list;
  for (const T& x : v) list.push_back(FieldValue(x));
  return list;
}

template <typename T, std::size_t N>
ConfigValue FieldValue(const std::array<T, N>& v) {
  ConfigValue::List list;
  for (const T& x : v) list.push_back(FieldValue(x));
  return list;
}

template <typename T>
ConfigValue FieldValue(const std::optional<T>& v) {
  return v ? FieldValue(*v) : ConfigValue();
}

}  // namespace uavrelay::config_internal
