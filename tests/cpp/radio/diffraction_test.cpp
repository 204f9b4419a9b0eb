// Diffraction methods over hand-built profiles (diffraction.hpp).
#include "uavrelay/radio/diffraction.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "uavrelay/radio/knife_edge.hpp"

namespace uavrelay {
namespace {

constexpr double kLambda = 0.15;  // 2 GHz

// A flat profile of n intermediate points with an optional ridge at index r.
PathProfile Flat(double d, int n, double tx, double rx, int r = -1, double ridge = 0.0) {
  PathProfile p;
  p.distance_m = d;
  p.tx_height_m = tx;
  p.rx_height_m = rx;
  for (int k = 1; k <= n; ++k) {
    p.distances_m.push_back(d * k / (n + 1));
    p.heights_m.push_back(k - 1 == r ? ridge : 0.0);
  }
  return p;
}

PathProfile Reversed(const PathProfile& p) {
  PathProfile q;
  q.distance_m = p.distance_m;
  q.tx_height_m = p.rx_height_m;
  q.rx_height_m = p.tx_height_m;
  for (int k = static_cast<int>(p.distances_m.size()) - 1; k >= 0; --k) {
    q.distances_m.push_back(p.distance_m - p.distances_m[k]);
    q.heights_m.push_back(p.heights_m[k]);
  }
  return q;
}

const Diffraction kAll[] = {Diffraction::kSingle, Diffraction::kBullington, Diffraction::kDeygout};

TEST(DiffractionTest, NamesRoundTrip) {
  for (Diffraction m : {Diffraction::kNone, Diffraction::kSingle, Diffraction::kBullington,
                        Diffraction::kDeygout}) {
    EXPECT_EQ(ParseDiffraction(DiffractionName(m)), m);
  }
  EXPECT_THROW(ParseDiffraction("egli"), std::invalid_argument);
}

TEST(DiffractionTest, FlatLineOfSightHasNoLoss) {
  const PathProfile p = Flat(5000.0, 49, 100.0, 1.5);
  for (Diffraction m : kAll) {
    EXPECT_EQ(DiffractionLossDb(m, p, kLambda), 0.0) << DiffractionName(m);
  }
  EXPECT_EQ(DiffractionLossDb(Diffraction::kNone, p, kLambda), 0.0);
}

TEST(DiffractionTest, SingleIsJOfTheLargestV) {
  PathProfile p = Flat(6000.0, 59, 50.0, 1.5, 20, 80.0);
  p.heights_m[40] = 30.0;  // a second, weaker edge
  double best_v = -1e9;
  for (std::size_t k = 0; k < p.distances_m.size(); ++k) {
    const double d1 = p.distances_m[k], d2 = p.distance_m - d1;
    const double line = p.tx_height_m + (p.rx_height_m - p.tx_height_m) * d1 / p.distance_m;
    best_v = std::max(best_v, FresnelParameter(p.heights_m[k] - line, d1, d2, kLambda));
  }
  EXPECT_GT(best_v, 0.0);
  EXPECT_NEAR(DiffractionLossDb(Diffraction::kSingle, p, kLambda), KnifeEdgeLossDb(best_v), 1e-9);
}

TEST(DiffractionTest, BlockingRidgeLossGrowsWithHeight) {
  for (Diffraction m : kAll) {
    double previous = -1.0;
    for (double ridge : {40.0, 60.0, 90.0, 140.0}) {
      const double loss = DiffractionLossDb(m, Flat(4000.0, 39, 30.0, 1.5, 19, ridge), kLambda);
      EXPECT_GT(loss, previous) << DiffractionName(m) << " ridge " << ridge;
      EXPECT_GT(loss, 6.0) << DiffractionName(m);
      previous = loss;
    }
  }
}

TEST(DiffractionTest, LossIsReciprocal) {
  PathProfile p = Flat(8000.0, 79, 120.0, 1.5, 30, 150.0);
  p.heights_m[60] = 90.0;
  p.heights_m[10] = 60.0;
  for (Diffraction m : kAll) {
    EXPECT_NEAR(DiffractionLossDb(m, p, kLambda), DiffractionLossDb(m, Reversed(p), kLambda), 1e-9)
        << DiffractionName(m);
  }
}

TEST(DiffractionTest, DeygoutAddsSecondaryEdges) {
  const PathProfile one = Flat(8000.0, 79, 20.0, 1.5, 40, 120.0);
  PathProfile three = one;
  three.heights_m[15] = 70.0;
  three.heights_m[65] = 70.0;
  EXPECT_GT(DiffractionLossDb(Diffraction::kDeygout, three, kLambda),
            DiffractionLossDb(Diffraction::kDeygout, one, kLambda) + 1.0);
  EXPECT_NEAR(DiffractionLossDb(Diffraction::kSingle, three, kLambda),
              DiffractionLossDb(Diffraction::kSingle, one, kLambda), 1e-9);
}

TEST(DiffractionTest, BullingtonEqualsSingleForOneEdgePlusCorrection) {
  // With a single obstructing edge the Bullington point is that edge.
  const PathProfile p = Flat(4000.0, 39, 30.0, 1.5, 19, 100.0);
  const double luc = DiffractionLossDb(Diffraction::kSingle, p, kLambda);
  const double expected = luc + (1.0 - std::exp(-luc / 6.0)) * (10.0 + 0.02 * 4.0);
  EXPECT_NEAR(DiffractionLossDb(Diffraction::kBullington, p, kLambda), expected, 1e-6);
}

TEST(DiffractionTest, EmptyProfileHasNoLoss) {
  PathProfile p;
  p.distance_m = 50.0;
  for (Diffraction m : kAll) EXPECT_EQ(DiffractionLossDb(m, p, kLambda), 0.0);
}

}  // namespace
}  // namespace uavrelay
