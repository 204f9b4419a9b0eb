// The BLAS kernels the process runs.
//
// LibTorch sends its matrix products, most of an agent update's time, to the
// system BLAS, OpenBLAS (scripts/install-deps.sh). OpenBLAS built with
// DYNAMIC_ARCH, as Debian's is, picks its kernels by CPU when it loads, or by
// the OPENBLAS_CORETYPE environment variable, and kernels for different
// instruction sets round differently: a training run repeats bit for bit only
// with the same kernels. run.json records them.
#pragma once

#include <string>

namespace uavrelay {

// The OpenBLAS kernel set in use ("Haswell", "SkylakeX", ...), as
// openblas_get_corename() reports it.
std::string BlasCore();

}  // namespace uavrelay
