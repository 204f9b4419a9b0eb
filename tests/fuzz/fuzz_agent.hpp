// The agent of the agent-state harness (fuzz_agent_state.cpp) and of its
// seed corpus (make_fuzz_corpus.cpp): a small E-TD3 on 6 x 5 maps, so that
// a state is a few kilobytes and every input loads in microseconds.
#pragma once

#include "uavrelay/config/agent_options.hpp"
#include "uavrelay/rl/td3.hpp"

namespace uavrelay::fuzz {

inline AgentOptions FuzzAgentOptions() {
  AgentOptions o = DefaultsFor("etd3");
  o.conv_channels = {2, 3, 2};
  o.dense = {5, 4};
  o.batch_size = 4;
  o.replay_capacity = 16;
  o.seed = 7;
  return o;
}

inline const rl::ObservationShape kFuzzAgentShape{6, 5, 2, 2};

}  // namespace uavrelay::fuzz
