// libFuzzer harness: the YAML configuration loader (config.hpp) from text.
// Any input must either parse into a valid Config or throw a documented
// exception (uavrelay::Error, std::invalid_argument, std::out_of_range);
// a parsed Config must survive ConfigToYaml -> ConfigFromYaml and
// ConfigToValue -> ConfigFromValue unchanged (the round trips config.hpp
// promises).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "uavrelay/config/config.hpp"
#include "uavrelay/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  uavrelay::Config config;
  try {
    config = uavrelay::ConfigFromYaml(text, "fuzz.yaml");
  } catch (const uavrelay::Error&) {
    return 0;
  } catch (const std::invalid_argument&) {
    return 0;
  } catch (const std::out_of_range&) {
    return 0;
  }
  const std::string emitted = uavrelay::ConfigToYaml(config);
  uavrelay::Config again;
  try {
    again = uavrelay::ConfigFromYaml(emitted, "emitted.yaml");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "round trip: the emitted YAML does not load: %s\n%s\n", e.what(),
                 emitted.c_str());
    std::abort();
  }
  if (again != config) {
    std::fprintf(stderr, "round trip: the reloaded Config differs\n%s\n", emitted.c_str());
    std::abort();
  }
  try {
    again = uavrelay::ConfigFromValue(uavrelay::ConfigToValue(config));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "round trip: the value does not load: %s\n%s\n", e.what(),
                 emitted.c_str());
    std::abort();
  }
  if (again != config) {
    std::fprintf(stderr, "round trip: the Config from its value differs\n%s\n", emitted.c_str());
    std::abort();
  }
  return 0;
}
