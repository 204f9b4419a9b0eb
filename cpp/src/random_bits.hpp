// Internal, below every module: draws from the caller's std::mt19937_64 by
// its raw 64-bit outputs only (no std:: distributions, whose algorithms
// differ between standard libraries), so a seed gives the same scenarios,
// exploration and replay batches everywhere.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace uavrelay::internal {

// Uniform in [0, 1), 53 random bits.
inline double Uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// Uniform in [0, n), n >= 1, unbiased (rejects the low 2^64 mod n values).
inline std::uint64_t UniformIndex(std::mt19937_64& rng, std::uint64_t n) {
  const std::uint64_t threshold = (0 - n) % n;
  for (;;) {
    const std::uint64_t r = rng();
    if (r >= threshold) return r % n;
  }
}

// Standard normal by Box-Muller from two uniforms (one value per call).
inline double StandardNormal(std::mt19937_64& rng) {
  const double r = std::sqrt(-2.0 * std::log(1.0 - Uniform01(rng)));
  return r * std::cos(6.283185307179586476925286766559 * Uniform01(rng));
}

}  // namespace uavrelay::internal
