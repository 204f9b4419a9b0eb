// Internal: the update-to-data ratio (agent.updates_per_step, a real
// number > 0): after n transitions past the warm-up a run has made
// UpdatesAfter(n, r) = floor(n r) critic updates (floor(n r + 1e-9), so that
// decimal ratios such as 0.1 reach 1 at n = 10 despite rounding), so the
// n-th transition is followed by UpdatesAfter(n, r) - UpdatesAfter(n - 1, r)
// updates: 0.25 gives one after every 4th transition, an integer k gives k
// after each (docs/training.md). No LibTorch.
#pragma once

#include <cmath>
#include <cstdint>

namespace uavrelay::rl::internal {

inline std::int64_t UpdatesAfter(std::int64_t transitions, double ratio) {
  return static_cast<std::int64_t>(std::floor(static_cast<double>(transitions) * ratio + 1e-9));
}

// Whether the ratio is a whole number (the updates then need no count).
inline bool WholeRatio(double ratio) { return ratio == std::floor(ratio); }

}  // namespace uavrelay::rl::internal
