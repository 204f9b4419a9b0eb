// The memory a training run will need, estimated before it allocates
// anything large, and the check that refuses a run the machine cannot hold.
//
// replay: capacity x bytes per slot (ReplayMemory stores each frame once:
// frame, vector, action, reward and two flags; docs/training.md), plus for
// prioritized replay the sum tree's 32 bytes per leaf (leaves = capacity
// rounded up to a power of two); networks: 4-byte parameters x 5 (the
// parameters, their gradients, Adam's two moments and the target copies).
// Activations and the environment are small beside these and not counted.
// bench/scaling.py measures the replay part against the peak RSS of real
// runs (docs/performance.md, "How the costs grow").
#pragma once

#include <cstdint>
#include <string>

#include "uavrelay/replay/replay.hpp"

namespace uavrelay {

struct MemoryEstimate {
  std::uint64_t replay_bytes = 0;
  std::uint64_t network_bytes = 0;
  std::uint64_t bytes_per_transition = 0;  // replay slot, sum tree included
  std::uint64_t total_bytes() const { return replay_bytes + network_bytes; }
};

MemoryEstimate EstimateTrainingMemory(const ReplayOptions& replay, bool prioritized,
                                      std::int64_t parameter_count);

// Memory the system can give a new allocation now: MemAvailable of
// /proc/meminfo, else free physical pages (sysconf). 0 when unknown.
std::uint64_t AvailableMemoryBytes();

// Throws std::invalid_argument naming agent.replay_capacity when
// estimate.total_bytes() exceeds available_bytes (skipped when 0: unknown),
// with the estimate, what is available, and the largest capacity that fits.
void RequireMemoryFits(const MemoryEstimate& estimate, std::int64_t capacity,
                       std::uint64_t available_bytes);

// "1.5 GiB", "730.2 MiB", "12 KiB".
std::string FormatBytes(std::uint64_t bytes);

}  // namespace uavrelay
