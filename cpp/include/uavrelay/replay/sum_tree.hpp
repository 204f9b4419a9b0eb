// Sum tree over non-negative priorities, the index of proportional
// prioritized experience replay (Schaul et al. 2016, "Prioritized Experience
// Replay", appendix B.2.1).
//
// A complete binary tree over `capacity` leaves (padded to the next power of
// two; padding leaves hold 0) whose inner nodes hold the sum, and in a second
// array the maximum, of their children, in double precision. Set updates a
// leaf and recomputes its ancestors from their children (no running deltas),
// so the tree is a pure function of its leaves: no drift however many
// updates, and rebuilding from saved leaves reproduces it bit for bit.
//
// Find(prefix) is the proportional rule: for prefix = u * Total(), u uniform
// in [0, 1], leaf i is returned with probability p_i / Total(). It descends
// from the root going right when prefix >= the left sum and the right sum is
// positive, so it only ever enters subtrees of positive sum: a zero-priority
// leaf is never returned, and a prefix equal to Total() (or one that rounding
// pushes past a subtree's sum) yields the last positive leaf, never padding.
//
// Cost: Set O(log capacity), Find O(log capacity), Total/Max O(1); memory
// 32 bytes per leaf (sum and max arrays of 2 * leaves doubles).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace uavrelay {

class SumTree {
 public:
  // Memory per leaf (sum and max, each 2 doubles per leaf); leaves are the
  // capacity rounded up to a power of two.
  static constexpr std::size_t kBytesPerLeaf = 4 * sizeof(double);

  // capacity >= 1 (std::invalid_argument naming `capacity` otherwise); every
  // leaf starts at priority 0.
  explicit SumTree(std::int64_t capacity);

  std::int64_t capacity() const { return capacity_; }

  // priority: finite and >= 0 (std::invalid_argument naming the index and
  // value); index in [0, capacity) (std::out_of_range).
  void Set(std::int64_t index, double priority);
  double Get(std::int64_t index) const;

  // Sum and maximum of the leaf priorities (0 when all are 0).
  double Total() const { return sum_[1]; }
  double Max() const { return max_[1]; }

  // The leaf i with cum(i-1) <= prefix < cum(i) and p_i > 0, where cum(i) is
  // the sum of leaves 0..i; prefix == Total() gives the last positive leaf.
  // Throws std::logic_error when Total() is 0, std::invalid_argument for a
  // NaN or negative prefix, and std::out_of_range for prefix > Total().
  std::int64_t Find(double prefix) const;

  // Sets every leaf to 0.
  void Clear();

 private:
  std::int64_t capacity_;
  std::int64_t leaves_;      // power of two >= capacity_
  std::vector<double> sum_;  // heap order: root 1, children 2j and 2j + 1
  std::vector<double> max_;
};

}  // namespace uavrelay
