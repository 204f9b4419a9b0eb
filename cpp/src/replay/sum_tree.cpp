#include "uavrelay/replay/sum_tree.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "uavrelay/error.hpp"

namespace uavrelay {
namespace {

// Beyond this a tree would need more than 2^40 bytes.
constexpr std::int64_t kMaxCapacity = std::int64_t{1} << 34;

}  // namespace

SumTree::SumTree(std::int64_t capacity) : capacity_(capacity) {
  if (capacity < 1 || capacity > kMaxCapacity) {
    throw std::invalid_argument("capacity: must be in [1, " + std::to_string(kMaxCapacity) +
                                "], got " + std::to_string(capacity));
  }
  leaves_ = 1;
  while (leaves_ < capacity) leaves_ *= 2;
  sum_.assign(2 * leaves_, 0.0);
  max_.assign(2 * leaves_, 0.0);
}

void SumTree::Set(std::int64_t index, double priority) {
  if (index < 0 || index >= capacity_) {
    throw std::out_of_range("index: must be in [0, " + std::to_string(capacity_) + "), got " +
                            std::to_string(index));
  }
  if (!std::isfinite(priority) || priority < 0.0) {
    throw std::invalid_argument("priority of index " + std::to_string(index) +
                                ": must be finite and >= 0, got " + FormatValue(priority));
  }
  std::int64_t j = leaves_ + index;
  sum_[j] = priority;
  max_[j] = priority;
  for (j /= 2; j >= 1; j /= 2) {
    sum_[j] = sum_[2 * j] + sum_[2 * j + 1];
    max_[j] = std::max(max_[2 * j], max_[2 * j + 1]);
  }
}

double SumTree::Get(std::int64_t index) const {
  if (index < 0 || index >= capacity_) {
    throw std::out_of_range("index: must be in [0, " + std::to_string(capacity_) + "), got " +
                            std::to_string(index));
  }
  return sum_[leaves_ + index];
}

std::int64_t SumTree::Find(double prefix) const {
  const double total = sum_[1];
  if (!(total > 0.0)) {
    throw std::logic_error("SumTree::Find: every priority is 0");
  }
  if (std::isnan(prefix) || prefix < 0.0) {
    throw std::invalid_argument("prefix: must be >= 0, got " + FormatValue(prefix));
  }
  if (prefix > total) {
    throw std::out_of_range("prefix: must be <= Total() = " + FormatValue(total) + ", got " +
                            FormatValue(prefix));
  }
  // Invariant: sum_[j] > 0. Going left requires prefix < sum_[2j] (hence a
  // positive left sum); otherwise the right child has the rest of a
  // positive sum unless rounding made it 0, in which case the left holds it.
  std::int64_t j = 1;
  while (j < leaves_) {
    const double left = sum_[2 * j];
    if (prefix < left || !(sum_[2 * j + 1] > 0.0)) {
      j = 2 * j;
    } else {
      prefix -= left;
      j = 2 * j + 1;
    }
  }
  return j - leaves_;
}

void SumTree::Clear() {
  std::fill(sum_.begin(), sum_.end(), 0.0);
  std::fill(max_.begin(), max_.end(), 0.0);
}

}  // namespace uavrelay
