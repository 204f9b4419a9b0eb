// The core's process-wide settings (runtime.hpp): OpenBLAS's thread count
// and the single-thread guard VectorEnvironment holds, the kernels' name,
// and the SIMD switch of the coverage kernels.
#include "uavrelay/runtime.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "test_messages.hpp"

namespace uavrelay {
namespace {

using uavrelay::test::MessageOf;

TEST(RuntimeTest, BlasThreadsAndTheSingleThreadGuard) {
  EXPECT_FALSE(BlasCore().empty());  // OpenBLAS (scripts/install-deps.sh)
  const int before = BlasThreads();
  SetBlasThreads(2);
  EXPECT_EQ(BlasThreads(), 2);
  {
    const SingleThreadedBlas guard(/*active=*/true);
    EXPECT_EQ(BlasThreads(), 1);
  }
  EXPECT_EQ(BlasThreads(), 2);  // restored
  {
    const SingleThreadedBlas guard(/*active=*/false);
    EXPECT_EQ(BlasThreads(), 2);
  }
  EXPECT_EQ(MessageOf<std::invalid_argument>([] { SetBlasThreads(0); }),
            "threads: must be >= 1, got 0");
  SetBlasThreads(before);
}

TEST(RuntimeTest, TheSimdSwitchSelectsTheScalarKernel) {
  const bool before = SimdEnabled();
  SetSimdEnabled(false);
  EXPECT_FALSE(SimdEnabled());
  EXPECT_STREQ(SimdKernel(), "scalar");
  SetSimdEnabled(true);
  EXPECT_TRUE(SimdEnabled());
  const std::string kernel = SimdKernel();
  if (SimdAvailable()) {
    EXPECT_TRUE(kernel == "avx2" || kernel == "avx512") << kernel;
  } else {
    EXPECT_EQ(kernel, "scalar");
  }
  SetSimdEnabled(before);
}

}  // namespace
}  // namespace uavrelay
