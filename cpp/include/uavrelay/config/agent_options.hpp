// Options of the TD3, TD3-PCA and E-TD3 agents (no LibTorch).
//
// TD3 is Fujimoto, van Hoof and Meger, "Addressing Function Approximation
// Error in Actor-Critic Methods" (ICML 2018): target policy smoothing
// (policy_noise 0.2 clipped at noise_clip 0.5), clipped double-Q, actor and
// target networks updated every policy_delay = 2 critic updates, Polyak
// tau = 0.005, Gaussian exploration noise 0.1, uniform random actions for a
// warm-up period. The networks are Table 1 of the paper
// (Viana et al.; docs/training.md). The
// paper's per-algorithm hyper-parameters are its Table 3:
//
//                   td3      td3_pca   etd3
//   actor_lr        1e-3     1e-3      1e-5
//   critic_lr       4e-4     5e-4      6.4e-4
//   gamma           0.99     0.95      0.95
//   batch_size      100      100       100
//   tau             0.005    0.005     0.005
//
// With them no variant learns the relay task (docs/learning.md), so the
// defaults are one setting for all three that does: Fujimoto's rates and
// batch, gamma 0.99, the actor's saturation penalty and a warm-up whose
// random actions are held for 10 steps. Table 3 is kept as
// written in configs/paper.yaml and configs/paper-printed.yaml.
//
// E-TD3 (the paper's Algorithm 1) adds, each a separate switch so that an
// ablation is one line: the stacked observation (observation: pca_stack),
// proportional prioritized replay (per: true; Schaul et al. 2016, alpha 0.6,
// beta 0.4 -> 1), the Huber critic loss of Algorithm 1 (huber: true,
// huber_delta 1) and exploration noise decaying over episodes
// (noise_decay 0.99 per episode, floor noise_min 0.01). Values the paper
// does not give are ours and marked so below.
//
// YAML (the `agent:` section of a configuration, configs/paper.yaml): a key
// `agent.<field>` applies to every algorithm, `agent.<algorithm>.<field>`
// (algorithm td3, td3_pca or etd3) to that one and wins over the former;
// nested mappings and dotted keys are the same key. Unknown keys are errors
// naming the full path.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "uavrelay/config/config_value.hpp"

namespace uavrelay {

struct AgentOptions {
  // td3 | td3_pca | etd3 (set by DefaultsFor / AgentOptionsFromYaml, not a
  // YAML key).
  std::string algorithm = "td3";
  // The observation the algorithm is trained on: raw | pca | pca_stack
  // (td3: raw, td3_pca: pca, etd3: pca_stack). The agent does not read it;
  // the trainer sets env.observation.mode from it.
  std::string observation = "raw";

  // docs/learning.md (Table 3: see above).
  double actor_lr = 3e-4;   // Adam (beta 0.9, 0.999, eps 1e-8, as PyTorch)
  double critic_lr = 3e-4;  // one Adam over both critics
  double gamma = 0.99;      // discount, [0, 1]
  int batch_size = 256;
  double tau = 0.005;  // Polyak factor: theta' <- tau theta + (1 - tau) theta'

  // Fujimoto et al. (actions are in [-1, 1], so the values are as printed).
  double policy_noise = 0.2;  // target policy smoothing sigma, >= 0
  double noise_clip = 0.5;    // |smoothing noise| <= noise_clip, >= 0
  int policy_delay = 2;       // critic updates per actor and target update
  // Exploration: Gaussian sigma on [-1, 1] actions. After n EndEpisode
  // calls the sigma is max(min(noise_min, exploration_noise),
  // exploration_noise * noise_decay^n); noise_decay 1 keeps it constant.
  double exploration_noise = 0.1;
  double noise_decay = 1.0;  // per episode, (0, 1]; etd3: 0.99 (ours)
  double noise_min = 0.01;   // floor of the decayed sigma (ours)
  // Actor saturation penalty (ours): the actor loss adds
  // preactivation_penalty * mean(u^2), u the actor's output before tanh,
  // so that the policy is pulled back from tanh's flat tails, where the
  // critic's gradient no longer reaches it. 0 is Fujimoto's TD3.
  double preactivation_penalty = 0.1;  // >= 0
  // What the replay stores as a transition's reward (ours): "none", the
  // environment's reward r; or "potential", r + gamma Phi(s') - Phi(s) with
  // Phi(s) = c3 r3(s) / (1 - gamma), the discounted value of hovering at s
  // (Ng, Harada and Russell 1999: the optimal policy is unchanged). The
  // learner then sees each step's change of the weakest user's power,
  // scaled by the horizon, instead of a level that a lagging target
  // network undervalues. Needs gamma < 1. Episode returns, evaluations and
  // episodes.csv keep the environment's reward.
  std::string reward_shaping = "none";

  // Critic loss per sample x = Q_i - y: x^2 (MSE, Fujimoto's F.mse_loss, no
  // 1/2 factor), or with huber the Huber loss of Algorithm 1: x^2 / 2 for
  // |x| <= huber_delta, else huber_delta (|x| - huber_delta / 2).
  bool huber = false;
  double huber_delta = 1.0;  // > 0

  // Proportional prioritized replay, used by the trainer's replay memory:
  // priority (|delta| + per_eps)^per_alpha, importance weights with beta
  // annealed linearly from per_beta0 to 1 over per_beta_steps updates.
  bool per = false;
  double per_alpha = 0.6;
  double per_beta0 = 0.4;
  std::int64_t per_beta_steps = 50000;  // ours: the paper's 500 episodes x 100 steps
  double per_eps = 1e-6;

  // Table 1 (actor and critics alike): convolutions (out channels, square
  // kernel, stride) on the map image, flatten, concatenation with the
  // vector (and the action, for a critic), dense layers, then the output
  // (tanh for the actor, 1 unit for a critic); LeakyReLU(leaky_slope) after
  // every layer but the output. A map dimension smaller than a kernel is
  // zero-padded just enough for an output of 1 (cpp/src/rl/networks.hpp).
  // All three empty: no convolutions, the map is not an input (a dense
  // network on the vector, for env.observation.vector: relative).
  std::vector<int> conv_channels = {32, 64, 64};
  std::vector<int> conv_kernels = {4, 2, 1};
  std::vector<int> conv_strides = {2, 1, 1};
  std::vector<int> dense = {512, 256, 256};
  double leaky_slope = 0.01;  // section III

  // Trainer schedule (ours where the paper is silent).
  std::int64_t warmup_steps = 1000;  // uniform random actions first
  // During the warm-up a uniform random action is drawn at steps 1, 1 + k,
  // 1 + 2k, ... of each episode and held in between (k = warmup_hold_steps,
  // >= 1; ours). k = 1 is the textbook independent draw per step, whose
  // random walk stays near the start; with k = 10 the warm-up's flights
  // cover the area, so the critic sees the far positions too
  // (docs/learning.md).
  int warmup_hold_steps = 10;
  // Where the UAVs start in the episodes that begin inside the warm-up:
  // "env" (env.uavs.start's draw, above the BS by default), "random"
  // (uniform over the area and the height band, drawn from the trainer's
  // action stream: exploring starts; ours) or "mixed" (episodes 1, 3, ...
  // as env, 2, 4, ... random). Later episodes and every
  // evaluation start as env.uavs.start says. With "env" the warm-up rarely
  // reaches an oracle position 20 km or more from the start, and the
  // policy stops on a plateau short of it (docs/learning.md).
  std::string warmup_start = "random";
  std::int64_t replay_capacity = 100000;  // transitions
  // Critic updates per environment transition (the update-to-data ratio),
  // > 0: an integer k gives k updates after every transition past the
  // warm-up; a fraction r gives, after the n-th such transition,
  // floor(n r + 1e-9) - floor((n - 1) r + 1e-9) updates (0.25: one every 4
  // transitions), so n transitions have had floor(n r) updates exactly
  // (docs/training.md).
  double updates_per_step = 1.0;

  // Seeds the network initialisation and the target smoothing noise.
  std::uint64_t seed = 0;
  // LibTorch and BLAS compute threads for the process (SetComputeThreads in
  // uavrelay/rl/runtime.hpp); 0 picks the measured default.
  int threads = 0;

  // Throws std::invalid_argument naming the field and value, as
  // "agent.actor_lr: must be > 0, got -1".
  void Validate() const;
};

bool operator==(const AgentOptions& a, const AgentOptions& b);
inline bool operator!=(const AgentOptions& a, const AgentOptions& b) { return !(a == b); }

// "td3", "td3_pca", "etd3".
const std::vector<std::string>& AgentAlgorithms();

// The defaults and the switches of `algorithm`: td3 (observation raw),
// td3_pca (pca), etd3 (pca_stack, per, huber, noise_decay 0.99). Throws
// std::invalid_argument for another name.
AgentOptions DefaultsFor(const std::string& algorithm);

// DefaultsFor(algorithm), then the keys of the YAML text of an `agent:`
// section (the mapping under `agent:`, as Config::extra_sections["agent"]
// holds it; empty text keeps the defaults): agent.<field> first, then
// agent.<algorithm>.<field>, then Validate. Every key is type-checked, those
// of the other algorithms too. Throws std::invalid_argument naming the full
// path ("agent.etd3.actr_lr: unknown key (did you mean
// agent.etd3.actor_lr?)", "agent.batch_size: expected an integer, got '1.5' (line 1, column 1)").
AgentOptions AgentOptionsFromYaml(const std::string& yaml_text_of_agent_section,
                                  const std::string& algorithm);

// The resolved options as the YAML text of an `agent:` section (one
// agent.<field> per line, without `algorithm`); AgentOptionsFromYaml of it
// with the same algorithm gives back equal options.
std::string AgentOptionsToYaml(const AgentOptions& options);
// The resolved options as a mapping: "algorithm", then one entry per
// AgentOptionKeys() field in that order (what uavrelay.agent_options
// returns in Python).
ConfigValue AgentOptionsToValue(const AgentOptions& options);

// The YAML field names ("observation", "actor_lr", ...).
const std::vector<std::string>& AgentOptionKeys();

}  // namespace uavrelay
