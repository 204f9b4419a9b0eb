// libFuzzer harness: the agent state inside a checkpoint, Td3Agent::Load
// (uavrelay/rl/td3.hpp), for the agent of fuzz_agent.hpp. Input: the state
// without its checksum, which the harness appends (fuzz_common.hpp).
// Documented failure: uavrelay::Error, after which the agent is unchanged.
// A state that loads acts in [-1, 1] or, when its finite weights overflow
// float32 on the way, throws uavrelay::Error (Act); saving it and loading
// that again reproduces the saved bytes (the saved form is canonical).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "fuzz_agent.hpp"
#include "fuzz_common.hpp"
#include "uavrelay/error.hpp"

namespace {

using uavrelay::rl::Td3Agent;

[[noreturn]] void Finding(const char* what) {
  std::fprintf(stderr, "agent state: %s\n", what);
  std::abort();
}

std::string Saved(const Td3Agent& agent) {
  std::string bytes;
  agent.Save(&bytes);
  return bytes;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using uavrelay::fuzz::FuzzAgentOptions;
  using uavrelay::fuzz::kFuzzAgentShape;
  static Td3Agent agent(FuzzAgentOptions(), kFuzzAgentShape);
  static const std::string initial = Saved(agent);
  const std::string bytes = uavrelay::fuzz::WithChecksum(data, size);
  try {
    agent.Load(bytes);
  } catch (const uavrelay::Error&) {
    if (Saved(agent) != initial) Finding("a failed Load changed the agent");
    return 0;
  }
  const std::vector<float> map(kFuzzAgentShape.map_rows * kFuzzAgentShape.map_cols, 0.5f);
  const std::vector<float> vec(kFuzzAgentShape.vector_size, 0.5f);
  std::mt19937_64 rng(1);
  for (bool explore : {false, true}) {
    std::vector<float> action;
    try {
      action = agent.Act(map.data(), vec.data(), explore, rng);
    } catch (const uavrelay::Error&) {
      continue;  // finite weights whose products overflow float32: documented
    }
    for (float a : action) {
      if (!std::isfinite(a) || a < -1.0f || a > 1.0f) Finding("an action outside [-1, 1]");
    }
  }
  const std::string once = Saved(agent);
  Td3Agent other(FuzzAgentOptions(), kFuzzAgentShape);
  other.Load(once);
  if (Saved(other) != once) Finding("save, load, save changed the bytes");
  agent.Load(initial);  // the next input starts from the same agent
  return 0;
}
