// Which implementation of the coverage map's inner loop (the walk along
// each terrain profile, single and Bullington diffraction) runs.
//
// The library carries a scalar path and, on x86-64, vectorised kernels for
// `none`, `single` and `bullington` diffraction: a profile walk that does the scalar
// walk's arithmetic four (AVX2) or eight (AVX-512) points at a time, with
// bit-identical maxima, and a per-row finish (J(v), Bullington, path loss)
// four cells at a time with its own log10 and exp. A map from the
// vectorised path equals the scalar one to within one float32 rounding step
// (tests/cpp/coverage/simd_test.cpp), so the choice changes speed only; docs/
// performance.md gives the speed-up.
//
// The vectorised path runs when the CPU supports AVX2 and FMA (AVX-512F for
// the eight-lane walk), unless the environment variable UAVRELAY_SIMD is
// "off" or "0" (scalar) or "avx2" (no AVX-512) when the library first asks,
// or SetSimdEnabled(false) is called. Thread-safe; takes effect for coverage
// maps started afterwards. `deygout` always runs scalar.
#pragma once

namespace uavrelay {

void SetSimdEnabled(bool enabled);
bool SimdEnabled();
// True when this build and CPU can run the AVX2 walk.
bool SimdAvailable();
// "avx512", "avx2" or "scalar": the kernel coverage maps use now.
const char* SimdKernel();

}  // namespace uavrelay
