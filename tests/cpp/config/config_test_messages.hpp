// Messages of the Config tests (config_test.cpp, config_messages_test.cpp):
// what ConfigFromYaml says about YAML text, and DefaultConfig about one
// override.
#pragma once

#include <string>

#include "test_messages.hpp"
#include "uavrelay/config/config.hpp"

namespace uavrelay::testing_config {

inline std::string YamlError(const std::string& yaml) {
  return test::MessageOf([&] { ConfigFromYaml(yaml); });
}
inline std::string OverrideError(const std::string& o) {
  return test::MessageOf([&] { DefaultConfig({o}); });
}

}  // namespace uavrelay::testing_config
