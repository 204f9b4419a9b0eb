// J(v) of ITU-R P.526 eq. 31 (knife_edge.hpp).
#include "uavrelay/radio/knife_edge.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace uavrelay {
namespace {

TEST(KnifeEdgeTest, ReferenceValues) {
  EXPECT_NEAR(KnifeEdgeLossDb(0.0), 6.0329, 1e-4);
  EXPECT_NEAR(KnifeEdgeLossDb(1.0), 13.9257, 1e-4);
}

TEST(KnifeEdgeTest, ZeroAtAndBelowThreshold) {
  EXPECT_EQ(KnifeEdgeLossDb(-0.78), 0.0);
  EXPECT_EQ(KnifeEdgeLossDb(-0.79), 0.0);
  EXPECT_EQ(KnifeEdgeLossDb(-50.0), 0.0);
  EXPECT_GT(KnifeEdgeLossDb(-0.77), 0.0);
}

TEST(KnifeEdgeTest, IncreasesWithV) {
  double previous = KnifeEdgeLossDb(-0.77);
  for (double v = -0.7; v < 10.0; v += 0.1) {
    const double j = KnifeEdgeLossDb(v);
    EXPECT_GT(j, previous) << "v = " << v;
    previous = j;
  }
}

TEST(KnifeEdgeTest, NanPropagates) { EXPECT_TRUE(std::isnan(KnifeEdgeLossDb(std::nan("")))); }

TEST(KnifeEdgeTest, FresnelParameterMatchesDefinition) {
  const double lambda = 0.15, h = 10.0, d1 = 1000.0, d2 = 3000.0;
  EXPECT_NEAR(FresnelParameter(h, d1, d2, lambda),
              h * std::sqrt(2.0 / lambda * (1.0 / d1 + 1.0 / d2)), 1e-12);
  EXPECT_LT(FresnelParameter(-h, d1, d2, lambda), 0.0);
}

}  // namespace
}  // namespace uavrelay
