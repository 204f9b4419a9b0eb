#include "radio/profile_walk.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "radio/profile_walk_scalar.hpp"
#include "uavrelay/runtime.hpp"

namespace uavrelay {
namespace internal {

namespace {

// UAVRELAY_SIMD=avx2 keeps the four-lane kernels on an AVX-512 CPU.
bool Avx512WantedByEnvironment() {
  const char* value = std::getenv("UAVRELAY_SIMD");
  return value == nullptr || std::strcmp(value, "avx2") != 0;
}

}  // namespace

ProfileMaxima WalkInteriorProfileScalar(const ProfileWalk& w) {
  ProfileMaxima m;
  for (int k = 1; k < w.segments; ++k) WalkPoint(w, k, /*clamp=*/false, &m);
  return m;
}

const double* Reciprocals(int n) {
  thread_local std::vector<double> table(1, 0.0);
  if (static_cast<int>(table.size()) <= n) {
    const int old = static_cast<int>(table.size());
    table.resize(std::max(n + 1, 2 * old));
    for (int k = old; k < static_cast<int>(table.size()); ++k) table[k] = 1.0 / k;
  }
  return table.data();
}

ProfileMaxima WalkClampedProfile(const ProfileWalk& w) {
  ProfileMaxima m;
  for (int k = 1; k < w.segments; ++k) WalkPoint(w, k, /*clamp=*/true, &m);
  return m;
}

#ifndef UAVRELAY_HAVE_AVX2_WALK
bool Avx2WalkAvailable() { return false; }
bool Avx512WalkAvailable() { return false; }
void SetAvx512Allowed(bool) {}
ProfileMaxima WalkInteriorProfileAvx2(const ProfileWalk& w, const double*) {
  return WalkInteriorProfileScalar(w);
}
#else
bool Avx2WalkAvailable() {
  static const bool available = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return available;
}
std::atomic<bool>& Avx512Switch() {
  static std::atomic<bool> allowed{Avx512WantedByEnvironment()};
  return allowed;
}
bool Avx512WalkAvailable() {
  static const bool available = Avx2WalkAvailable() && __builtin_cpu_supports("avx512f");
  return available && Avx512Switch().load(std::memory_order_relaxed);
}
void SetAvx512Allowed(bool allowed) { Avx512Switch().store(allowed); }
#endif

ProfileMaxima WalkInteriorProfile(const ProfileWalk& w) {
  if (Avx2WalkAvailable() && SimdEnabled()) {
    return WalkInteriorProfileAvx2(w);
  }
  return WalkInteriorProfileScalar(w);
}

}  // namespace internal

const char* SimdKernel() {
  if (!internal::Avx2WalkAvailable() || !SimdEnabled()) return "scalar";
  return internal::Avx512WalkAvailable() ? "avx512" : "avx2";
}

bool SimdAvailable() { return internal::Avx2WalkAvailable(); }

}  // namespace uavrelay
