// The agents' process-wide settings (rl/runtime.hpp): compute threads and
// the allocators.
#include "uavrelay/rl/runtime.hpp"

#include <ATen/Parallel.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <atomic>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "rl/caching_allocator.hpp"
#include "uavrelay/runtime.hpp"

namespace uavrelay::rl {

namespace {

std::atomic<int> g_threads{0};
std::atomic<bool> g_allocator_tuned{false};

}  // namespace

void SetComputeThreads(int threads) {
  if (threads < 0) {
    throw std::invalid_argument("threads: must be >= 0, got " + std::to_string(threads));
  }
  const int n = threads == 0 ? kDefaultComputeThreads : threads;
  at::set_num_threads(n);
  // OpenBLAS keeps its own thread pool, which at::set_num_threads does not reach.
  SetBlasThreads(n);
  g_threads.store(n);
}

int ComputeThreads() { return g_threads.load(); }

// Sanitized builds keep the sanitizer's allocator for LibTorch too.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define UAVRELAY_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define UAVRELAY_SANITIZED 1
#endif
#endif

bool TuneAllocator() {
  static const bool tuned = [] {
#ifdef __GLIBC__
    const char* setting = std::getenv("UAVRELAY_MALLOC");
    if (setting != nullptr && std::string(setting) == "default") return false;
    // Under AddressSanitizer mallopt returns 0.
    if (mallopt(M_MMAP_THRESHOLD, 32 << 20) != 1 || mallopt(M_TRIM_THRESHOLD, 1 << 30) != 1) {
      return false;
    }
#ifdef UAVRELAY_SANITIZED
    return true;
#else
    return internal::InstallCachingCpuAllocator();
#endif
#else
    return false;
#endif
  }();
  g_allocator_tuned.store(tuned);
  return tuned;
}

bool AllocatorTuned() { return g_allocator_tuned.load(); }

}  // namespace uavrelay::rl
