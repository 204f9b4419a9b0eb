// Proportional prioritized experience replay (Schaul et al. 2016,
// "Prioritized Experience Replay", section 3.3 and Algorithm 1), the
// replay of E-TD3 (paper Algorithm 1; docs/training.md).
//
// The storage, stacking and index rules of ReplayMemory (replay.hpp), plus a
// SumTree over the ring slots holding each sampleable transition's priority
//     p_i = (|delta_i| + epsilon)^alpha     (alpha 0.6, epsilon 1e-6)
// and 0 for slots that hold no sampleable transition (episode starts,
// transitions whose history was overwritten), so those are never drawn.
//   * New transitions get the running maximum of every priority assigned so
//     far (1.0 initially; it never decreases, as in Schaul et al. and the
//     OpenAI baselines).
//   * Sample draws P(i) = p_i / sum_k p_k, stratified: the total is cut into
//     `batch` equal segments and one uniform prefix is drawn in each.
//   * Importance weights w_i = (N P(i))^-beta / max_j w_j over the batch,
//     N = size(); beta follows BetaSchedule, linear from beta0 (0.4) to
//     beta_final (1.0) over `steps` Sample calls, then constant.
//   * UpdatePriorities sets p_i from the TD errors of a sampled batch. An
//     index appearing several times in one call is updated once, with the
//     largest |delta| among its entries. Indices of transitions overwritten
//     since sampling are skipped. Overwriting a slot replaces its priority.
//   * Priorities are clamped to [DBL_MIN, 1e250] so the total stays finite
//     and a sampleable transition keeps a positive probability.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "uavrelay/replay/replay.hpp"
#include "uavrelay/replay/sum_tree.hpp"

namespace uavrelay {

// beta(t) = beta0 + (beta_final - beta0) * min(1, t / steps), t = Sample
// calls so far; steps 0 means beta_final from the first call.
struct BetaSchedule {
  double beta0 = 0.4;           // in [0, 1]
  double beta_final = 1.0;      // in [0, 1]
  std::int64_t steps = 100000;  // >= 0

  double Value(std::int64_t t) const;
  void Validate() const;  // std::invalid_argument naming the field and value
};

struct PrioritizedReplayOptions {
  double alpha = 0.6;     // priority exponent, in [0, 10] (0: uniform)
  double epsilon = 1e-6;  // added to |delta|, > 0 and finite
  BetaSchedule beta;

  void Validate() const;  // std::invalid_argument naming the field and value
};

class PrioritizedReplayMemory : public ReplayMemory {
 public:
  explicit PrioritizedReplayMemory(const ReplayOptions& options,
                                   const PrioritizedReplayOptions& prioritized = {});

  bool prioritized() const override { return true; }
  const PrioritizedReplayOptions& prioritized_options() const { return prioritized_; }

  // Stratified proportional draw; out.weights holds the normalised
  // importance weights; advances the beta schedule by one call. Throws as
  // ReplayMemory::Sample.
  void Sample(int batch, std::mt19937_64& rng, ReplayBatch& out) override;

  // See the header comment; validates every entry before changing anything.
  void UpdatePriorities(const std::int64_t* indices, const float* td_errors,
                        std::size_t n) override;
  using ReplayMemory::UpdatePriorities;

  // (|delta| + epsilon)^alpha, clamped (see above).
  double PriorityOf(double td_error) const;
  // Stored priority of an absolute index (0 when it is not sampleable).
  double priority(std::int64_t index) const;
  double total_priority() const { return tree_.Total(); }
  // Largest stored priority, and the running max new transitions get.
  double max_stored_priority() const { return tree_.Max(); }
  double max_priority() const { return max_priority_; }
  // beta of the next Sample call, and Sample calls so far.
  double beta() const { return prioritized_.beta.Value(sample_calls_); }
  std::int64_t sample_calls() const { return sample_calls_; }

  // The storage, options, priorities, running max and schedule position.
  void Save(ByteWriter& out) const override;
  static PrioritizedReplayMemory Load(ByteReader& in);

 protected:
  void AfterWrite(std::int64_t absolute) override;

 private:
  PrioritizedReplayMemory(ReplayMemory&& storage, const PrioritizedReplayOptions& prioritized);
  static PrioritizedReplayMemory LoadBody(ByteReader& in);
  friend std::unique_ptr<ReplayMemory> LoadReplayMemory(ByteReader& in);

  PrioritizedReplayOptions prioritized_;
  SumTree tree_;
  double max_priority_ = 1.0;
  std::int64_t sample_calls_ = 0;
  std::vector<double> weight_scratch_;  // Sample's unnormalised weights
};

// Loads what ReplayMemory::Save or PrioritizedReplayMemory::Save wrote, as
// the kind it was (throws uavrelay::Error through the reader when malformed).
std::unique_ptr<ReplayMemory> LoadReplayMemory(ByteReader& in);

}  // namespace uavrelay
