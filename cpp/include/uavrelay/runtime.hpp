// The process-wide settings of the core library: the OpenBLAS kernels and
// threads, and the switch of the vectorised coverage kernels. Each is one
// setting for the whole process (one copy of the core), so a caller sets it
// once at start-up, outside parallel regions. The agents' settings (LibTorch
// threads, the allocator) are in uavrelay/rl/runtime.hpp.
//
// BLAS. The PCA's Gram products and LibTorch's matrix products (most of an
// agent update's time) run on the system BLAS, OpenBLAS
// (scripts/install-deps.sh), which the core links. OpenBLAS built with
// DYNAMIC_ARCH, as Debian's is, picks its kernels by CPU when it loads, or by
// the OPENBLAS_CORETYPE environment variable, and kernels for different
// instruction sets round differently: a training run repeats bit for bit only
// with the same kernels. run.json records them (BlasCore). OpenBLAS keeps its
// own thread pool, which neither OpenMP nor at::set_num_threads reaches.
//
// SIMD. The library carries a scalar path of the coverage map's inner loop
// (the walk along each terrain profile, single and Bullington diffraction)
// and, on x86-64, vectorised kernels for `none`, `single` and `bullington`
// diffraction: a profile walk that does the scalar walk's arithmetic four
// (AVX2) or eight (AVX-512) points at a time, with bit-identical maxima, and a
// per-row finish (J(v), Bullington, path loss) four cells at a time with its
// own log10 and exp. A map from the vectorised path equals the scalar one to
// within one float32 rounding step (tests/cpp/coverage/simd_test.cpp), so the
// choice changes speed only; docs/performance.md gives the speed-up. The
// vectorised path runs when the CPU supports AVX2 and FMA (AVX-512F for the
// eight-lane walk), unless the environment variable UAVRELAY_SIMD is "off" or
// "0" (scalar) or "avx2" (no AVX-512) when the library first asks, or
// SetSimdEnabled(false) is called. Thread-safe; takes effect for coverage maps
// started afterwards. `deygout` always runs scalar.
#pragma once

#include <string>

namespace uavrelay {

// ---- BLAS ------------------------------------------------------------------

// The OpenBLAS kernel set in use ("Haswell", "SkylakeX", ...), as
// openblas_get_corename() reports it.
std::string BlasCore();

// OpenBLAS's thread count for the process (openblas_set_num_threads);
// threads >= 1, else std::invalid_argument naming `threads`.
void SetBlasThreads(int threads);
int BlasThreads();  // openblas_get_num_threads()

// OpenBLAS on one thread for the lifetime of the guard when `active` and it
// runs on more, restored afterwards. Loops that run their own threads (the
// environments of VectorEnvironment) hold one: OpenBLAS's workers spin after a
// product and take the cores from the loop's other threads. Process-wide, so
// another thread relying on multi-threaded OpenBLAS meanwhile gets one.
class SingleThreadedBlas {
 public:
  explicit SingleThreadedBlas(bool active);
  ~SingleThreadedBlas();
  SingleThreadedBlas(const SingleThreadedBlas&) = delete;
  SingleThreadedBlas& operator=(const SingleThreadedBlas&) = delete;

 private:
  int saved_;  // the thread count to restore; 0 = nothing to restore
};

// ---- SIMD coverage kernels ---------------------------------------------------

void SetSimdEnabled(bool enabled);
bool SimdEnabled();
// True when this build and CPU can run the AVX2 walk (cpp/src/radio/
// profile_walk.cpp, beside the kernels it detects).
bool SimdAvailable();
// "avx512", "avx2" or "scalar": the kernel coverage maps use now.
const char* SimdKernel();

}  // namespace uavrelay
