// The one rule for every `num_threads` option of the library (coverage
// maps, VectorEnvironment, the scenario oracle): 0 means OpenMP's default,
// otherwise 1 .. kMaxThreads. The upper bound exists because OpenMP aborts
// the whole process when asked for 2^31 threads.
#pragma once

#include <stdexcept>
#include <string>

namespace uavrelay {

inline constexpr int kMaxThreads = 1024;

// Throws std::invalid_argument naming `name` unless 0 <= n <= kMaxThreads.
inline void RequireThreadCount(const std::string& name, int n) {
  if (n < 0) {
    throw std::invalid_argument(name + ": must be >= 0, got " + std::to_string(n));
  }
  if (n > kMaxThreads) {
    throw std::invalid_argument(name + ": must be <= " + std::to_string(kMaxThreads) + ", got " +
                                std::to_string(n));
  }
}

}  // namespace uavrelay
