// Td3Agent's state in and out (td3.hpp): Save and Load of the whole agent as
// a checksummed binary, and the parameter access of the introspection API.
#include <ATen/ATen.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "rl/td3_impl.hpp"
#include "uavrelay/io/byte_stream.hpp"
#include "uavrelay/rl/td3.hpp"

namespace uavrelay::rl {

namespace {

using internal::ConvMlp;

constexpr char kMagic[8] = "UAVRTD3";
// 2: LibTorch's parameter layout (networks.hpp); 1 had channels-last
// convolution weights and features.
constexpr std::uint32_t kFormatVersion = 2;

at::Tensor Zeros(std::int64_t n) { return at::zeros({n}, at::TensorOptions().dtype(at::kFloat)); }

void WriteTensor(ByteWriter& out, const at::Tensor& t) {
  out.F32Array(t.data_ptr<float>(), static_cast<std::size_t>(t.numel()));
}
// A saved agent never holds a non-finite value (Update refuses a step that
// would make one) nor a negative Adam second moment (sqrt(v) would be NaN);
// a file that does was edited or damaged, and acting with it would give NaN
// actions, so Load rejects it naming the tensor and the index.
void ReadTensor(ByteReader& in, const at::Tensor& t, const char* field, bool non_negative) {
  float* p = t.data_ptr<float>();
  const std::int64_t n = t.numel();
  in.F32Array(p, static_cast<std::size_t>(n), field);
  for (std::int64_t i = 0; i < n; ++i) {
    if (!std::isfinite(p[i]) || (non_negative && p[i] < 0.0f)) {
      char value[32];
      std::snprintf(value, sizeof value, "%.9g", p[i]);
      in.Fail(std::string(field) + "[" + std::to_string(i) + "] is " + value +
              (non_negative ? ", not a finite value >= 0" : ", not a finite value"));
    }
  }
}

std::vector<ParameterInfo> Layout(const ConvMlp& arch, const std::string& prefix,
                                  std::int64_t base) {
  std::vector<ParameterInfo> out;
  for (const auto& b : arch.blocks()) out.push_back({prefix + b.name, base + b.offset, b.shape});
  return out;
}

}  // namespace

void Td3Agent::Save(std::string* bytes) const {
  if (bytes == nullptr) throw std::invalid_argument("bytes: must not be null");
  const Impl& m = *impl_;
  ByteWriter out(kMagic, kFormatVersion);
  out.Str(m.options.algorithm);
  out.Str(m.actor_arch.Describe());
  out.Str(m.critic_arch.Describe());
  out.I64(m.updates);
  out.I64(m.actor_updates);
  out.I64(m.episodes);
  std::ostringstream rng;
  rng << m.noise_rng;
  out.Str(rng.str());
  for (const at::Tensor* t : {&m.actor, &m.actor_target, &m.actor_m, &m.actor_v, &m.critics,
                              &m.critic_targets, &m.critic_m, &m.critic_v}) {
    WriteTensor(out, *t);
  }
  *bytes = out.Finish();
}

void Td3Agent::Load(const std::string& bytes) {
  Impl& m = *impl_;
  ByteReader in(bytes, kMagic, kFormatVersion, "agent state");
  const std::string algorithm = in.Str("algorithm");
  const std::string actor = in.Str("actor architecture");
  const std::string critic = in.Str("critic architecture");
  if (actor != m.actor_arch.Describe()) {
    in.Fail("the saved actor (" + actor + ") does not match this agent's (" +
            m.actor_arch.Describe() + ")");
  }
  if (critic != m.critic_arch.Describe()) {
    in.Fail("the saved critics (" + critic + ") do not match this agent's (" +
            m.critic_arch.Describe() + ")");
  }
  const std::int64_t updates = in.I64("updates");
  const std::int64_t actor_updates = in.I64("actor_updates");
  const std::int64_t episodes = in.I64("episodes");
  if (updates < 0 || actor_updates < 0 || episodes < 0 || actor_updates > updates) {
    in.Fail("invalid counters (updates " + std::to_string(updates) + ", actor updates " +
            std::to_string(actor_updates) + ", episodes " + std::to_string(episodes) + ")");
  }
  std::mt19937_64 rng;
  std::istringstream rng_text(in.Str("noise rng"));
  rng_text >> rng;
  if (rng_text.fail()) in.Fail("invalid noise rng state");
  // Read into fresh buffers, so a failure leaves this agent unchanged.
  const std::int64_t na = m.actor_size(), nc = 2 * m.critic_size();
  std::vector<at::Tensor> t = {Zeros(na), Zeros(na), Zeros(na), Zeros(na),
                               Zeros(nc), Zeros(nc), Zeros(nc), Zeros(nc)};
  // {name, whether it is an Adam second moment (>= 0)}, in Save's order.
  const std::pair<const char*, bool> fields[] = {
      {"actor", false},         {"actor_target", false}, {"actor_adam_m", false},
      {"actor_adam_v", true},   {"critics", false},      {"critic_targets", false},
      {"critic_adam_m", false}, {"critic_adam_v", true}};
  for (std::size_t i = 0; i < t.size(); ++i) {
    ReadTensor(in, t[i], fields[i].first, /*non_negative=*/fields[i].second);
  }
  in.ExpectEnd();
  (void)algorithm;  // informative: the options stay this agent's
  m.actor.copy_(t[0]);
  m.actor_target.copy_(t[1]);
  m.actor_m.copy_(t[2]);
  m.actor_v.copy_(t[3]);
  m.critics.copy_(t[4]);
  m.critic_targets.copy_(t[5]);
  m.critic_m.copy_(t[6]);
  m.critic_v.copy_(t[7]);
  m.updates = updates;
  m.actor_updates = actor_updates;
  m.episodes = episodes;
  m.noise_rng = rng;
  m.actor_adam->set_steps(actor_updates);
  m.critic_adam->set_steps(updates);
}

std::vector<float> Td3Agent::Parameters(NetworkRole role) const {
  const at::Tensor& t = impl_->Group(role);
  const float* p = t.data_ptr<float>();
  return std::vector<float>(p, p + t.numel());
}

void Td3Agent::SetParameters(NetworkRole role, const std::vector<float>& values) {
  at::Tensor& t = impl_->Group(role);
  if (static_cast<std::int64_t>(values.size()) != t.numel()) {
    throw std::invalid_argument("values: expected " + std::to_string(t.numel()) +
                                " parameters, got " + std::to_string(values.size()));
  }
  std::memcpy(t.data_ptr<float>(), values.data(), sizeof(float) * values.size());
}

std::vector<ParameterInfo> Td3Agent::ParameterLayout(NetworkRole role) const {
  const Impl& m = *impl_;
  if (role == NetworkRole::kActor || role == NetworkRole::kActorTarget) {
    return Layout(m.actor_arch, "", 0);
  }
  std::vector<ParameterInfo> out = Layout(m.critic_arch, "q1.", 0);
  for (auto& p : Layout(m.critic_arch, "q2.", m.critic_size())) out.push_back(std::move(p));
  return out;
}

}  // namespace uavrelay::rl
