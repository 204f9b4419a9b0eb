#include "uavrelay/replay/memory_estimate.hpp"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "uavrelay/replay/sum_tree.hpp"

namespace uavrelay {

namespace {

std::uint64_t NextPowerOfTwo(std::uint64_t n) {
  std::uint64_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

constexpr std::uint64_t kCopiesPerParameter = 5;  // params, grads, m, v, target

}  // namespace

MemoryEstimate EstimateTrainingMemory(const ReplayOptions& replay, bool prioritized,
                                      std::int64_t parameter_count) {
  MemoryEstimate e;
  const std::uint64_t slot = replay.bytes_per_slot();
  const auto capacity = static_cast<std::uint64_t>(replay.capacity < 0 ? 0 : replay.capacity);
  e.replay_bytes = capacity * slot;
  e.bytes_per_transition = slot;
  if (prioritized) {
    const std::uint64_t tree = NextPowerOfTwo(capacity) * SumTree::kBytesPerLeaf;
    e.replay_bytes += tree;
    e.bytes_per_transition += capacity ? (tree + capacity - 1) / capacity : 0;
  }
  e.network_bytes = static_cast<std::uint64_t>(parameter_count < 0 ? 0 : parameter_count) *
                    sizeof(float) * kCopiesPerParameter;
  return e;
}

std::uint64_t AvailableMemoryBytes() {
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  std::uint64_t value = 0;
  std::string unit;
  while (meminfo >> key >> value >> unit) {
    if (key == "MemAvailable:") return value * 1024;  // kB
  }
  const long pages = sysconf(_SC_AVPHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  return pages > 0 && page > 0 ? static_cast<std::uint64_t>(pages) * page : 0;
}

std::string FormatBytes(std::uint64_t bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB"};
  double v = static_cast<double>(bytes);
  int u = 0;
  while (v >= 1024.0 && u < 5) {
    v /= 1024.0;
    ++u;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, u == 0 ? "%.0f %s" : "%.1f %s", v, units[u]);
  return buf;
}

void RequireMemoryFits(const MemoryEstimate& estimate, std::int64_t capacity,
                       std::uint64_t available_bytes) {
  if (available_bytes == 0 || estimate.total_bytes() <= available_bytes) return;
  std::ostringstream msg;
  msg << "agent.replay_capacity: " << capacity << " transitions need an estimated "
      << FormatBytes(estimate.replay_bytes) << " (" << estimate.bytes_per_transition
      << " B per transition) plus " << FormatBytes(estimate.network_bytes)
      << " for the networks, more than the " << FormatBytes(available_bytes)
      << " of memory available";
  if (available_bytes > estimate.network_bytes && estimate.bytes_per_transition > 0) {
    msg << "; at most about "
        << (available_bytes - estimate.network_bytes) / estimate.bytes_per_transition
        << " transitions fit";
  }
  throw std::invalid_argument(msg.str());
}

}  // namespace uavrelay
