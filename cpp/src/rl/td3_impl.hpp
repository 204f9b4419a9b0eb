// The state of a Td3Agent (td3.hpp) behind its pimpl: the networks' flat
// parameter, gradient and Adam buffers, their autograd views, the update's
// scratch and counters. Internal to uavrelay_rl; shared by the update
// (td3.cpp) and the agent's I/O (td3_io.cpp).
#pragma once

#include <ATen/ATen.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "rl/flat_adam.hpp"
#include "rl/networks.hpp"
#include "uavrelay/rl/td3.hpp"

namespace uavrelay::rl {

// A batch's observations and actions as tensors (not copied).
struct BatchTensors {
  at::Tensor maps, vectors, actions;
};

struct Td3Agent::Impl {
  // Validates options and shape; the buffers are allocated by Allocate.
  Impl(const AgentOptions& o, const ObservationShape& s);

  std::int64_t actor_size() const { return actor_arch.num_parameters(); }
  std::int64_t critic_size() const { return critic_arch.num_parameters(); }

  void Allocate();    // the flat buffers, their views and the Adams
  void Initialise();  // PyTorch's default initialisation from options.seed
  void ResizeBatch(int b);

  at::Tensor& Group(NetworkRole role) {
    switch (role) {
      case NetworkRole::kActor:
        return actor;
      case NetworkRole::kCritics:
        return critics;
      case NetworkRole::kActorTarget:
        return actor_target;
      case NetworkRole::kCriticTargets:
        return critic_targets;
    }
    throw std::invalid_argument("role: unknown network role");
  }

  void Targets(const BatchView& b);
  void CriticStep(const BatchView& b, const BatchTensors& t, UpdateStats* out);
  void ActorStep(const BatchView& b, const BatchTensors& t, UpdateStats* out);
  void CheckBatch(const BatchView& b) const;

  double sigma() const {
    const double start = options.exploration_noise;
    const double decayed = start * std::pow(options.noise_decay, static_cast<double>(episodes));
    return std::max(std::min(options.noise_min, start), decayed);
  }

  AgentOptions options;
  ObservationShape shape;
  internal::ConvMlp actor_arch, critic_arch;
  // Flat buffers: the actor, and both critics (Q1 then Q2) as one group.
  at::Tensor actor, actor_target, actor_grad, actor_m, actor_v;
  at::Tensor critics, critic_targets, critic_grad, critic_m, critic_v;
  at::Tensor q1, q2, q1_target, q2_target, q1_grad, q2_grad;  // views
  // Their parameter blocks (Leaves): the online networks' accumulate into
  // the gradient buffers; Q1 frozen for the actor step, and the targets,
  // do not require grad.
  std::vector<at::Tensor> actor_params, q1_params, q2_params, q1_frozen;
  std::vector<at::Tensor> actor_target_params, q1_target_params, q2_target_params;
  std::unique_ptr<internal::FlatAdam> actor_adam, critic_adam;  // over the flat groups
  // Update scratch (sized for `batch`): a' and the targets y, (B, A) and (B, 1).
  int batch = 0;
  at::Tensor target_action, y;
  std::mt19937_64 noise_rng;  // target policy smoothing
  std::int64_t updates = 0, actor_updates = 0, episodes = 0;
};

}  // namespace uavrelay::rl
