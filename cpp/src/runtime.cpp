// The core's process-wide settings (runtime.hpp): OpenBLAS's kernels and
// threads, and the SIMD switch. The CPU checks behind SimdAvailable and
// SimdKernel live with the kernels (cpp/src/radio/profile_walk.cpp).
#include "uavrelay/runtime.hpp"

#include <cblas.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace uavrelay {

namespace {

bool SimdWantedByEnvironment() {
  const char* value = std::getenv("UAVRELAY_SIMD");
  return value == nullptr || (std::strcmp(value, "off") != 0 && std::strcmp(value, "0") != 0);
}

std::atomic<bool>& SimdSwitch() {
  static std::atomic<bool> enabled{SimdWantedByEnvironment()};
  return enabled;
}

}  // namespace

std::string BlasCore() {
  const char* name = openblas_get_corename();
  return name == nullptr ? "" : name;
}

void SetBlasThreads(int threads) {
  if (threads < 1) {
    throw std::invalid_argument("threads: must be >= 1, got " + std::to_string(threads));
  }
  openblas_set_num_threads(threads);
}

int BlasThreads() { return openblas_get_num_threads(); }

SingleThreadedBlas::SingleThreadedBlas(bool active)
    : saved_(active ? openblas_get_num_threads() : 0) {
  if (saved_ > 1) openblas_set_num_threads(1);
}

SingleThreadedBlas::~SingleThreadedBlas() {
  if (saved_ > 1) openblas_set_num_threads(saved_);
}

void SetSimdEnabled(bool enabled) { SimdSwitch().store(enabled); }

bool SimdEnabled() { return SimdSwitch().load(std::memory_order_relaxed); }

}  // namespace uavrelay
