// Td3Agent (td3.hpp): the TD3 / TD3-PCA / E-TD3 update over the networks of
// networks.hpp (autograd; the fused Adam of flat_adam.hpp). Save, Load and the
// parameter access are in td3_io.cpp, the process-wide settings in runtime.cpp.
#include "uavrelay/rl/td3.hpp"

#include <ATen/ATen.h>
#include <torch/csrc/autograd/autograd.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "random_bits.hpp"
#include "rl/caching_allocator.hpp"
#include "rl/flat_adam.hpp"
#include "rl/networks.hpp"
#include "rl/td3_impl.hpp"
#include "uavrelay/env/env.hpp"
#include "uavrelay/error.hpp"
#include "uavrelay/rl/runtime.hpp"

namespace uavrelay::rl {

namespace {

using internal::AdamSettings;
using internal::ConvMlp;
using internal::FlatAdam;
using internal::NetworkSpec;

// DeriveSeed streams of options.seed.
constexpr std::uint64_t kInitStream = 1;
constexpr std::uint64_t kNoiseStream = 2;
// Adam as torch.optim.Adam's defaults (and Fujimoto's TD3).
constexpr double kBeta1 = 0.9, kBeta2 = 0.999, kAdamEps = 1e-8;

using uavrelay::internal::Uniform01;

// Box-Muller from two raw draws (one normal per pair).
double StandardNormal(std::mt19937_64& rng) {
  const double u1 = 1.0 - Uniform01(rng);  // (0, 1]
  const double u2 = Uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

at::Tensor Zeros(std::int64_t n) { return at::zeros({n}, at::TensorOptions().dtype(at::kFloat)); }
at::Tensor Empty(std::initializer_list<std::int64_t> shape) {
  return at::empty(shape, at::TensorOptions().dtype(at::kFloat));
}

// A caller's float array as a tensor (not copied; nothing writes to it);
// data may be null for an empty shape (no vector).
at::Tensor Input(const float* data, std::initializer_list<std::int64_t> shape) {
  const auto options = at::TensorOptions().dtype(at::kFloat);
  for (std::int64_t d : shape) {
    if (d == 0) return at::empty(shape, options);
  }
  return at::from_blob(const_cast<float*>(data), shape, options);
}

// The parameter blocks of the network stored in `flat`, as autograd leaves
// sharing its memory; with `grad` defined they require grad and accumulate
// their gradients into the matching blocks of `grad` (1-D, as flat).
std::vector<at::Tensor> Leaves(const ConvMlp& arch, const at::Tensor& flat,
                               const at::Tensor& grad) {
  std::vector<at::Tensor> leaves;
  const std::vector<at::Tensor> grads =
      grad.defined() ? arch.Views(grad) : std::vector<at::Tensor>{};
  for (std::size_t i = 0; i < arch.blocks().size(); ++i) {
    const internal::ParameterBlock& b = arch.blocks()[i];
    at::Tensor leaf = at::from_blob(flat.data_ptr<float>() + b.offset, b.shape,
                                    at::TensorOptions().dtype(at::kFloat));
    if (grad.defined()) {
      leaf.requires_grad_(true);
      leaf.mutable_grad() = grads[i];
    }
    leaves.push_back(std::move(leaf));
  }
  return leaves;
}

// One fused Adam step (flat_adam.hpp); a step size that overflows float is
// an Error naming the network and the update, as a non-finite loss is.
void AdamStep(FlatAdam& adam, const char* network, std::int64_t update) {
  try {
    adam.Step(ComputeThreads() > 0 ? ComputeThreads() : 1);
  } catch (const std::overflow_error& e) {
    throw Error(std::string(network) + " Adam step at update " + std::to_string(update) +
                " failed: " + e.what() + " (lower the learning rate)");
  }
}

// The fused Adam of a flat parameter group with its moments in m and v.
std::unique_ptr<FlatAdam> MakeAdam(at::Tensor& params, const at::Tensor& grads, at::Tensor& m,
                                   at::Tensor& v, double lr) {
  AdamSettings settings;
  settings.lr = lr;
  settings.beta1 = kBeta1;
  settings.beta2 = kBeta2;
  settings.eps = kAdamEps;
  return std::make_unique<FlatAdam>(params.data_ptr<float>(), grads.data_ptr<float>(),
                                    m.data_ptr<float>(), v.data_ptr<float>(), params.numel(),
                                    settings);
}

NetworkSpec MakeSpec(const AgentOptions& o, const ObservationShape& s, bool critic) {
  NetworkSpec spec;
  spec.rows = s.map_rows / s.map_channels;
  spec.in_channels = s.map_channels;
  spec.cols = s.map_cols;
  spec.vector_size = s.vector_size;
  spec.action_size = critic ? s.action_size : 0;
  spec.output_size = critic ? 1 : s.action_size;
  spec.tanh_output = !critic;
  spec.conv_channels = o.conv_channels;
  spec.conv_kernels = o.conv_kernels;
  spec.conv_strides = o.conv_strides;
  spec.dense = o.dense;
  spec.leaky_slope = static_cast<float>(o.leaky_slope);
  return spec;
}

const AgentOptions& Checked(const AgentOptions& options, const ObservationShape& s) {
  options.Validate();
  auto require = [](bool ok, const char* field, int v, const char* what) {
    if (!ok) {
      throw std::invalid_argument(std::string("shape.") + field + ": must be " + what + ", got " +
                                  std::to_string(v));
    }
  };
  require(s.map_rows >= 1, "map_rows", s.map_rows, ">= 1");
  require(s.map_cols >= 1, "map_cols", s.map_cols, ">= 1");
  require(s.map_channels >= 1, "map_channels", s.map_channels, ">= 1");
  if (s.map_rows % s.map_channels != 0) {
    throw std::invalid_argument("shape.map_rows: must be a multiple of shape.map_channels (" +
                                std::to_string(s.map_channels) + "), got " +
                                std::to_string(s.map_rows));
  }
  require(s.vector_size >= 0, "vector_size", s.vector_size, ">= 0");
  require(s.action_size >= 1, "action_size", s.action_size, ">= 1");
  return options;
}

// The first non-finite value of a batch input, for NaN-loss messages.
std::string FindNonFinite(const BatchView& b, const ObservationShape& s) {
  const std::int64_t n = b.size;
  const std::int64_t map = std::int64_t{s.map_rows} * s.map_cols;
  const struct {
    const char* name;
    const float* data;
    std::int64_t count;
  } inputs[] = {{"rewards", b.rewards, n},
                {"dones", b.dones, n},
                {"weights", b.weights, n},
                {"actions", b.actions, n * s.action_size},
                {"vectors", b.vectors, n * s.vector_size},
                {"next_vectors", b.next_vectors, n * s.vector_size},
                {"maps", b.maps, n * map},
                {"next_maps", b.next_maps, n * map}};
  for (const auto& in : inputs) {
    if (in.data == nullptr) continue;
    for (std::int64_t i = 0; i < in.count; ++i) {
      if (!std::isfinite(in.data[i])) {
        return std::string("non-finite batch input ") + in.name + "[" + std::to_string(i) +
               "] = " + FormatValue(in.data[i]);
      }
    }
  }
  return "the batch is finite: the networks diverged (parameters or outputs overflow; "
         "lower the learning rates)";
}

}  // namespace

Td3Agent::Impl::Impl(const AgentOptions& o, const ObservationShape& s)
    : options(Checked(o, s)),
      shape(s),
      actor_arch(MakeSpec(o, s, /*critic=*/false)),
      critic_arch(MakeSpec(o, s, /*critic=*/true)) {}

void Td3Agent::Impl::Allocate() {
  const std::int64_t na = actor_size(), nc = critic_size();
  actor = Zeros(na);
  actor_target = Zeros(na);
  actor_grad = Zeros(na);
  actor_m = Zeros(na);
  actor_v = Zeros(na);
  critics = Zeros(2 * nc);
  critic_targets = Zeros(2 * nc);
  critic_grad = Zeros(2 * nc);
  critic_m = Zeros(2 * nc);
  critic_v = Zeros(2 * nc);
  q1 = critics.narrow(0, 0, nc);
  q2 = critics.narrow(0, nc, nc);
  q1_target = critic_targets.narrow(0, 0, nc);
  q2_target = critic_targets.narrow(0, nc, nc);
  q1_grad = critic_grad.narrow(0, 0, nc);
  q2_grad = critic_grad.narrow(0, nc, nc);
  actor_params = Leaves(actor_arch, actor, actor_grad);
  q1_params = Leaves(critic_arch, q1, q1_grad);
  q2_params = Leaves(critic_arch, q2, q2_grad);
  q1_frozen = Leaves(critic_arch, q1, at::Tensor());
  actor_target_params = Leaves(actor_arch, actor_target, at::Tensor());
  q1_target_params = Leaves(critic_arch, q1_target, at::Tensor());
  q2_target_params = Leaves(critic_arch, q2_target, at::Tensor());
  actor_adam = MakeAdam(actor, actor_grad, actor_m, actor_v, options.actor_lr);
  critic_adam = MakeAdam(critics, critic_grad, critic_m, critic_v, options.critic_lr);
}

void Td3Agent::Impl::Initialise() {
  std::mt19937_64 rng(DeriveSeed(options.seed, kInitStream));
  actor_arch.Initialise(actor.data_ptr<float>(), rng);
  critic_arch.Initialise(q1.data_ptr<float>(), rng);
  critic_arch.Initialise(q2.data_ptr<float>(), rng);
  actor_target.copy_(actor);
  critic_targets.copy_(critics);
  noise_rng.seed(DeriveSeed(options.seed, kNoiseStream));
}

void Td3Agent::Impl::ResizeBatch(int b) {
  if (batch == b) return;
  target_action = Empty({b, shape.action_size});
  y = Empty({b, 1});
  batch = b;
}

void Td3Agent::Impl::CheckBatch(const BatchView& b) const {
  auto require = [](bool ok, const char* field) {
    if (!ok) throw std::invalid_argument(std::string("batch.") + field + ": must not be null");
  };
  if (b.size < 1) {
    throw std::invalid_argument("batch.size: must be >= 1, got " + std::to_string(b.size));
  }
  require(b.maps != nullptr, "maps");
  require(b.next_maps != nullptr, "next_maps");
  require(b.actions != nullptr, "actions");
  require(b.rewards != nullptr, "rewards");
  require(b.dones != nullptr, "dones");
  require(shape.vector_size == 0 || b.vectors != nullptr, "vectors");
  require(shape.vector_size == 0 || b.next_vectors != nullptr, "next_vectors");
}

Td3Agent::Td3Agent(const AgentOptions& options, const ObservationShape& shape)
    : impl_(std::make_unique<Impl>(options, shape)) {
  if (ComputeThreads() == 0 || (options.threads != 0 && options.threads != ComputeThreads())) {
    SetComputeThreads(options.threads);
  }
  impl_->Allocate();
  impl_->Initialise();
}

Td3Agent::~Td3Agent() {
  impl_.reset();
  // The update's cached temporaries are of this agent's sizes.
  internal::ReleaseCachedBlocks();
}
Td3Agent::Td3Agent(Td3Agent&&) noexcept = default;
Td3Agent& Td3Agent::operator=(Td3Agent&&) noexcept = default;

std::vector<float> Td3Agent::Act(const float* map, const float* vector, bool explore,
                                 std::mt19937_64& rng) {
  std::vector<float> action(impl_->shape.action_size);
  Act(map, vector, explore, rng, action.data());
  return action;
}

void Td3Agent::Act(const float* map, const float* vector, bool explore, std::mt19937_64& rng,
                   float* action) {
  ActBatch(map, vector, 1, explore, rng, action);
}

void Td3Agent::ActBatch(const float* maps, const float* vectors, int n, bool explore,
                        std::mt19937_64& rng, float* actions) {
  Impl& m = *impl_;
  if (maps == nullptr || (m.shape.vector_size > 0 && vectors == nullptr) || actions == nullptr) {
    throw std::invalid_argument("Act: map, vector and action must not be null");
  }
  if (n < 1) throw std::invalid_argument("Act: n must be >= 1, got " + std::to_string(n));
  at::NoGradGuard no_grad;
  const at::Tensor pi =
      m.actor_arch.Forward(m.actor_params, Input(maps, {n, m.shape.map_rows, m.shape.map_cols}),
                           Input(vectors, {n, m.shape.vector_size}), at::Tensor());
  const float* p = pi.data_ptr<float>();
  const double sigma = explore ? m.sigma() : 0.0;
  const int na = m.shape.action_size;
  for (int k = 0; k < n * na; ++k) {
    // Finite parameters can still overflow float32 on the way (a state with
    // weights of 1e29 passes Load's checks); tanh(NaN) is NaN and clamping
    // keeps it, so such an action is an error, not a NaN for the caller.
    if (!std::isfinite(p[k])) {
      throw Error("Act: the actor's output " + std::to_string(k % na) + " is " +
                  (std::isnan(p[k]) ? "nan" : "inf") +
                  " for this observation: its parameters overflow float32 "
                  "(a damaged or hand-edited agent state?)");
    }
    double a = p[k];
    if (explore) a += sigma * StandardNormal(rng);
    actions[k] = static_cast<float>(std::clamp(a, -1.0, 1.0));
  }
}

std::vector<float> Td3Agent::RandomAction(std::mt19937_64& rng) const {
  std::vector<float> action(impl_->shape.action_size);
  for (float& a : action) a = static_cast<float>(2.0 * Uniform01(rng) - 1.0);
  return action;
}

// y = r + gamma (1 - d) min(Q1'(s', a'), Q2'(s', a')), a' = clip(pi'(s') +
// clip(noise), -1, 1), into m.y.
void Td3Agent::Impl::Targets(const BatchView& b) {
  at::NoGradGuard no_grad;
  const int n = b.size, na = shape.action_size;
  const at::Tensor next_maps = Input(b.next_maps, {n, shape.map_rows, shape.map_cols});
  const at::Tensor next_vectors = Input(b.next_vectors, {n, shape.vector_size});
  const at::Tensor next_pi =
      actor_arch.Forward(actor_target_params, next_maps, next_vectors, at::Tensor());
  const float* p = next_pi.data_ptr<float>();
  float* ta = target_action.data_ptr<float>();
  for (std::int64_t i = 0; i < std::int64_t{n} * na; ++i) {
    const double noise = std::clamp(options.policy_noise * StandardNormal(noise_rng),
                                    -options.noise_clip, options.noise_clip);
    ta[i] = static_cast<float>(std::clamp(p[i] + noise, -1.0, 1.0));
  }
  const at::Tensor q1n =
      critic_arch.Forward(q1_target_params, next_maps, next_vectors, target_action);
  const at::Tensor q2n =
      critic_arch.Forward(q2_target_params, next_maps, next_vectors, target_action);
  const float* q1p = q1n.data_ptr<float>();
  const float* q2p = q2n.data_ptr<float>();
  const float gamma = static_cast<float>(options.gamma);
  float* yp = y.data_ptr<float>();
  for (int i = 0; i < n; ++i) {
    yp[i] = b.rewards[i] + gamma * (1.0f - b.dones[i]) * std::min(q1p[i], q2p[i]);
  }
}

// One critic step: L_c, the importance-weighted mean of LibTorch's Huber (or
// squared) error of each critic against y, which autograd takes back through
// both critics; Adam. Fills the critic's statistics.
void Td3Agent::Impl::CriticStep(const BatchView& b, const BatchTensors& t, UpdateStats* out) {
  const int n = b.size;
  const at::Tensor q1t = critic_arch.Forward(q1_params, t.maps, t.vectors, t.actions);
  const at::Tensor q2t = critic_arch.Forward(q2_params, t.maps, t.vectors, t.actions);
  const auto elementwise = [&](const at::Tensor& q) {
    return options.huber ? at::huber_loss(q, y, at::Reduction::None, options.huber_delta)
                         : at::mse_loss(q, y, at::Reduction::None);
  };
  at::Tensor l1 = elementwise(q1t), l2 = elementwise(q2t);
  if (b.weights != nullptr) {
    const at::Tensor w = Input(b.weights, {n, 1});
    l1 = l1 * w;
    l2 = l2 * w;
  }
  const at::Tensor loss = l1.mean() + l2.mean();
  UpdateStats& stats = *out;
  stats.critic_loss = loss.item<double>();
  const float* q1 = q1t.data_ptr<float>();
  const float* yp = y.data_ptr<float>();
  stats.td_errors.resize(n);
  double sum_q = 0.0, sum_y = 0.0;
  for (int i = 0; i < n; ++i) {
    stats.td_errors[i] = static_cast<float>(std::abs(static_cast<double>(q1[i]) - yp[i]));
    sum_q += q1[i];
    sum_y += yp[i];
  }
  stats.mean_q = sum_q / n;
  stats.mean_target = sum_y / n;
  stats.targets.assign(yp, yp + n);
  if (!std::isfinite(stats.critic_loss)) {
    throw Error("critic loss is " + FormatValue(stats.critic_loss) + " at update " +
                std::to_string(updates + 1) + ": " + FindNonFinite(b, shape));
  }
  critic_grad.zero_();
  torch::autograd::backward({loss});
  AdamStep(*critic_adam, "critic", updates + 1);
  ++updates;
}

// The actor step every policy_delay-th update: L_a = -mean Q1(s, pi(s))
// with the updated Q1, frozen (no critic weight gradients), plus the
// saturation penalty p mean(u^2); Adam; then the Polyak targets.
void Td3Agent::Impl::ActorStep(const BatchView& b, const BatchTensors& t, UpdateStats* out) {
  at::Tensor pre_tanh;
  const at::Tensor pi =
      actor_arch.Forward(actor_params, t.maps, t.vectors, at::Tensor(), &pre_tanh);
  const at::Tensor q = critic_arch.ForwardThroughAction(q1_frozen, t.maps, t.vectors, pi);
  at::Tensor loss = -q.mean();
  if (options.preactivation_penalty > 0.0) {
    loss = loss + options.preactivation_penalty * pre_tanh.square().mean();
  }
  UpdateStats& stats = *out;
  stats.actor_loss = loss.item<double>();
  if (!std::isfinite(stats.actor_loss)) {
    throw Error("actor loss is " + FormatValue(stats.actor_loss) + " at update " +
                std::to_string(updates) + ": " + FindNonFinite(b, shape));
  }
  actor_grad.zero_();
  torch::autograd::backward({loss});
  AdamStep(*actor_adam, "actor", updates);
  ++actor_updates;
  at::NoGradGuard no_grad;
  actor_target.lerp_(actor, options.tau);
  critic_targets.lerp_(critics, options.tau);
}

UpdateStats Td3Agent::Update(const BatchView& b) {
  Impl& m = *impl_;
  m.CheckBatch(b);
  const int n = b.size;
  m.ResizeBatch(n);
  const BatchTensors t{Input(b.maps, {n, m.shape.map_rows, m.shape.map_cols}),
                       Input(b.vectors, {n, m.shape.vector_size}),
                       Input(b.actions, {n, m.shape.action_size})};
  m.Targets(b);
  UpdateStats stats;
  m.CriticStep(b, t, &stats);
  stats.actor_updated = m.updates % m.options.policy_delay == 0;
  stats.actor_loss = std::numeric_limits<double>::quiet_NaN();
  if (stats.actor_updated) m.ActorStep(b, t, &stats);
  return stats;
}

void Td3Agent::EndEpisode() { ++impl_->episodes; }
double Td3Agent::exploration_sigma() const { return impl_->sigma(); }
std::int64_t Td3Agent::updates() const { return impl_->updates; }
std::int64_t Td3Agent::actor_updates() const { return impl_->actor_updates; }
std::int64_t Td3Agent::episodes() const { return impl_->episodes; }
std::int64_t Td3Agent::parameter_count() const {
  return impl_->actor_size() + 2 * impl_->critic_size();
}
const AgentOptions& Td3Agent::options() const { return impl_->options; }
const ObservationShape& Td3Agent::shape() const { return impl_->shape; }

std::string Td3Agent::Describe() const {
  return "actor: " + impl_->actor_arch.Describe() + " (" + std::to_string(impl_->actor_size()) +
         " parameters); each critic: " + impl_->critic_arch.Describe() + " (" +
         std::to_string(impl_->critic_size()) + " parameters)";
}

std::vector<float> Td3Agent::ActorOutput(const float* maps, const float* vectors, int batch,
                                         bool target) const {
  Impl& m = *impl_;
  if (batch < 1) throw std::invalid_argument("batch: must be >= 1, got " + std::to_string(batch));
  at::NoGradGuard no_grad;
  const at::Tensor out =
      m.actor_arch.Forward(target ? m.actor_target_params : m.actor_params,
                           Input(maps, {batch, m.shape.map_rows, m.shape.map_cols}),
                           Input(vectors, {batch, m.shape.vector_size}), at::Tensor());
  const float* p = out.data_ptr<float>();
  return std::vector<float>(p, p + out.numel());
}

std::vector<float> Td3Agent::QValues(const float* maps, const float* vectors, const float* actions,
                                     int batch, int critic, bool target) const {
  Impl& m = *impl_;
  if (batch < 1) throw std::invalid_argument("batch: must be >= 1, got " + std::to_string(batch));
  if (critic != 0 && critic != 1) {
    throw std::invalid_argument("critic: must be 0 or 1, got " + std::to_string(critic));
  }
  at::NoGradGuard no_grad;
  const std::vector<at::Tensor>& params = critic == 0 ? (target ? m.q1_target_params : m.q1_params)
                                                      : (target ? m.q2_target_params : m.q2_params);
  const at::Tensor out = m.critic_arch.Forward(
      params, Input(maps, {batch, m.shape.map_rows, m.shape.map_cols}),
      Input(vectors, {batch, m.shape.vector_size}), Input(actions, {batch, m.shape.action_size}));
  const float* p = out.data_ptr<float>();
  return std::vector<float>(p, p + out.numel());
}

}  // namespace uavrelay::rl
