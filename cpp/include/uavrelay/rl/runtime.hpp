// The agents' process-wide settings: LibTorch's and OpenBLAS's compute
// threads and the allocators an update runs on. Each is one setting for the
// whole process, so a caller sets it once at start-up, outside parallel
// regions; the core's own settings (OpenBLAS kernels, SIMD) are in
// uavrelay/runtime.hpp.
//
// Who calls what: the Trainer tunes the allocators when it is built
// (train.tune_allocator, default true; the CLI and uavrelay.train run a
// Trainer), and a Td3Agent sets the compute threads from agent.threads
// unless they were set already. A program that embeds a Td3Agent without a
// Trainer calls TuneAllocator() itself if it wants the update speed that
// `make bench` measures (docs/training.md, "Process-wide settings"); building
// an agent leaves the heap as it is.
#pragma once

namespace uavrelay::rl {

// Compute threads of the process for LibTorch (at::set_num_threads, which
// also sets the calling thread's OpenMP default, read by core components
// given num_threads = 0), OpenBLAS (SetBlasThreads, runtime.hpp) and the
// agents' element-wise loops. threads = 0 picks kDefaultComputeThreads;
// negative is std::invalid_argument naming `threads`.
void SetComputeThreads(int threads);
int ComputeThreads();  // 0 until set

// Chosen by measurement on the 2-core development machine
// (docs/performance.md, bench/etd3_update_bench.cpp).
inline constexpr int kDefaultComputeThreads = 1;

// Tunes the process's allocators for autograd, once: glibc malloc's
// M_MMAP_THRESHOLD 32 MiB and M_TRIM_THRESHOLD 1 GiB, so freed blocks up to
// 32 MiB stay in the heap for reuse, and LibTorch's CPU allocator replaced
// by a caching one that keeps freed blocks of 1 MiB and more for reuse
// (glibc maps larger blocks than 32 MiB afresh whatever the thresholds).
// Autograd allocates an update's activations, gradients and optimizer
// temporaries afresh (MBs to 100s of MB each); otherwise they go back to the
// kernel when freed and are faulted in again at the next update, which
// halves the update rate at 16 x 16 maps and costs two thirds of it at
// 64 x 64 (docs/performance.md). The cost: a process keeps up to 1 GiB of
// freed heap plus the largest set of large tensors it once had live at the
// same time (for Python users: also those of `torch` in the same process).
// Does nothing when the environment sets UAVRELAY_MALLOC=default, without
// glibc, or under a sanitizer (which keeps its own allocator; ASan: the
// thresholds neither). Returns whether the thresholds were set (now or by
// an earlier call).
bool TuneAllocator();
// Whether TuneAllocator has tuned this process (without tuning it).
bool AllocatorTuned();

}  // namespace uavrelay::rl
