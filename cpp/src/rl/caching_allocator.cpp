#include "rl/caching_allocator.hpp"

#include <c10/core/Allocator.h>
#include <c10/core/CPUAllocator.h>

#include <cstdlib>
#include <map>
#include <mutex>
#include <new>
#include <vector>

namespace uavrelay::rl::internal {
namespace {

constexpr std::size_t kAlignment = 64;  // LibTorch's CPU alignment
constexpr std::size_t kHeader = 64;     // the block's size, before the data
constexpr std::size_t kPage = 4096;

class CachingCpuAllocator final : public c10::Allocator {
 public:
  c10::DataPtr allocate(std::size_t n) const override {
    void* data = Allocate(n);
    return {data, data, &Free, c10::Device(c10::DeviceType::CPU)};
  }
  c10::DeleterFnPtr raw_deleter() const override { return &Free; }

  static CachingCpuAllocator& Get() {
    static CachingCpuAllocator* instance = new CachingCpuAllocator();  // never destroyed
    return *instance;
  }

  void ReleaseFree() {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& entry : free_) {
      for (void* data : entry.second) std::free(static_cast<char*>(data) - kHeader);
      total_bytes_ -= entry.first * entry.second.size();
    }
    free_.clear();
    free_bytes_ = 0;
  }

  std::size_t free_bytes() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return free_bytes_;
  }
  std::size_t total_bytes() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return total_bytes_;
  }

 private:
  static std::size_t& SizeOf(void* data) {
    return *reinterpret_cast<std::size_t*>(static_cast<char*>(data) - kHeader);
  }

  void* Allocate(std::size_t n) const {
    const std::size_t size = n < kMinCachedBytes ? n : (n + kPage - 1) / kPage * kPage;
    if (size >= kMinCachedBytes) {
      std::lock_guard<std::mutex> lock(mutex_);
      // The smallest free block that fits, if it is at most a quarter larger.
      auto it = free_.lower_bound(size);
      if (it != free_.end() && it->first <= size + size / 4) {
        void* data = it->second.back();
        it->second.pop_back();
        free_bytes_ -= it->first;
        if (it->second.empty()) free_.erase(it);
        return data;
      }
    }
    void* base = nullptr;
    if (posix_memalign(&base, kAlignment, kHeader + (size == 0 ? 1 : size)) != 0) {
      throw std::bad_alloc();
    }
    void* data = static_cast<char*>(base) + kHeader;
    SizeOf(data) = size;
    if (size >= kMinCachedBytes) {
      std::lock_guard<std::mutex> lock(mutex_);
      total_bytes_ += size;
    }
    return data;
  }

  static void Free(void* data) {
    if (data == nullptr) return;
    const std::size_t size = SizeOf(data);
    if (size < kMinCachedBytes) {
      std::free(static_cast<char*>(data) - kHeader);
      return;
    }
    CachingCpuAllocator& self = Get();
    std::lock_guard<std::mutex> lock(self.mutex_);
    self.free_[size].push_back(data);
    self.free_bytes_ += size;
  }

  mutable std::mutex mutex_;
  mutable std::map<std::size_t, std::vector<void*>> free_;  // by block size
  mutable std::size_t free_bytes_ = 0, total_bytes_ = 0;
};

}  // namespace

bool InstallCachingCpuAllocator() {
  static const bool installed = [] {
    // Above the default allocator's priority (0), so it stays in place.
    c10::SetCPUAllocator(&CachingCpuAllocator::Get(), /*priority=*/1);
    return true;
  }();
  return installed;
}

bool CachingCpuAllocatorInstalled() {
  return c10::GetCPUAllocator() == &CachingCpuAllocator::Get();
}

void ReleaseCachedBlocks() { CachingCpuAllocator::Get().ReleaseFree(); }

std::size_t CachedFreeBytes() { return CachingCpuAllocator::Get().free_bytes(); }
std::size_t CachedTotalBytes() { return CachingCpuAllocator::Get().total_bytes(); }

}  // namespace uavrelay::rl::internal
