// Td3Agent's checkpoints: Save / Load round trips (actions, updates and the
// next update identical), corrupt, truncated and foreign states, and states
// whose numbers no agent can hold.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "rl/random_batch.hpp"
#include "rl/td3_test_agent.hpp"
#include "test_messages.hpp"
#include "uavrelay/error.hpp"
#include "uavrelay/io/checksum.hpp"
#include "uavrelay/rl/td3.hpp"

namespace uavrelay::rl {
namespace {

using test::MessageOf;
using testing_td3::kShape;
using testing_td3::Tiny;

TEST(Td3Test, SaveLoadGivesIdenticalActionsAndUpdates) {
  AgentOptions o = Tiny("etd3");
  Td3Agent a(o, kShape);
  for (int i = 0; i < 3; ++i) a.Update(RandomBatch(8, kShape, 100 + i).view(true));
  a.EndEpisode();
  a.EndEpisode();
  std::string bytes;
  a.Save(&bytes);
  AgentOptions other = o;
  other.seed = 99;  // different initial networks and noise stream
  Td3Agent b(other, kShape);
  b.Load(bytes);
  for (NetworkRole role : {NetworkRole::kActor, NetworkRole::kCritics, NetworkRole::kActorTarget,
                           NetworkRole::kCriticTargets}) {
    EXPECT_EQ(a.Parameters(role), b.Parameters(role));
  }
  EXPECT_EQ(b.updates(), 3);
  EXPECT_EQ(b.actor_updates(), 1);
  EXPECT_EQ(b.episodes(), 2);
  EXPECT_DOUBLE_EQ(a.exploration_sigma(), b.exploration_sigma());
  const Batch s = RandomBatch(1, kShape, 7);
  std::mt19937_64 ra(5), rb(5);
  EXPECT_EQ(a.Act(s.maps.data(), s.vectors.data(), false, ra),
            b.Act(s.maps.data(), s.vectors.data(), false, rb));
  EXPECT_EQ(a.Act(s.maps.data(), s.vectors.data(), true, ra),
            b.Act(s.maps.data(), s.vectors.data(), true, rb));
  // The next update (target noise, Adam moments and step, delay phase) too.
  const Batch next = RandomBatch(8, kShape, 200);
  const UpdateStats ua = a.Update(next.view(true));
  const UpdateStats ub = b.Update(next.view(true));
  EXPECT_EQ(ua.critic_loss, ub.critic_loss);
  EXPECT_EQ(ua.targets, ub.targets);
  EXPECT_EQ(ua.actor_updated, ub.actor_updated);
  EXPECT_EQ(ua.actor_loss, ub.actor_loss);
  std::string after_a, after_b;
  a.Save(&after_a);
  b.Save(&after_b);
  EXPECT_EQ(after_a, after_b);
}

TEST(Td3Test, LoadRejectsCorruptTruncatedAndForeignStates) {
  Td3Agent a(Tiny(), kShape);
  std::string bytes;
  a.Save(&bytes);
  const auto before = a.Parameters(NetworkRole::kActor);
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x40;
  EXPECT_THROW(a.Load(flipped), Error);
  EXPECT_THROW(a.Load(bytes.substr(0, bytes.size() - 9)), Error);
  EXPECT_THROW(a.Load(""), Error);
  EXPECT_THROW(a.Load(std::string(4096, 'x')), Error);
  Td3Agent wider(Tiny(), ObservationShape{6, 6, 2, 2});
  try {
    wider.Load(bytes);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("does not match"), std::string::npos) << e.what();
  }
  EXPECT_EQ(a.Parameters(NetworkRole::kActor), before);
  EXPECT_NO_THROW(a.Load(bytes));
}

// A state whose checksum is right but whose numbers no agent can hold: a
// NaN weight would make every action NaN, a negative Adam second moment a
// NaN update. Load names the tensor and index and leaves the agent as it was.
TEST(Td3Test, LoadRejectsNonFiniteParametersAndNegativeSecondMoments) {
  Td3Agent a(Tiny(), kShape);
  std::string bytes;
  a.Save(&bytes);
  std::string body = bytes.substr(0, bytes.size() - 8);
  const std::vector<float> actor = a.Parameters(NetworkRole::kActor);
  const std::size_t tensor_bytes = 8 + sizeof(float) * actor.size();  // count + values
  const std::size_t at = body.find(std::string(reinterpret_cast<const char*>(actor.data()), 16));
  ASSERT_NE(at, std::string::npos);
  const std::size_t adam_v = at + 3 * tensor_bytes;  // actor, target, adam m, adam v
  const auto edited = [&](std::size_t offset, float value) {
    std::string b = body;
    std::memcpy(&b[offset], &value, sizeof value);
    return WithChecksum(b);
  };
  const std::string messages[] = {
      MessageOf<Error>([&] { a.Load(edited(at + 4, std::nanf(""))); }),
      MessageOf<Error>([&] { a.Load(edited(at, INFINITY)); }),
      MessageOf<Error>([&] { a.Load(edited(adam_v + 4 * 2, -1e-3f)); }),
  };
  EXPECT_NE(messages[0].find("actor[1] is nan, not a finite value"), std::string::npos)
      << messages[0];
  EXPECT_NE(messages[1].find("actor[0] is inf"), std::string::npos) << messages[1];
  EXPECT_NE(messages[2].find("actor_adam_v[2] is -0.00100000005, not a finite value >= 0"),
            std::string::npos)
      << messages[2];
  EXPECT_EQ(a.Parameters(NetworkRole::kActor), actor);
  // A negative first moment is a legal state.
  EXPECT_NO_THROW(a.Load(edited(at + 2 * tensor_bytes + 8, -1e-3f)));
}

// Found by fuzz_agent_state (corpus crash-actor-weight-overflows.bin): finite
// weights of 1e29 pass Load, but the forward pass overflows float32 and
// tanh(NaN) made a NaN action. Act now says so instead.
TEST(Td3Test, ActWithWeightsThatOverflowIsAnErrorNotANan) {
  Td3Agent a(Tiny(), kShape);
  std::vector<float> actor = a.Parameters(NetworkRole::kActor);
  for (float& w : actor) w = w < 0 ? -1e29f : 1e29f;
  a.SetParameters(NetworkRole::kActor, actor);
  const Batch s = RandomBatch(1, kShape, 7);
  std::mt19937_64 rng(1);
  const std::string message =
      MessageOf<Error>([&] { a.Act(s.maps.data(), s.vectors.data(), false, rng); });
  EXPECT_NE(message.find("overflow float32"), std::string::npos) << message;
}
}  // namespace
}  // namespace uavrelay::rl
