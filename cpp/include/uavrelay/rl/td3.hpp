// The TD3 agent (Fujimoto, van Hoof and Meger, "Addressing Function
// Approximation Error in Actor-Critic Methods", ICML 2018), and with the
// options of agent_options.hpp the paper's TD3-PCA and E-TD3 (Algorithm 1 of
// Viana et al.). No LibTorch in this header: the
// networks and optimisers live behind a pimpl (cpp/src/rl/td3_impl.hpp; the
// update in td3.cpp, Save / Load and the parameter access in td3_io.cpp;
// the networks in networks.hpp).
//
// Networks (Table 1): an actor pi(s) in [-1, 1]^A (tanh) and twin critics
// Q1(s, a), Q2(s, a), each with its own convolution stack on the map image;
// target copies pi', Q1', Q2' start equal to them.
//
// Update(batch), one critic step and every policy_delay-th call an actor
// step, as Fujimoto's TD3.train:
//   a'  = clip(pi'(s') + clip(N(0, policy_noise), -noise_clip, noise_clip), -1, 1)
//   y   = r + gamma (1 - done) min(Q1'(s', a'), Q2'(s', a'))
//   L_c = mean_i w_i l(Q1(s_i, a_i) - y_i) + mean_i w_i l(Q2(s_i, a_i) - y_i)
//         l(x) = x^2 (MSE), or the Huber loss of Algorithm 1 with huber:
//         x^2 / 2 if |x| <= delta, else delta (|x| - delta / 2);
//         w_i: importance weights (1 without PER)
//   one Adam step on both critics (critic_lr);
//   every policy_delay calls: L_a = -mean_i Q1(s_i, pi(s_i)) with the
//   updated critic, one Adam step on the actor (actor_lr), then Polyak
//   theta' = tau theta + (1 - tau) theta' on all three targets.
// `done` is 1 for a true terminal state only: a time-limit truncation is
// not terminal (the target bootstraps).
//
// Exploration (Act with explore): pi(s) + N(0, sigma), clipped to [-1, 1],
// sigma = exploration_sigma(), which EndEpisode decays for E-TD3. Warm-up
// actions (RandomAction) are uniform in [-1, 1]; the trainer decides when.
//
// Speed: flat parameter, gradient and Adam buffers per network group (the
// actor; both critics together); LibTorch's ops and autograd over views of
// them, accumulating into the flat gradient buffers; one fused Adam
// and one lerp_ per group (networks.hpp). Compute threads and the
// allocators are process-wide (SetComputeThreads, TuneAllocator:
// uavrelay/rl/runtime.hpp). Not thread-safe; one agent per thread.
#pragma once

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "uavrelay/config/agent_options.hpp"

namespace uavrelay::rl {

// What the networks see: the map image (map_rows x map_cols, row-major), the
// position vector and the action. A map of several channels
// (Environment::map_channels()) stacks them along the rows: map_rows is
// map_channels * H, and the networks' first convolution takes map_channels
// input channels of H x map_cols.
struct ObservationShape {
  int map_rows = 0;
  int map_cols = 0;
  int vector_size = 0;   // >= 0
  int action_size = 0;   // >= 1
  int map_channels = 1;  // >= 1, divides map_rows
  bool operator==(const ObservationShape& o) const {
    return map_rows == o.map_rows && map_cols == o.map_cols && vector_size == o.vector_size &&
           action_size == o.action_size && map_channels == o.map_channels;
  }
};

// A mini-batch as contiguous row-major float arrays (not owned; B = size).
struct BatchView {
  int size = 0;                         // B >= 1
  const float* maps = nullptr;          // (B, rows, cols)
  const float* vectors = nullptr;       // (B, vector_size); may be null if 0
  const float* actions = nullptr;       // (B, action_size), in [-1, 1]
  const float* rewards = nullptr;       // (B)
  const float* dones = nullptr;         // (B), 1 = terminal, 0 otherwise
  const float* next_maps = nullptr;     // (B, rows, cols)
  const float* next_vectors = nullptr;  // (B, vector_size)
  const float* weights = nullptr;       // (B) importance weights; null = all 1
};

struct UpdateStats {
  double critic_loss = 0.0;  // L_c: the sum of both critics' weighted means
  bool actor_updated = false;
  double actor_loss = 0.0;       // L_a when actor_updated, else NaN
  double mean_q = 0.0;           // mean Q1(s, a) before the step
  double mean_target = 0.0;      // mean y
  std::vector<float> td_errors;  // |Q1(s_i, a_i) - y_i| before the step (PER priorities)
  std::vector<float> targets;    // y_i
};

enum class NetworkRole { kActor, kCritics, kActorTarget, kCriticTargets };

// One parameter tensor of a network group, within its flat vector.
// kCritics / kCriticTargets hold Q1's parameters then Q2's ("q1.conv0.weight").
// Layout of each network: cpp/src/rl/networks.hpp.
struct ParameterInfo {
  std::string name;  // "conv0.weight", "dense2.bias", "out.weight", "q2.out.bias"
  std::int64_t offset = 0;
  std::vector<std::int64_t> shape;
};

class Td3Agent {
 public:
  // Validates options and shape (std::invalid_argument naming the field),
  // builds and initialises the networks from options.seed (PyTorch's
  // default initialisation), copies them into the targets, and sets the
  // process's compute threads if SetComputeThreads was not called yet
  // (options.threads; 0 = the measured default; rl/runtime.hpp). It leaves
  // the process's allocators as they are: TuneAllocator (rl/runtime.hpp) is
  // the caller's choice, which the Trainer makes by default.
  Td3Agent(const AgentOptions& options, const ObservationShape& shape);
  ~Td3Agent();
  Td3Agent(Td3Agent&&) noexcept;
  Td3Agent& operator=(Td3Agent&&) noexcept;

  // pi(s) for one observation (map: map_rows * map_cols floats, vector:
  // vector_size), plus N(0, exploration_sigma()) per component when
  // explore, clipped to [-1, 1]. Noise draws come from `rng` (raw 64-bit
  // outputs, Box-Muller: the same numbers with any standard library).
  // uavrelay::Error when the actor's output is not finite (parameters that
  // overflow float32, as only a damaged or edited state has them).
  std::vector<float> Act(const float* map, const float* vector, bool explore, std::mt19937_64& rng);
  void Act(const float* map, const float* vector, bool explore, std::mt19937_64& rng,
           float* action);  // action_size floats, no allocation
  // pi(s) for n observations at once (maps: n * map_rows * map_cols floats,
  // vectors: n * vector_size, actions: n * action_size), one batched actor
  // pass; with explore, row i gets its own N(0, exploration_sigma()) draws,
  // taken from `rng` row by row (row 0 first), so n = 1 gives what Act
  // gives. uavrelay::Error as Act for a non-finite output.
  void ActBatch(const float* maps, const float* vectors, int n, bool explore, std::mt19937_64& rng,
                float* actions);
  // Uniform in [-1, 1]^A, for the warm-up (from rng's raw outputs).
  std::vector<float> RandomAction(std::mt19937_64& rng) const;

  // One TD3 update (see the top of this file). Throws std::invalid_argument
  // for a malformed batch, and uavrelay::Error when a loss is NaN or
  // infinite ("critic loss is nan at update 12: non-finite batch input
  // rewards[3] = nan"), before any parameter of that step changes (for the
  // actor loss, after the critic step of the same call). The trainer adds
  // the episode and step.
  UpdateStats Update(const BatchView& batch);

  // Ends an episode: exploration_sigma decays by noise_decay.
  void EndEpisode();
  double exploration_sigma() const;

  std::int64_t updates() const;        // critic updates so far
  std::int64_t actor_updates() const;  // actor (and target) updates so far
  std::int64_t episodes() const;       // EndEpisode calls
  // Trainable parameters: actor + both critics (targets not counted).
  std::int64_t parameter_count() const;
  // "actor: map 16 x 4, conv 1->32 k4 s2 pad (0, 0) -> 7 x 1, ...".
  std::string Describe() const;

  const AgentOptions& options() const;
  const ObservationShape& shape() const;

  // The whole state: networks, targets, Adam moments and step counts,
  // counters, episode count (the noise level) and the target-noise RNG, in
  // a checksummed binary (little-endian, "UAVRTD3" magic). Load checks the
  // format, checksum and that the network architecture and observation
  // shape equal this agent's (uavrelay::Error naming what differs); the
  // other options (learning rates, ...) stay this agent's. After Load, Act
  // and Update give what the saved agent would have given.
  void Save(std::string* bytes) const;
  void Load(const std::string& bytes);

  // Introspection (tests, tools): the flat parameters of a network group,
  // their layout, and deterministic network outputs for a batch.
  std::vector<float> Parameters(NetworkRole role) const;
  void SetParameters(NetworkRole role, const std::vector<float>& values);
  std::vector<ParameterInfo> ParameterLayout(NetworkRole role) const;
  // pi(s) (or pi'(s') with target) for `batch` observations: (batch, A).
  std::vector<float> ActorOutput(const float* maps, const float* vectors, int batch,
                                 bool target) const;
  // Q_{critic + 1}(s, a) (or the target copy) for `batch` samples.
  std::vector<float> QValues(const float* maps, const float* vectors, const float* actions,
                             int batch, int critic, bool target) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace uavrelay::rl
