// A caching CPU allocator for LibTorch (internal to uavrelay_rl).
//
// Autograd allocates an update's activations, gradients and optimizer
// temporaries afresh at every update, with the same sizes each time. glibc
// maps every block above 32 MiB (its largest mmap threshold) straight from
// the kernel and unmaps it when freed, so at the paper's scale (64 x 64
// maps: the first dense layer's weights and their gradient are 110 MB each)
// each update faults in and zeroes gigabytes of fresh pages: measured, more
// than half of an update's time (docs/performance.md, "The paper's scale").
//
// This allocator keeps freed blocks of at least kMinCachedBytes in free
// lists by size (rounded up to 4 KiB) and hands them out again (the smallest
// free block that fits, if it is at most a quarter larger); smaller
// blocks go to malloc, which keeps them in its heap (TuneAllocator, rl/runtime.hpp). Every
// block is 64-byte aligned, as LibTorch's default CPU allocator aligns, and
// carries its size in a header, so raw_allocate / raw_deallocate work. The
// cache holds what the process once had live at the same time, until
// ReleaseCachedBlocks (a Td3Agent's destructor calls it). Thread-safe.
#pragma once

#include <cstddef>

namespace uavrelay::rl::internal {

inline constexpr std::size_t kMinCachedBytes = std::size_t{1} << 20;

// Makes the caching allocator LibTorch's CPU allocator for the process
// (c10::SetCPUAllocator; tensors allocated before keep their deleters), once.
// Returns whether it is in use.
bool InstallCachingCpuAllocator();
// Whether it is LibTorch's CPU allocator now (c10::GetCPUAllocator()).
bool CachingCpuAllocatorInstalled();

// Gives the free blocks back (blocks in use stay).
void ReleaseCachedBlocks();

// Bytes of the freed blocks the cache holds now, and of all blocks it holds
// (free and in use).
std::size_t CachedFreeBytes();
std::size_t CachedTotalBytes();

}  // namespace uavrelay::rl::internal
