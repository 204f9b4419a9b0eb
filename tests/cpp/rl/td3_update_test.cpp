// Td3Agent's update: checked against a plain C++ re-implementation of the
// networks (the layout documented in cpp/src/rl/networks.hpp) and values
// worked out by hand; target smoothing, clipped double-Q, policy delay,
// Polyak, the pre-activation penalty, Huber / MSE, importance weights, and a
// small learning problem. No LibTorch here (tests/cpp/rl/networks_test.cpp
// compares with torch::nn).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "rl/random_batch.hpp"
#include "rl/td3_test_agent.hpp"
#include "uavrelay/rl/td3.hpp"

namespace uavrelay::rl {
namespace {

using testing_td3::kShape;
using testing_td3::Tiny;

// ---- a reference forward pass, one sample at a time, in double -------------

double Leaky(double x, double slope) { return x > 0 ? x : x * slope; }

// params: a network's parameters starting at `base` (layout of networks.hpp).
std::vector<double> RefForward(const std::vector<float>& params, std::int64_t base,
                               const AgentOptions& o, const ObservationShape& s, bool critic,
                               const float* map, const float* vec, const float* act) {
  std::int64_t off = base;
  int h = s.map_rows, w = s.map_cols, c = 1;
  std::vector<double> x(map, map + h * w);  // (c, h, w), LibTorch's layout
  for (std::size_t i = 0; i < o.conv_channels.size(); ++i) {
    const int k = o.conv_kernels[i], st = o.conv_strides[i], co = o.conv_channels[i];
    const int ph = h < k ? (k - h + 1) / 2 : 0, pw = w < k ? (k - w + 1) / 2 : 0;
    const int oh = (h + 2 * ph - k) / st + 1, ow = (w + 2 * pw - k) / st + 1;
    const float* wt = params.data() + off;
    const float* b = wt + std::int64_t{co} * k * k * c;
    off += std::int64_t{co} * k * k * c + co;
    std::vector<double> y(std::size_t(oh) * ow * co);
    for (int yh = 0; yh < oh; ++yh) {
      for (int yw = 0; yw < ow; ++yw) {
        for (int o2 = 0; o2 < co; ++o2) {
          double sum = b[o2];
          for (int kh = 0; kh < k; ++kh) {
            for (int kw = 0; kw < k; ++kw) {
              const int ih = yh * st - ph + kh, iw = yw * st - pw + kw;
              if (ih < 0 || ih >= h || iw < 0 || iw >= w) continue;
              for (int ci = 0; ci < c; ++ci) {
                sum += double(wt[((std::int64_t{o2} * c + ci) * k + kh) * k + kw]) *
                       x[(std::size_t(ci) * h + ih) * w + iw];
              }
            }
          }
          y[(std::size_t(o2) * oh + yh) * ow + yw] = Leaky(sum, o.leaky_slope);
        }
      }
    }
    x = std::move(y);
    h = oh;
    w = ow;
    c = co;
  }
  for (int i = 0; i < s.vector_size; ++i) x.push_back(vec[i]);
  if (critic) {
    for (int i = 0; i < s.action_size; ++i) x.push_back(act[i]);
  }
  std::vector<int> widths = o.dense;
  widths.push_back(critic ? 1 : s.action_size);
  for (std::size_t j = 0; j < widths.size(); ++j) {
    const int out = widths[j], in = static_cast<int>(x.size());
    const float* wt = params.data() + off;
    const float* b = wt + std::int64_t{out} * in;
    off += std::int64_t{out} * in + out;
    std::vector<double> y(out);
    for (int r = 0; r < out; ++r) {
      double sum = b[r];
      for (int q = 0; q < in; ++q) sum += double(wt[std::int64_t{r} * in + q]) * x[q];
      const bool last = j + 1 == widths.size();
      y[r] = last ? (critic ? sum : std::tanh(sum)) : Leaky(sum, o.leaky_slope);
    }
    x = std::move(y);
  }
  return x;
}
// ---- helpers ------------------------------------------------------------------

std::int64_t Offset(const Td3Agent& agent, NetworkRole role, const std::string& name) {
  for (const auto& p : agent.ParameterLayout(role)) {
    if (p.name == name) return p.offset;
  }
  ADD_FAILURE() << "no parameter " << name;
  return 0;
}

std::int64_t CriticSize(const Td3Agent& agent) {
  return static_cast<std::int64_t>(agent.Parameters(NetworkRole::kCritics).size()) / 2;
}

// y_i by hand for target action a' (given per sample).
double RefTarget(const Td3Agent& agent, const Batch& b, int i, const std::vector<double>& a_next) {
  const AgentOptions& o = agent.options();
  const ObservationShape& s = agent.shape();
  const std::vector<float> targets = agent.Parameters(NetworkRole::kCriticTargets);
  std::vector<float> a(a_next.begin(), a_next.end());
  const double q1 =
      RefForward(targets, 0, o, s, true, b.map(i, s, true), b.vec(i, s, true), a.data())[0];
  const double q2 = RefForward(targets, CriticSize(agent), o, s, true, b.map(i, s, true),
                               b.vec(i, s, true), a.data())[0];
  return b.rewards[i] + o.gamma * (1.0 - b.dones[i]) * std::min(q1, q2);
}

std::vector<double> RefTargetAction(const Td3Agent& agent, const Batch& b, int i) {
  const ObservationShape& s = agent.shape();
  return RefForward(agent.Parameters(NetworkRole::kActorTarget), 0, agent.options(), s, false,
                    b.map(i, s, true), b.vec(i, s, true), nullptr);
}
// ---- the TD3 target ----------------------------------------------------------

TEST(Td3Test, TargetEqualsHandComputation) {
  AgentOptions o = Tiny();
  o.policy_noise = 0.0;  // a' = pi'(s')
  o.gamma = 0.9;
  Td3Agent agent(o, kShape);
  const Batch b = RandomBatch(8, kShape, 11);
  // The reference reproduces the agent's own networks first.
  const std::vector<float> actor = agent.Parameters(NetworkRole::kActor);
  const std::vector<float> out = agent.ActorOutput(b.maps.data(), b.vectors.data(), 8, false);
  const std::vector<float> critics = agent.Parameters(NetworkRole::kCritics);
  const std::vector<float> q2 = agent.QValues(b.maps.data(), b.vectors.data(), b.actions.data(), 8,
                                              /*critic=*/1, /*target=*/false);
  std::vector<double> expected_q1(8), expected_y(8);
  for (int i = 0; i < 8; ++i) {
    const auto a =
        RefForward(actor, 0, o, kShape, false, b.map(i, kShape), b.vec(i, kShape), nullptr);
    EXPECT_NEAR(out[2 * i], a[0], 1e-5);
    EXPECT_NEAR(out[2 * i + 1], a[1], 1e-5);
    EXPECT_NEAR(q2[i],
                RefForward(critics, CriticSize(agent), o, kShape, true, b.map(i, kShape),
                           b.vec(i, kShape), &b.actions[2 * i])[0],
                1e-5);
    expected_q1[i] = RefForward(critics, 0, o, kShape, true, b.map(i, kShape), b.vec(i, kShape),
                                &b.actions[2 * i])[0];
    expected_y[i] = RefTarget(agent, b, i, RefTargetAction(agent, b, i));
  }
  const UpdateStats stats = agent.Update(b.view());
  double mean_q = 0.0;
  for (int i = 0; i < 8; ++i) {
    EXPECT_NEAR(stats.targets[i], expected_y[i], 1e-5) << i;
    EXPECT_NEAR(stats.td_errors[i], std::abs(expected_q1[i] - expected_y[i]), 1e-5) << i;
    mean_q += expected_q1[i] / 8;
  }
  EXPECT_NEAR(stats.mean_q, mean_q, 1e-5);
  // Terminal samples (every third) do not bootstrap.
  EXPECT_FLOAT_EQ(stats.targets[0], b.rewards[0]);
  EXPECT_FLOAT_EQ(stats.targets[3], b.rewards[3]);
}

TEST(Td3Test, ClippedDoubleQTakesTheMinimum) {
  AgentOptions o = Tiny();
  o.policy_noise = 0.0;
  for (const float shift : {10.0f, -10.0f}) {
    Td3Agent agent(o, kShape);
    std::vector<float> t = agent.Parameters(NetworkRole::kCriticTargets);
    t[Offset(agent, NetworkRole::kCriticTargets, "q2.out.bias")] += shift;
    agent.SetParameters(NetworkRole::kCriticTargets, t);
    const Batch b = RandomBatch(8, kShape, 5);
    const UpdateStats stats = agent.Update(b.view());
    for (int i = 0; i < 8; ++i) {
      if (b.dones[i] != 0.0f) continue;
      std::vector<double> a_d = RefTargetAction(agent, b, i);
      std::vector<float> a(a_d.begin(), a_d.end());
      const double q1 = RefForward(t, 0, o, kShape, true, b.map(i, kShape, true),
                                   b.vec(i, kShape, true), a.data())[0];
      const double q2 = RefForward(t, CriticSize(agent), o, kShape, true, b.map(i, kShape, true),
                                   b.vec(i, kShape, true), a.data())[0];
      ASSERT_GT(std::abs(q1 - q2), 5.0);
      const double chosen = shift > 0 ? q1 : q2;  // the smaller one
      EXPECT_NEAR(stats.targets[i], b.rewards[i] + o.gamma * chosen, 1e-4) << shift;
    }
  }
}

TEST(Td3Test, TargetPolicySmoothingIsClippedThenTheActionToo) {
  AgentOptions o = Tiny();
  o.policy_noise = 1e4;  // |noise| > noise_clip for practically every draw
  o.noise_clip = 0.3;
  const ObservationShape shape{6, 5, 2, 1};
  Td3Agent agent(o, shape);
  // Push pi'(s') close to 1, so +0.3 must be clipped back to 1.
  std::vector<float> actor = agent.Parameters(NetworkRole::kActorTarget);
  actor[Offset(agent, NetworkRole::kActorTarget, "out.bias")] = 2.5f;
  agent.SetParameters(NetworkRole::kActorTarget, actor);
  const Batch b = RandomBatch(16, shape, 9);
  const UpdateStats stats = agent.Update(b.view());
  int up = 0, down = 0;
  for (int i = 0; i < 16; ++i) {
    const double pi = RefTargetAction(agent, b, i)[0];
    ASSERT_GT(pi + 0.3, 1.0);
    const double y_up = RefTarget(agent, b, i, {1.0});  // clip(pi + 0.3, -1, 1)
    const double y_down = RefTarget(agent, b, i, {pi - 0.3});
    if (b.dones[i] != 0.0f) continue;
    ASSERT_GT(std::abs(y_up - y_down), 1e-4);
    if (std::abs(stats.targets[i] - y_up) < 1e-5) {
      ++up;
    } else {
      EXPECT_NEAR(stats.targets[i], y_down, 1e-5) << i;
      ++down;
    }
  }
  EXPECT_GT(up, 0);
  EXPECT_GT(down, 0);
}

// ---- delayed actor and Polyak --------------------------------------------------

TEST(Td3Test, ActorAndTargetsUpdateEveryPolicyDelayCalls) {
  AgentOptions o = Tiny();
  o.policy_delay = 3;
  o.tau = 0.25;
  Td3Agent agent(o, kShape);
  const auto actor0 = agent.Parameters(NetworkRole::kActor);
  const auto actor_t0 = agent.Parameters(NetworkRole::kActorTarget);
  const auto critic_t0 = agent.Parameters(NetworkRole::kCriticTargets);
  for (int call = 1; call <= 2; ++call) {
    const auto critics_before = agent.Parameters(NetworkRole::kCritics);
    const UpdateStats s = agent.Update(RandomBatch(8, kShape, call).view());
    EXPECT_FALSE(s.actor_updated);
    EXPECT_TRUE(std::isnan(s.actor_loss));
    EXPECT_NE(agent.Parameters(NetworkRole::kCritics), critics_before);
    EXPECT_EQ(agent.Parameters(NetworkRole::kActor), actor0);
    EXPECT_EQ(agent.Parameters(NetworkRole::kActorTarget), actor_t0);
    EXPECT_EQ(agent.Parameters(NetworkRole::kCriticTargets), critic_t0);
  }
  const UpdateStats s = agent.Update(RandomBatch(8, kShape, 3).view());
  EXPECT_TRUE(s.actor_updated);
  EXPECT_TRUE(std::isfinite(s.actor_loss));
  EXPECT_EQ(agent.updates(), 3);
  EXPECT_EQ(agent.actor_updates(), 1);
  const auto actor1 = agent.Parameters(NetworkRole::kActor);
  EXPECT_NE(actor1, actor0);
  // theta' = tau theta + (1 - tau) theta', with the new online parameters.
  const float tau = 0.25f;
  const auto actor_t1 = agent.Parameters(NetworkRole::kActorTarget);
  for (std::size_t i = 0; i < actor1.size(); ++i) {
    ASSERT_FLOAT_EQ(actor_t1[i], tau * actor1[i] + (1.0f - tau) * actor_t0[i]) << i;
  }
  const auto critics1 = agent.Parameters(NetworkRole::kCritics);
  const auto critic_t1 = agent.Parameters(NetworkRole::kCriticTargets);
  for (std::size_t i = 0; i < critics1.size(); ++i) {
    ASSERT_FLOAT_EQ(critic_t1[i], tau * critics1[i] + (1.0f - tau) * critic_t0[i]) << i;
  }
}

TEST(Td3Test, ActorLossIsMinusMeanQ1OfThePolicy) {
  AgentOptions o = Tiny();
  o.policy_delay = 1;
  Td3Agent agent(o, kShape);
  const Batch b = RandomBatch(8, kShape, 21);
  const auto actor0 = agent.Parameters(NetworkRole::kActor);
  const UpdateStats s = agent.Update(b.view());
  ASSERT_TRUE(s.actor_updated);
  // The critics after the step are the ones the actor loss used; their
  // targets moved since, but the online critics did not.
  const auto critics = agent.Parameters(NetworkRole::kCritics);
  double mean = 0.0;
  for (int i = 0; i < 8; ++i) {
    const auto a =
        RefForward(actor0, 0, o, kShape, false, b.map(i, kShape), b.vec(i, kShape), nullptr);
    std::vector<float> af(a.begin(), a.end());
    mean +=
        RefForward(critics, 0, o, kShape, true, b.map(i, kShape), b.vec(i, kShape), af.data())[0] /
        8;
  }
  EXPECT_NEAR(s.actor_loss, -mean, 1e-5);
}

TEST(Td3Test, PreactivationPenaltyAddsToTheActorLossAndPullsBackFromSaturation) {
  AgentOptions o = Tiny();
  o.policy_delay = 1;
  o.preactivation_penalty = 0.5;
  o.actor_lr = 1e-2;
  Td3Agent agent(o, kShape);
  // Critics that ignore the action (every weight 0): only the penalty moves the actor.
  for (NetworkRole role : {NetworkRole::kCritics, NetworkRole::kCriticTargets}) {
    std::vector<float> p(agent.Parameters(role).size(), 0.0f);
    p[Offset(agent, role, "q1.out.bias")] = 2.0f;
    p[Offset(agent, role, "q2.out.bias")] = 2.0f;
    agent.SetParameters(role, p);
  }
  // An actor pushed towards saturation: a large output bias.
  std::vector<float> actor = agent.Parameters(NetworkRole::kActor);
  actor[Offset(agent, NetworkRole::kActor, "out.bias")] = 3.0f;
  agent.SetParameters(NetworkRole::kActor, actor);
  const Batch b = RandomBatch(8, kShape, 5);
  auto mean_u2 = [&](const std::vector<float>& params) {
    double sum = 0.0;
    for (int i = 0; i < 8; ++i) {
      for (double a :
           RefForward(params, 0, o, kShape, false, b.map(i, kShape), b.vec(i, kShape), nullptr)) {
        sum += std::atanh(a) * std::atanh(a);
      }
    }
    return sum / (8 * kShape.action_size);
  };
  const double before = mean_u2(actor);
  const UpdateStats s = agent.Update(b.view());
  ASSERT_TRUE(s.actor_updated);
  // The actor loss uses the critics after this update's step (Q1 = its bias).
  const double q1 =
      agent.Parameters(NetworkRole::kCritics)[Offset(agent, NetworkRole::kCritics, "q1.out.bias")];
  EXPECT_NEAR(s.actor_loss, -q1 + 0.5 * before, 1e-5);
  EXPECT_LT(mean_u2(agent.Parameters(NetworkRole::kActor)), before);
  // Without the penalty the same step leaves the actor where it was.
  o.preactivation_penalty = 0.0;
  Td3Agent plain(o, kShape);
  for (NetworkRole role : {NetworkRole::kCritics, NetworkRole::kCriticTargets}) {
    plain.SetParameters(role, agent.Parameters(role));
  }
  plain.SetParameters(NetworkRole::kActor, actor);
  plain.Update(b.view());
  EXPECT_EQ(plain.Parameters(NetworkRole::kActor), actor);
}

// ---- critic losses ---------------------------------------------------------------

// Critics that output constants: every weight 0, out.bias = c (so Q1 = 0.5,
// Q2 = -0.25, Q1' = 1, Q2' = 2; y = r + 0.5 * min = r + 0.5).
Td3Agent ConstantCritics(AgentOptions o) {
  o.gamma = 0.5;
  Td3Agent agent(o, kShape);
  for (NetworkRole role : {NetworkRole::kCritics, NetworkRole::kCriticTargets}) {
    std::vector<float> p(agent.Parameters(role).size(), 0.0f);
    const bool target = role == NetworkRole::kCriticTargets;
    p[Offset(agent, role, "q1.out.bias")] = target ? 1.0f : 0.5f;
    p[Offset(agent, role, "q2.out.bias")] = target ? 2.0f : -0.25f;
    agent.SetParameters(role, p);
  }
  return agent;
}

Batch CraftedBatch() {
  Batch b = RandomBatch(4, kShape, 1);
  b.rewards = {0.0f, 1.0f, -2.0f, 3.0f};  // y = 0.5, 1.5, -1.5, 3.5
  b.dones = {0.0f, 0.0f, 0.0f, 0.0f};
  b.weights = {1.0f, 2.0f, 0.5f, 0.0f};
  return b;
}

TEST(Td3Test, MseAndHuberLossesOnACraftedBatch) {
  // x1 = Q1 - y = 0, -1, 2, -3; x2 = -0.75, -1.75, 1.25, -3.75.
  AgentOptions o = Tiny();
  o.huber = false;
  Td3Agent mse = ConstantCritics(o);
  const UpdateStats a = mse.Update(CraftedBatch().view());
  EXPECT_DOUBLE_EQ(a.critic_loss,
                   (0 + 1 + 4 + 9) / 4.0 + (0.5625 + 3.0625 + 1.5625 + 14.0625) / 4.0);  // 8.3125
  EXPECT_EQ(a.td_errors, (std::vector<float>{0.0f, 1.0f, 2.0f, 3.0f}));
  EXPECT_EQ(a.targets, (std::vector<float>{0.5f, 1.5f, -1.5f, 3.5f}));
  EXPECT_DOUBLE_EQ(a.mean_q, 0.5);

  o.huber = true;
  o.huber_delta = 1.0;  // 0.5 x^2 for |x| <= 1, else |x| - 0.5
  Td3Agent huber = ConstantCritics(o);
  const UpdateStats h = huber.Update(CraftedBatch().view());
  EXPECT_DOUBLE_EQ(h.critic_loss, (0 + 0.5 + 1.5 + 2.5) / 4.0 +
                                      (0.28125 + 1.25 + 0.75 + 3.25) / 4.0);  // 2.5078125
  o.huber_delta = 2.0;  // 0.5 x^2 for |x| <= 2, else 2 (|x| - 1)
  Td3Agent huber2 = ConstantCritics(o);
  const UpdateStats h2 = huber2.Update(CraftedBatch().view());
  EXPECT_DOUBLE_EQ(h2.critic_loss,
                   (0 + 0.5 + 2.0 + 4.0) / 4.0 + (0.28125 + 1.53125 + 0.78125 + 5.5) / 4.0);
  // Huber's gradient is bounded: the critic moves less on the outliers.
  EXPECT_LT(h.critic_loss, a.critic_loss);
}

TEST(Td3Test, ImportanceWeightsScaleThePerSampleLoss) {
  AgentOptions o = Tiny();
  Td3Agent weighted = ConstantCritics(o);
  const UpdateStats w = weighted.Update(CraftedBatch().view(/*with_weights=*/true));
  // w = 1, 2, 0.5, 0 on x1^2 = 0, 1, 4, 9 and x2^2 = 0.5625, 3.0625, 1.5625, 14.0625.
  EXPECT_DOUBLE_EQ(w.critic_loss, (0 + 2 + 2 + 0) / 4.0 + (0.5625 + 6.125 + 0.78125 + 0) / 4.0);
  EXPECT_EQ(w.td_errors, (std::vector<float>{0.0f, 1.0f, 2.0f, 3.0f}));  // unweighted
  // All-ones weights equal no weights, to the bit.
  Batch ones = CraftedBatch();
  ones.weights = {1, 1, 1, 1};
  Td3Agent a = ConstantCritics(o), b = ConstantCritics(o);
  const UpdateStats sa = a.Update(ones.view(true));
  const UpdateStats sb = b.Update(ones.view(false));
  EXPECT_EQ(sa.critic_loss, sb.critic_loss);
  EXPECT_EQ(a.Parameters(NetworkRole::kCritics), b.Parameters(NetworkRole::kCritics));
  // A zero weight removes a sample from the gradient: changing its reward
  // changes nothing.
  Batch z1 = CraftedBatch(), z2 = CraftedBatch();
  z2.rewards[3] = 100.0f;
  Td3Agent c = ConstantCritics(o), d = ConstantCritics(o);
  c.Update(z1.view(true));
  d.Update(z2.view(true));
  EXPECT_EQ(c.Parameters(NetworkRole::kCritics), d.Parameters(NetworkRole::kCritics));
}
// ---- it learns ------------------------------------------------------------------------

TEST(Td3Test, LearnsAOneStepProblem) {
  // Terminal one-step problem: r = -(a0 - 0.5)^2 - (a1 + 0.3)^2, so Q
  // learns r and the actor should move to (0.5, -0.3).
  AgentOptions o = Tiny();
  o.conv_channels = {4, 4, 4};
  o.dense = {32, 32};
  o.actor_lr = 3e-3;
  o.critic_lr = 3e-3;
  o.batch_size = 64;
  const ObservationShape shape{4, 4, 2, 2};
  Td3Agent agent(o, shape);
  std::mt19937_64 rng(0);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int step = 0; step < 1500; ++step) {
    Batch b = RandomBatch(64, shape, 1000 + step);
    for (int i = 0; i < 64; ++i) {
      const float a0 = b.actions[2 * i], a1 = b.actions[2 * i + 1];
      b.rewards[i] = -(a0 - 0.5f) * (a0 - 0.5f) - (a1 + 0.3f) * (a1 + 0.3f);
      b.dones[i] = 1.0f;
    }
    agent.Update(b.view());
  }
  const Batch test = RandomBatch(16, shape, 7);
  const auto a = agent.ActorOutput(test.maps.data(), test.vectors.data(), 16, false);
  for (int i = 0; i < 16; ++i) {
    EXPECT_NEAR(a[2 * i], 0.5, 0.1);
    EXPECT_NEAR(a[2 * i + 1], -0.3, 0.1);
  }
}

}  // namespace
}  // namespace uavrelay::rl
