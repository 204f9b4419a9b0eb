// The agent's networks and update against the same written with
// torch::nn modules, autograd and torch::optim::Adam as a LibTorch user
// would (the only test that includes torch): the parameter layout
// (networks.hpp: LibTorch's conv (out, in, kh, kw), features in (channel,
// h, w) order), the small-map padding, the forward outputs, and whole
// updates (critic step; actor step with the saturation penalty; Adam; the
// Polyak targets).
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <random>
#include <vector>

#include "rl/torch_reference_net.hpp"
#include "uavrelay/rl/td3.hpp"

namespace uavrelay::rl {
namespace {

constexpr int kVector = 5, kAction = 3, kBatch = 6;

AgentOptions Options() {
  AgentOptions o = DefaultsFor("etd3");
  o.conv_channels = {4, 6, 5};
  o.conv_kernels = {4, 2, 1};
  o.conv_strides = {2, 1, 1};
  o.dense = {8, 7};
  o.batch_size = kBatch;
  o.replay_capacity = 100;
  o.policy_noise = 0.0;  // the reference cannot replay the agent's noise draws
  o.actor_lr = 1e-2;     // steps large enough to see
  o.critic_lr = 2e-2;
  o.seed = 3;
  return o;
}

using reference::Net;
using reference::Polyak;

// Loads flat[offset, ...) into the module's parameters in registration
// order (weight, bias per layer), which must be the agent's layout.
void Load(Net& net, const std::vector<float>& flat, std::int64_t offset,
          const std::vector<ParameterInfo>& layout, std::size_t first) {
  torch::NoGradGuard no_grad;
  std::size_t i = first;
  for (auto& p : net->parameters()) {
    ASSERT_LT(i, layout.size());
    EXPECT_EQ(p.sizes().vec(), layout[i].shape) << layout[i].name;
    const torch::Tensor src =
        torch::from_blob(const_cast<float*>(flat.data()) + layout[i].offset - offset, p.sizes());
    p.copy_(src);
    ++i;
  }
}

std::vector<float> Flat(const std::vector<Net*>& nets) {
  std::vector<float> out;
  for (Net* n : nets) {
    for (const auto& p : (*n)->parameters()) {
      const torch::Tensor c = p.detach().contiguous();
      out.insert(out.end(), c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
    }
  }
  return out;
}

void ExpectClose(const std::vector<float>& a, const std::vector<float>& b, double tol,
                 const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  double worst = 0;
  std::size_t at = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double d = std::abs(double(a[i]) - b[i]) / (1e-3 + std::abs(double(b[i])));
    if (d > worst) worst = d, at = i;
  }
  EXPECT_LT(worst, tol) << what << ": index " << at << ", " << a[at] << " vs " << b[at];
}

struct Batch {
  std::vector<float> maps, vectors, actions, rewards, dones, next_maps, next_vectors, weights;
  BatchView view() const {
    return {kBatch,       maps.data(),      vectors.data(),      actions.data(), rewards.data(),
            dones.data(), next_maps.data(), next_vectors.data(), weights.data()};
  }
  torch::Tensor T(const std::vector<float>& x, std::vector<std::int64_t> shape) const {
    return torch::from_blob(const_cast<float*>(x.data()), shape).clone();
  }
};

Batch MakeBatch(int rows, int cols, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  auto fill = [&](std::size_t n, float lo, float hi) {
    std::vector<float> x(n);
    for (float& e : x) e = lo + (hi - lo) * u(rng);
    return x;
  };
  const std::size_t map = std::size_t(rows) * cols;
  Batch b{fill(kBatch * map, 0, 1),        fill(kBatch * kVector, 0, 1),
          fill(kBatch * kAction, -1, 1),   fill(kBatch, -2, 2),
          std::vector<float>(kBatch, 0.f), fill(kBatch * map, 0, 1),
          fill(kBatch * kVector, 0, 1),    fill(kBatch, 0.5, 1)};
  b.dones[1] = 1.0f;
  return b;
}

// The agent's actor and critics with torch::nn, loaded with its parameters.
struct Reference {
  Reference(const AgentOptions& o, int rows, int cols, const Td3Agent& agent)
      : actor(o, rows, cols, kVector, 0, kAction, true),
        actor_target(o, rows, cols, kVector, 0, kAction, true),
        q1(o, rows, cols, kVector, kAction, 1, false),
        q2(o, rows, cols, kVector, kAction, 1, false),
        q1_target(o, rows, cols, kVector, kAction, 1, false),
        q2_target(o, rows, cols, kVector, kAction, 1, false) {
    const auto actor_layout = agent.ParameterLayout(NetworkRole::kActor);
    const auto critic_layout = agent.ParameterLayout(NetworkRole::kCritics);
    const std::size_t half = critic_layout.size() / 2;
    Load(actor, agent.Parameters(NetworkRole::kActor), 0, actor_layout, 0);
    Load(actor_target, agent.Parameters(NetworkRole::kActorTarget), 0, actor_layout, 0);
    const auto critics = agent.Parameters(NetworkRole::kCritics);
    const auto targets = agent.Parameters(NetworkRole::kCriticTargets);
    Load(q1, critics, 0, critic_layout, 0);
    Load(q2, critics, 0, critic_layout, half);
    Load(q1_target, targets, 0, critic_layout, 0);
    Load(q2_target, targets, 0, critic_layout, half);
  }
  Net actor, actor_target, q1, q2, q1_target, q2_target;
};

TEST(NetworksTest, ForwardEqualsTorchNnOnTheSameParameters) {
  const AgentOptions o = Options();
  // 16 x 4 pads the k2 layer's width; 1 x 1 pads every layer; 9 x 7 none.
  for (auto [rows, cols] : {std::pair{9, 7}, std::pair{16, 4}, std::pair{1, 1}}) {
    SCOPED_TRACE(std::to_string(rows) + " x " + std::to_string(cols));
    Td3Agent agent(o, ObservationShape{rows, cols, kVector, kAction});
    Reference ref(o, rows, cols, agent);
    const Batch b = MakeBatch(rows, cols, 1);
    const torch::Tensor m = b.T(b.maps, {kBatch, rows, cols});
    const torch::Tensor v = b.T(b.vectors, {kBatch, kVector});
    const torch::Tensor a = b.T(b.actions, {kBatch, kAction});
    const auto pi = agent.ActorOutput(b.maps.data(), b.vectors.data(), kBatch, false);
    const torch::Tensor expected_pi = ref.actor->forward(m, v).detach().contiguous();
    ExpectClose(pi,
                std::vector<float>(expected_pi.data_ptr<float>(),
                                   expected_pi.data_ptr<float>() + expected_pi.numel()),
                1e-5, "actor");
    for (int c = 0; c < 2; ++c) {
      const auto q =
          agent.QValues(b.maps.data(), b.vectors.data(), b.actions.data(), kBatch, c, false);
      const torch::Tensor e = (c == 0 ? ref.q1 : ref.q2)->forward(m, v, a).detach().contiguous();
      ExpectClose(q, std::vector<float>(e.data_ptr<float>(), e.data_ptr<float>() + e.numel()), 1e-5,
                  c == 0 ? "q1" : "q2");
    }
  }
}

// Two updates (the first critic-only, the second with the actor step and
// the Polyak targets), against TD3 written with torch::nn, autograd and
// torch::optim::Adam: PER-weighted Huber critic loss, the actor's loss
// -mean Q1(s, pi(s)) + p mean(u^2) with Q1's weights frozen.
TEST(NetworksTest, UpdatesEqualTd3WrittenWithTorchNnAutogradAndAdam) {
  const AgentOptions o = Options();
  const int rows = 9, cols = 7;
  Td3Agent agent(o, ObservationShape{rows, cols, kVector, kAction});
  Reference ref(o, rows, cols, agent);
  std::vector<torch::Tensor> critic_params = ref.q1->parameters();
  for (const auto& p : ref.q2->parameters()) critic_params.push_back(p);
  torch::optim::Adam actor_adam(ref.actor->parameters(), torch::optim::AdamOptions(o.actor_lr));
  torch::optim::Adam critic_adam(critic_params, torch::optim::AdamOptions(o.critic_lr));
  namespace F = torch::nn::functional;
  const auto huber = F::HuberLossFuncOptions().reduction(torch::kNone).delta(o.huber_delta);
  for (int step = 1; step <= 4; ++step) {
    SCOPED_TRACE("update " + std::to_string(step));
    const Batch b = MakeBatch(rows, cols, 10 + step);
    const UpdateStats stats = agent.Update(b.view());
    const torch::Tensor m = b.T(b.maps, {kBatch, rows, cols});
    const torch::Tensor v = b.T(b.vectors, {kBatch, kVector});
    const torch::Tensor a = b.T(b.actions, {kBatch, kAction});
    const torch::Tensor r = b.T(b.rewards, {kBatch, 1}), d = b.T(b.dones, {kBatch, 1});
    const torch::Tensor m2 = b.T(b.next_maps, {kBatch, rows, cols});
    const torch::Tensor v2 = b.T(b.next_vectors, {kBatch, kVector});
    const torch::Tensor w = b.T(b.weights, {kBatch, 1});
    torch::Tensor y;
    {
      torch::NoGradGuard no_grad;
      const torch::Tensor a2 = ref.actor_target->forward(m2, v2).clamp(-1.0, 1.0);
      y = r +
          o.gamma * (1 - d) *
              torch::min(ref.q1_target->forward(m2, v2, a2), ref.q2_target->forward(m2, v2, a2));
    }
    const torch::Tensor q1 = ref.q1->forward(m, v, a), q2 = ref.q2->forward(m, v, a);
    const torch::Tensor loss =
        (w * F::huber_loss(q1, y, huber)).mean() + (w * F::huber_loss(q2, y, huber)).mean();
    EXPECT_NEAR(stats.critic_loss, loss.item<double>(), 1e-5 * (1 + std::abs(stats.critic_loss)));
    critic_adam.zero_grad();
    loss.backward();
    critic_adam.step();
    EXPECT_EQ(stats.actor_updated, step % 2 == 0);
    if (stats.actor_updated) {
      for (auto& p : ref.q1->parameters()) p.requires_grad_(false);
      torch::Tensor actor_loss = -ref.q1->forward(m, v, ref.actor->forward(m, v)).mean();
      actor_loss = actor_loss + o.preactivation_penalty * ref.actor->pre_tanh.pow(2).mean();
      EXPECT_NEAR(stats.actor_loss, actor_loss.item<double>(),
                  1e-5 * (1 + std::abs(stats.actor_loss)));
      actor_adam.zero_grad();
      actor_loss.backward();
      actor_adam.step();
      for (auto& p : ref.q1->parameters()) p.requires_grad_(true);
      Polyak(*ref.actor, *ref.actor_target, o.tau);
      Polyak(*ref.q1, *ref.q1_target, o.tau);
      Polyak(*ref.q2, *ref.q2_target, o.tau);
    }
    ExpectClose(agent.Parameters(NetworkRole::kActor), Flat({&ref.actor}), 1e-4, "actor");
    ExpectClose(agent.Parameters(NetworkRole::kCritics), Flat({&ref.q1, &ref.q2}), 1e-4, "critics");
    ExpectClose(agent.Parameters(NetworkRole::kActorTarget), Flat({&ref.actor_target}), 1e-4,
                "actor target");
    ExpectClose(agent.Parameters(NetworkRole::kCriticTargets),
                Flat({&ref.q1_target, &ref.q2_target}), 1e-4, "critic targets");
  }
}

}  // namespace
}  // namespace uavrelay::rl
