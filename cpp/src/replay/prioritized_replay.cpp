#include "uavrelay/replay/prioritized_replay.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "random_bits.hpp"
#include "uavrelay/error.hpp"
#include "uavrelay/io/byte_stream.hpp"

namespace uavrelay {
namespace {

constexpr double kMinPriority = std::numeric_limits<double>::min();
constexpr double kMaxPriority = 1e250;
constexpr double kMaxAlpha = 10.0;

void RequireUnit(const char* field, double v) {
  if (!(v >= 0.0 && v <= 1.0)) {
    throw std::invalid_argument(std::string(field) + ": must be in [0, 1], got " + FormatValue(v));
  }
}

}  // namespace

// ---- options ----------------------------------------------------------------

double BetaSchedule::Value(std::int64_t t) const {
  if (steps <= 0 || t >= steps) return beta_final;
  if (t <= 0) return beta0;
  return beta0 + (beta_final - beta0) * (static_cast<double>(t) / static_cast<double>(steps));
}

void BetaSchedule::Validate() const {
  RequireUnit("beta.beta0", beta0);
  RequireUnit("beta.beta_final", beta_final);
  if (steps < 0) {
    throw std::invalid_argument("beta.steps: must be >= 0, got " + std::to_string(steps));
  }
}

void PrioritizedReplayOptions::Validate() const {
  if (!(alpha >= 0.0 && alpha <= kMaxAlpha)) {
    throw std::invalid_argument("alpha: must be in [0, 10], got " + FormatValue(alpha));
  }
  RequirePositive("epsilon", epsilon);
  beta.Validate();
}

// ---- memory -------------------------------------------------------------------

PrioritizedReplayMemory::PrioritizedReplayMemory(const ReplayOptions& options,
                                                 const PrioritizedReplayOptions& prioritized)
    : ReplayMemory(options), prioritized_(prioritized), tree_(options.capacity) {
  prioritized_.Validate();
}

PrioritizedReplayMemory::PrioritizedReplayMemory(ReplayMemory&& storage,
                                                 const PrioritizedReplayOptions& prioritized)
    : ReplayMemory(std::move(storage)), prioritized_(prioritized), tree_(options().capacity) {
  prioritized_.Validate();
}

double PrioritizedReplayMemory::PriorityOf(double td_error) const {
  const double p = std::pow(std::abs(td_error) + prioritized_.epsilon, prioritized_.alpha);
  return std::clamp(p, kMinPriority, kMaxPriority);
}

double PrioritizedReplayMemory::priority(std::int64_t index) const {
  return IsSampleable(index) ? tree_.Get(SlotOf(index)) : 0.0;
}

void PrioritizedReplayMemory::AfterWrite(std::int64_t a) {
  tree_.Set(SlotOf(a), IsSampleable(a) ? max_priority_ : 0.0);
  // The overwritten slot may have been the history of the oldest ones.
  const std::int64_t lo = oldest();
  const std::int64_t hi = std::min(lo + options().stack_depth, a);
  for (std::int64_t b = lo; b < hi; ++b) {
    const std::int64_t slot = SlotOf(b);
    if (tree_.Get(slot) != 0.0 && !IsSampleable(b)) tree_.Set(slot, 0.0);
  }
}

void PrioritizedReplayMemory::Sample(int batch, std::mt19937_64& rng, ReplayBatch& out) {
  const std::int64_t n = CheckBatch(batch);
  out.Resize(batch, options());
  const double total = tree_.Total();
  const double segment = total / batch;
  const double beta = prioritized_.beta.Value(sample_calls_);
  double max_weight = 0.0;
  std::vector<double>& w = weight_scratch_;
  w.resize(batch);
  for (int b = 0; b < batch; ++b) {
    const double u = std::min((b + internal::Uniform01(rng)) * segment, total);
    const std::int64_t slot = tree_.Find(u);
    const std::int64_t a = AbsoluteOf(slot);
    if (!IsSampleable(a)) {
      throw std::logic_error("PrioritizedReplayMemory: slot " + std::to_string(slot) +
                             " has a priority but no sampleable transition");
    }
    Gather(a, b, out);
    const double prob = tree_.Get(slot) / total;
    w[b] = std::pow(static_cast<double>(n) * prob, -beta);
    max_weight = std::max(max_weight, w[b]);
  }
  for (int b = 0; b < batch; ++b) {
    out.weights[b] = static_cast<float>(w[b] / max_weight);
  }
  ++sample_calls_;
}

void PrioritizedReplayMemory::UpdatePriorities(const std::int64_t* indices, const float* td_errors,
                                               std::size_t n) {
  // Validate everything first (ReplayMemory's checks), then keep the live
  // indices with their largest |delta|.
  std::vector<std::pair<std::int64_t, double>> live;
  live.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const bool alive = CheckIndex(indices[i]);
    if (!std::isfinite(td_errors[i])) {
      throw std::invalid_argument("td_errors[" + std::to_string(i) + "]: must be finite, got " +
                                  FormatValue(td_errors[i]));
    }
    if (alive) live.emplace_back(indices[i], std::abs(td_errors[i]));
  }
  std::sort(live.begin(), live.end());  // by index, then |delta| ascending
  for (std::size_t i = 0; i < live.size(); ++i) {
    if (i + 1 < live.size() && live[i + 1].first == live[i].first) continue;
    const double p = PriorityOf(live[i].second);
    tree_.Set(SlotOf(live[i].first), p);
    max_priority_ = std::max(max_priority_, p);
  }
}

// ---- serialisation ------------------------------------------------------------

void PrioritizedReplayMemory::Save(ByteWriter& out) const {
  SaveStorage(out, kPrioritizedKind);
  out.F64(prioritized_.alpha);
  out.F64(prioritized_.epsilon);
  out.F64(prioritized_.beta.beta0);
  out.F64(prioritized_.beta.beta_final);
  out.I64(prioritized_.beta.steps);
  out.F64(max_priority_);
  out.I64(sample_calls_);
  const std::int64_t held = std::min(steps_written(), options().capacity);
  std::vector<double> leaves(static_cast<std::size_t>(held));
  for (std::int64_t s = 0; s < held; ++s) leaves[s] = tree_.Get(s);
  out.F64Array(leaves.data(), leaves.size());
}

PrioritizedReplayMemory PrioritizedReplayMemory::LoadBody(ByteReader& in) {
  ReplayMemory storage = LoadStorage(in);
  PrioritizedReplayOptions o;
  o.alpha = in.F64("per alpha");
  o.epsilon = in.F64("per epsilon");
  o.beta.beta0 = in.F64("per beta0");
  o.beta.beta_final = in.F64("per beta_final");
  o.beta.steps = in.I64("per beta steps");
  try {
    o.Validate();
  } catch (const std::invalid_argument& e) {
    in.Fail(std::string("bad prioritized replay options: ") + e.what());
  }
  PrioritizedReplayMemory m(std::move(storage), o);
  m.max_priority_ = in.F64("per max_priority");
  m.sample_calls_ = in.I64("per sample_calls");
  if (!(m.max_priority_ >= kMinPriority && m.max_priority_ <= kMaxPriority) ||
      m.sample_calls_ < 0) {
    in.Fail("bad prioritized replay counters (max priority " + FormatValue(m.max_priority_) +
            ", sample calls " + std::to_string(m.sample_calls_) + ")");
  }
  const std::int64_t held = std::min(m.steps_written(), m.options().capacity);
  std::vector<double> leaves(static_cast<std::size_t>(held));
  in.F64Array(leaves.data(), leaves.size(), "per priorities");
  for (std::int64_t s = 0; s < held; ++s) {
    const double p = leaves[s];
    const bool sampleable = m.IsSampleable(m.AbsoluteOf(s));
    const bool ok = sampleable ? (p >= kMinPriority && p <= m.max_priority_) : p == 0.0;
    if (!ok) {
      in.Fail("bad priority " + FormatValue(p) + " at replay slot " + std::to_string(s));
    }
    m.tree_.Set(s, p);
  }
  return m;
}

PrioritizedReplayMemory PrioritizedReplayMemory::Load(ByteReader& in) {
  if (ReadKind(in) != kPrioritizedKind) {
    in.Fail("the replay memory is uniform; load it as ReplayMemory");
  }
  return LoadBody(in);
}

std::unique_ptr<ReplayMemory> LoadReplayMemory(ByteReader& in) {
  using P = PrioritizedReplayMemory;  // friend: reaches the protected parts
  if (P::ReadKind(in) == P::kPrioritizedKind) {
    return std::make_unique<P>(P::LoadBody(in));
  }
  return std::make_unique<ReplayMemory>(P::LoadStorage(in));
}

}  // namespace uavrelay
