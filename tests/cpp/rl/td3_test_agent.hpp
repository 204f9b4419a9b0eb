// The small agent of the Td3Agent tests (td3_update_test.cpp,
// td3_io_test.cpp, td3_runtime_test.cpp): narrow networks, batch 8, seed 3
// and no pre-activation penalty (Fujimoto's actor loss, as the references
// compute), on 6 x 5 maps with 2 vector entries and 2 actions.
#pragma once

#include <string>

#include "uavrelay/rl/td3.hpp"

namespace uavrelay::rl::testing_td3 {

inline AgentOptions Tiny(const std::string& algorithm = "td3") {
  AgentOptions o = DefaultsFor(algorithm);
  o.conv_channels = {2, 3, 2};
  o.dense = {5, 4};
  o.batch_size = 8;
  o.replay_capacity = 100;
  o.seed = 3;
  o.preactivation_penalty = 0.0;  // Fujimoto's actor loss, as the references compute
  return o;
}

inline const ObservationShape kShape{6, 5, 2, 2};

}  // namespace uavrelay::rl::testing_td3
