// Map channels in the networks (networks.hpp, td3.hpp ObservationShape):
// maps of C channels stacked along the rows, (C * H, W), reach the first
// convolution as C input channels. No LibTorch here.
#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "uavrelay/config/agent_options.hpp"
#include "uavrelay/rl/td3.hpp"

namespace uavrelay::rl {
namespace {

constexpr int kH = 8, kW = 6, kVector = 4, kAction = 3;

AgentOptions Small() {
  AgentOptions o = DefaultsFor("td3");
  o.conv_channels = {4, 4, 4};
  o.dense = {16, 16};
  o.batch_size = 4;
  o.replay_capacity = 10;
  o.seed = 5;
  return o;
}

std::vector<float> Ramp(std::size_t n, float scale) {
  std::vector<float> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = scale * static_cast<float>((i * 7) % 11) / 11.0f;
  return v;
}

TEST(MapChannelsTest, FirstConvolutionTakesTheChannels) {
  const Td3Agent two(Small(), ObservationShape{2 * kH, kW, kVector, kAction, 2});
  const Td3Agent one(Small(), ObservationShape{kH, kW, kVector, kAction});
  const std::vector<ParameterInfo> layout = two.ParameterLayout(NetworkRole::kActor);
  ASSERT_EQ(layout[0].name, "conv0.weight");
  EXPECT_EQ(layout[0].shape, (std::vector<std::int64_t>{4, 2, 4, 4}));
  EXPECT_EQ(one.ParameterLayout(NetworkRole::kActor)[0].shape,
            (std::vector<std::int64_t>{4, 1, 4, 4}));
  // Per-channel geometry: the same H x W image as one channel, so the
  // layers after the first convolution have the same shapes.
  const auto later = [](const Td3Agent& a) {
    std::vector<std::vector<std::int64_t>> s;
    for (const ParameterInfo& p : a.ParameterLayout(NetworkRole::kCritics)) {
      if (p.name.find("conv0") == std::string::npos) s.push_back(p.shape);
    }
    return s;
  };
  EXPECT_EQ(later(two), later(one));
  EXPECT_NE(two.Describe().find("2 channels"), std::string::npos) << two.Describe();
}

TEST(MapChannelsTest, TheNetworksSeeTheSecondChannel) {
  Td3Agent agent(Small(), ObservationShape{2 * kH, kW, kVector, kAction, 2});
  const std::vector<float> vector = Ramp(kVector, 1.0f);
  std::vector<float> map = Ramp(2 * kH * kW, 1.0f);
  const std::vector<float> base = agent.ActorOutput(map.data(), vector.data(), 1, false);
  const std::vector<float> action = {0.1f, -0.2f, 0.3f};
  const std::vector<float> q = agent.QValues(map.data(), vector.data(), action.data(), 1, 0, false);
  // Only channel 2 (rows kH .. 2 kH - 1) changes.
  for (int i = kH * kW; i < 2 * kH * kW; ++i) map[i] = 1.0f - map[i];
  const std::vector<float> changed = agent.ActorOutput(map.data(), vector.data(), 1, false);
  EXPECT_NE(changed, base);
  EXPECT_NE(agent.QValues(map.data(), vector.data(), action.data(), 1, 0, false), q);
  // Batched actions of two observations equal the single ones, row by row.
  std::vector<float> two_maps = Ramp(2 * kH * kW, 1.0f);
  two_maps.insert(two_maps.end(), map.begin(), map.end());
  std::vector<float> two_vectors = vector;
  two_vectors.insert(two_vectors.end(), vector.begin(), vector.end());
  std::vector<float> batched(2 * kAction);
  std::mt19937_64 rng(1);
  agent.ActBatch(two_maps.data(), two_vectors.data(), 2, false, rng, batched.data());
  EXPECT_EQ(std::vector<float>(batched.begin(), batched.begin() + kAction), base);
  EXPECT_EQ(std::vector<float>(batched.begin() + kAction, batched.end()), changed);
}

TEST(MapChannelsTest, BatchedExplorationDrawsEachRowsOwnNoise) {
  Td3Agent agent(Small(), ObservationShape{kH, kW, kVector, kAction});
  const std::vector<float> map = Ramp(kH * kW, 1.0f), vector = Ramp(kVector, 1.0f);
  std::vector<float> maps = map, vectors = vector;
  maps.insert(maps.end(), map.begin(), map.end());
  vectors.insert(vectors.end(), vector.begin(), vector.end());
  std::vector<float> batched(2 * kAction);
  std::mt19937_64 rng_batch(9), rng_single(9);
  agent.ActBatch(maps.data(), vectors.data(), 2, true, rng_batch, batched.data());
  // Two Act calls on one stream draw the same numbers, row 0 first.
  const std::vector<float> first = agent.Act(map.data(), vector.data(), true, rng_single);
  const std::vector<float> second = agent.Act(map.data(), vector.data(), true, rng_single);
  EXPECT_EQ(std::vector<float>(batched.begin(), batched.begin() + kAction), first);
  EXPECT_EQ(std::vector<float>(batched.begin() + kAction, batched.end()), second);
  EXPECT_NE(first, second);  // the same observation, independent noise
}

TEST(MapChannelsTest, RowsMustHoldWholeChannels) {
  try {
    Td3Agent bad(Small(), ObservationShape{2 * kH + 1, kW, kVector, kAction, 2});
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "shape.map_rows: must be a multiple of shape.map_channels (2), got 17");
  }
  EXPECT_THROW(Td3Agent(Small(), ObservationShape{kH, kW, kVector, kAction, 0}),
               std::invalid_argument);
}

}  // namespace
}  // namespace uavrelay::rl

namespace uavrelay::rl {
namespace {

// agent.conv_channels = [] (with kernels and strides []): a dense network on
// the vector; the map is not an input, so changing it changes nothing.
TEST(NoConvolutionTest, TheMapIsNotAnInput) {
  AgentOptions o = DefaultsFor("td3");
  o.conv_channels = {};
  o.conv_kernels = {};
  o.conv_strides = {};
  o.dense = {16, 16};
  o.batch_size = 4;
  o.replay_capacity = 10;
  o.Validate();
  Td3Agent agent(o, ObservationShape{6, 6, 5, 3});
  const std::vector<ParameterInfo> layout = agent.ParameterLayout(NetworkRole::kActor);
  ASSERT_EQ(layout[0].name, "dense0.weight");
  EXPECT_EQ(layout[0].shape, (std::vector<std::int64_t>{16, 5}));
  std::vector<float> map(36, 0.25f), vector = {0.1f, 0.2f, 0.3f, 0.4f, 0.5f};
  const std::vector<float> a = agent.ActorOutput(map.data(), vector.data(), 1, false);
  map.assign(36, 0.75f);
  EXPECT_EQ(agent.ActorOutput(map.data(), vector.data(), 1, false), a);
  vector[0] = 0.9f;
  EXPECT_NE(agent.ActorOutput(map.data(), vector.data(), 1, false), a);
  o.conv_kernels = {4};
  EXPECT_THROW(o.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace uavrelay::rl
