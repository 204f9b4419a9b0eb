// SumTree (replay/sum_tree.hpp): totals, maxima and the proportional Find
// against brute force over random operations, zero-priority leaves, prefix
// edge cases, and bad input.
#include "uavrelay/replay/sum_tree.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

namespace uavrelay {
namespace {

// Smallest i with p_i > 0 and cum(i) > prefix; the last positive leaf when
// prefix >= the total.
std::int64_t BruteFind(const std::vector<double>& p, double prefix) {
  double cum = 0.0;
  std::int64_t last = -1;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p[i] <= 0.0) continue;
    cum += p[i];
    last = static_cast<std::int64_t>(i);
    if (prefix < cum) return last;
  }
  return last;
}

// Dyadic priorities (multiples of 1/8, small) add exactly in any order, so
// the tree must agree with brute force exactly.
TEST(SumTreeTest, MatchesBruteForceOnRandomOperations) {
  std::mt19937_64 rng(7);
  for (std::int64_t capacity : {1, 2, 3, 5, 8, 13, 64, 100}) {
    SumTree tree(capacity);
    std::vector<double> p(capacity, 0.0);
    std::uniform_int_distribution<std::int64_t> index(0, capacity - 1);
    std::uniform_int_distribution<int> value(0, 40);
    for (int op = 0; op < 2000; ++op) {
      const std::int64_t i = index(rng);
      const double v = value(rng) < 12 ? 0.0 : value(rng) / 8.0;
      tree.Set(i, v);
      p[i] = v;
      double total = 0.0, max = 0.0;
      for (double x : p) {
        total += x;
        max = std::max(max, x);
      }
      ASSERT_EQ(tree.Total(), total);
      ASSERT_EQ(tree.Max(), max);
      ASSERT_EQ(tree.Get(i), v);
      if (total == 0.0) continue;
      // Random prefixes, every cumulative boundary, 0 and the total.
      std::vector<double> prefixes = {0.0, total};
      double cum = 0.0;
      for (double x : p) {
        cum += x;
        if (cum < total) prefixes.push_back(cum);
      }
      for (int k = 0; k < 5; ++k) {
        prefixes.push_back(std::uniform_real_distribution<double>(0, total)(rng));
      }
      for (double prefix : prefixes) {
        const std::int64_t got = tree.Find(prefix);
        ASSERT_EQ(got, BruteFind(p, prefix)) << "capacity " << capacity << " prefix " << prefix;
        ASSERT_GT(p[got], 0.0);
      }
    }
  }
}

// Arbitrary doubles: sums differ from left-to-right sums by rounding only;
// Find stays within the leaf's interval up to that rounding, never on 0.
TEST(SumTreeTest, RandomDoublesWithinRounding) {
  std::mt19937_64 rng(11);
  const std::int64_t capacity = 1000;
  SumTree tree(capacity);
  std::vector<double> p(capacity, 0.0);
  std::uniform_real_distribution<double> value(0.0, 3.0);
  for (std::int64_t i = 0; i < capacity; ++i) {
    p[i] = (i % 3 == 0) ? 0.0 : std::pow(value(rng), 4);
    tree.Set(i, p[i]);
  }
  double total = 0.0;
  for (double x : p) total += x;
  EXPECT_NEAR(tree.Total(), total, 1e-12 * total);
  std::vector<double> cum(capacity);
  double c = 0.0;
  for (std::int64_t i = 0; i < capacity; ++i) cum[i] = (c += p[i]);
  for (int k = 0; k < 20000; ++k) {
    const double prefix = std::uniform_real_distribution<double>(0, tree.Total())(rng);
    const std::int64_t i = tree.Find(prefix);
    ASSERT_GT(p[i], 0.0);
    const double lo = i == 0 ? 0.0 : cum[i - 1];
    ASSERT_GE(prefix, lo - 1e-9 * total);
    ASSERT_LE(prefix, cum[i] + 1e-9 * total);
  }
  EXPECT_GT(p[tree.Find(tree.Total())], 0.0);
}

TEST(SumTreeTest, ZeroLeavesAreNeverReturned) {
  SumTree tree(7);  // padded to 8 leaves
  const std::vector<double> p = {0.0, 1.5, 0.0, 0.0, 2.5, 0.0, 0.0};
  for (std::size_t i = 0; i < p.size(); ++i) tree.Set(i, p[i]);
  EXPECT_EQ(tree.Find(0.0), 1);
  EXPECT_EQ(tree.Find(1.4999), 1);
  EXPECT_EQ(tree.Find(1.5), 4);
  EXPECT_EQ(tree.Find(3.9), 4);
  EXPECT_EQ(tree.Find(4.0), 4);  // == Total(): the last positive leaf
  // Only a single positive leaf: every prefix finds it.
  SumTree one(5);
  one.Set(3, 1e-300);
  EXPECT_EQ(one.Find(0.0), 3);
  EXPECT_EQ(one.Find(one.Total()), 3);
}

TEST(SumTreeTest, PrefixAtTotalWithRoundingStaysOnPositiveLeaf) {
  // 0.1 + 0.2 rounds up to 0.30000000000000004; prefix - 0.1 then exceeds
  // the right leaf, and the right half of the root (leaf 2 + padding) is 0.
  SumTree tree(3);
  tree.Set(0, 0.1);
  tree.Set(1, 0.2);
  EXPECT_EQ(tree.Find(tree.Total()), 1);
  EXPECT_EQ(tree.Find(std::nextafter(tree.Total(), 0.0)), 1);
  // Many tiny leaves after a large one: the total absorbs them.
  SumTree absorb(4);
  absorb.Set(0, 1.0);
  absorb.Set(1, 1e-17);
  absorb.Set(2, 1e-17);
  EXPECT_EQ(absorb.Total(), 1.0);
  const std::int64_t i = absorb.Find(absorb.Total());
  EXPECT_GT(absorb.Get(i), 0.0);
  EXPECT_NE(i, 3);
}

TEST(SumTreeTest, SetReplacesAndClearResets) {
  SumTree tree(4);
  tree.Set(2, 5.0);
  tree.Set(2, 1.0);
  EXPECT_EQ(tree.Total(), 1.0);
  EXPECT_EQ(tree.Max(), 1.0);
  tree.Clear();
  EXPECT_EQ(tree.Total(), 0.0);
  EXPECT_EQ(tree.Max(), 0.0);
  EXPECT_EQ(tree.capacity(), 4);
}

TEST(SumTreeTest, BadInputThrows) {
  EXPECT_THROW(SumTree(0), std::invalid_argument);
  EXPECT_THROW(SumTree(-3), std::invalid_argument);
  SumTree tree(3);
  EXPECT_THROW(tree.Find(0.0), std::logic_error);  // all zero
  EXPECT_THROW(tree.Set(3, 1.0), std::out_of_range);
  EXPECT_THROW(tree.Set(-1, 1.0), std::out_of_range);
  EXPECT_THROW(tree.Get(3), std::out_of_range);
  EXPECT_THROW(tree.Set(0, -1.0), std::invalid_argument);
  EXPECT_THROW(tree.Set(0, std::nan("")), std::invalid_argument);
  EXPECT_THROW(tree.Set(0, std::numeric_limits<double>::infinity()), std::invalid_argument);
  tree.Set(0, 2.0);
  EXPECT_THROW(tree.Find(-0.5), std::invalid_argument);
  EXPECT_THROW(tree.Find(std::nan("")), std::invalid_argument);
  EXPECT_THROW(tree.Find(2.5), std::out_of_range);
  try {
    tree.Set(1, -2.0);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("priority of index 1"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("-2"), std::string::npos);
  }
}

}  // namespace
}  // namespace uavrelay
