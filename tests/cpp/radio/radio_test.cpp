// Eqs. 1-2 over terrain (radio.hpp).
#include "uavrelay/radio/radio.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace uavrelay {
namespace {

Terrain FlatTerrain(int cells, double cell, float height = 0.0f,
                    std::vector<std::uint8_t> forest = {}) {
  return Terrain::FromArray(std::vector<float>(cells * cells, height), cells, cells, cell,
                            std::move(forest));
}

// A north-south ridge of the given height at column `col`.
Terrain RidgeTerrain(int cells, double cell, int col, float height) {
  std::vector<float> e(cells * cells, 0.0f);
  for (int i = 0; i < cells; ++i) e[i * cells + col] = height;
  return Terrain::FromArray(e, cells, cells, cell);
}

RadioModel Model(Diffraction m, double k = 4.0 / 3.0) {
  RadioModel r;
  r.diffraction = m;
  r.earth_k = k;
  return r;
}

TEST(RadioTest, FlatGroundLineOfSightIsPathLossOnly) {
  const Terrain t = FlatTerrain(100, 50.0, 120.0f);
  for (Diffraction m : {Diffraction::kSingle, Diffraction::kBullington, Diffraction::kDeygout}) {
    const ChannelGain g =
        ChannelGainDb(t, Model(m), {1000, 1000, 150}, {4000, 3000, 1.5}, Link::kUav);
    EXPECT_EQ(g.diffraction_db, 0.0) << DiffractionName(m);
    EXPECT_EQ(g.forest_db, 0.0);
    const double d = std::sqrt(3000.0 * 3000 + 2000.0 * 2000 + 148.5 * 148.5);
    EXPECT_NEAR(g.distance_m, d, 1e-6);
    EXPECT_NEAR(g.total_db(), PathLossDb(d, 2.0e9, Link::kUav), 1e-9);
  }
}

TEST(RadioTest, BlockingRidgeGivesLossGrowingWithHeight) {
  double previous = 0.0;
  for (float h : {30.0f, 60.0f, 120.0f, 240.0f}) {
    const Terrain t = RidgeTerrain(80, 50.0, 40, h);
    const PathProfile p =
        SampleProfile(t, Model(Diffraction::kSingle), {500, 2000, 20}, {3500, 2000, 1.5});
    // The ridge point has v > 0.
    double best_e = -1e9;
    for (std::size_t k = 0; k < p.heights_m.size(); ++k) {
      const double line =
          p.tx_height_m + (p.rx_height_m - p.tx_height_m) * p.distances_m[k] / p.distance_m;
      best_e = std::max(best_e, p.heights_m[k] - line);
    }
    EXPECT_GT(best_e, 0.0);
    const double loss = -ChannelGainDb(t, Model(Diffraction::kSingle), {500, 2000, 20},
                                       {3500, 2000, 1.5}, Link::kUav)
                             .diffraction_db;
    EXPECT_GT(loss, previous) << "ridge " << h;
    EXPECT_GT(loss, 6.0);
    previous = loss;
  }
}

TEST(RadioTest, DiffractionIsReciprocal) {
  std::vector<float> e(64 * 64);
  for (int i = 0; i < 64; ++i)
    for (int j = 0; j < 64; ++j)
      e[i * 64 + j] = static_cast<float>(80.0 * std::sin(i * 0.3) * std::cos(j * 0.2) + 80.0);
  const Terrain t = Terrain::FromArray(e, 64, 64, 40.0);
  const Point3 a{300, 200, 30}, b{2300, 2100, 30};
  for (Diffraction m : {Diffraction::kSingle, Diffraction::kBullington, Diffraction::kDeygout}) {
    const double ab = ChannelGainDb(t, Model(m), a, b, Link::kUav).diffraction_db;
    const double ba = ChannelGainDb(t, Model(m), b, a, Link::kUav).diffraction_db;
    EXPECT_NEAR(ab, ba, 1e-9) << DiffractionName(m);
  }
}

TEST(RadioTest, ForestAddsExactlyItsLoss) {
  const int n = 40;
  std::vector<std::uint8_t> forest(n * n, 0);
  forest[20 * n + 30] = 1;  // cell (row 20, col 30)
  const Terrain open = FlatTerrain(n, 25.0);
  const Terrain wooded = FlatTerrain(n, 25.0, 0.0f, forest);
  RadioModel r = Model(Diffraction::kBullington);
  r.forest_loss_db = 5.0;
  const Point3 uav{100, 100, 120}, user{30.5 * 25, 20.5 * 25, 1.5};
  const ChannelGain g0 = ChannelGainDb(open, r, uav, user, Link::kUav);
  const ChannelGain g1 = ChannelGainDb(wooded, r, uav, user, Link::kUav);
  EXPECT_DOUBLE_EQ(g1.total_db(), g0.total_db() - 5.0);
  EXPECT_DOUBLE_EQ(g1.forest_db, -5.0);
  // A receiver above the canopy (the UAV) sees no forest loss.
  const ChannelGain up = ChannelGainDb(wooded, r, user, {30.5 * 25, 20.5 * 25, 100.0}, Link::kBs);
  EXPECT_EQ(up.forest_db, 0.0);
}

TEST(RadioTest, EarthBulgeBlocksLongLowFlatPath) {
  // 40 km of flat ground; midpoint bulge with k = 4/3 is about 23.5 m.
  const Terrain t = FlatTerrain(400, 100.0);
  const Point3 bs{50, 20000, 10}, user{39950, 20000, 1.5};
  const double curved =
      ChannelGainDb(t, Model(Diffraction::kSingle), bs, user, Link::kBs).diffraction_db;
  const double flat =
      ChannelGainDb(t, Model(Diffraction::kSingle, 1e9), bs, user, Link::kBs).diffraction_db;
  // Flat Earth: only the Fresnel-zone clearance of low antennas (a few dB);
  // the bulge turns the path into a clear obstruction (v > 0, J > 6 dB).
  EXPECT_LT(curved, -6.0);
  EXPECT_GT(flat, -6.0);
  EXPECT_LT(curved, flat - 5.0);
  const PathProfile p = SampleProfile(t, Model(Diffraction::kSingle), bs, user);
  const std::size_t mid = p.heights_m.size() / 2;
  const double d1 = p.distances_m[mid], d2 = p.distance_m - d1;
  EXPECT_NEAR(p.heights_m[mid], d1 * d2 / (2 * 4.0 / 3.0 * kEarthRadiusM), 1e-6);
}

TEST(RadioTest, ProfileSamplesAboutOneCellApart) {
  const Terrain t = FlatTerrain(50, 20.0);
  const PathProfile p = SampleProfile(t, RadioModel{}, {10, 10, 50}, {990, 10, 1.5});
  EXPECT_EQ(p.distances_m.size(), 48u);  // ceil(980 / 20) = 49 segments
  for (std::size_t k = 1; k < p.distances_m.size(); ++k) {
    EXPECT_NEAR(p.distances_m[k] - p.distances_m[k - 1], 980.0 / 49, 1e-9);
  }
}

TEST(RadioTest, RejectsBadInputNamingTheArgument) {
  const Terrain t = FlatTerrain(20, 10.0);
  const RadioModel r;
  auto message = [&](Point3 tx, Point3 rx) {
    try {
      ChannelGainDb(t, r, tx, rx, Link::kUav);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  EXPECT_NE(message({std::nan(""), 5, 5}, {5, 5, 1}).find("tx_xyz.x"), std::string::npos);
  EXPECT_NE(message({5, 5, 5}, {500, 5, 1}).find("rx_xyz"), std::string::npos);
  EXPECT_NE(message({5, 5, -2}, {5, 5, 1}).find("below ground"), std::string::npos);
  EXPECT_NE(message({5, 5, std::numeric_limits<double>::infinity()}, {5, 5, 1}).find("inf"),
            std::string::npos);
  RadioModel bad;
  bad.carrier_hz = -1;
  EXPECT_THROW(ChannelGainDb(t, bad, {5, 5, 5}, {9, 9, 1}, Link::kUav), std::invalid_argument);
  bad = RadioModel{};
  bad.earth_k = 0;
  EXPECT_THROW(bad.Validate(), std::invalid_argument);
}

TEST(RadioTest, FusedPathEqualsStoredProfile) {
  // The single-pass loop of ChannelGainDb against SampleProfile +
  // DiffractionLossDb, including endpoints on the area's border.
  const Terrain t = Terrain::Synthetic(9000.0, 48, 11, 400.0, 0.3);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> pos(0.0, 9000.0), height(0.0, 150.0);
  for (Diffraction m : {Diffraction::kSingle, Diffraction::kBullington}) {
    const RadioModel r = Model(m);
    for (int trial = 0; trial < 400; ++trial) {
      Point3 a{pos(rng), pos(rng), height(rng)}, b{pos(rng), pos(rng), 1.5};
      if (trial % 10 == 0) a.x = 0.0;
      if (trial % 10 == 1) b.y = 9000.0;
      const double fused = -ChannelGainDb(t, r, a, b, Link::kUav).diffraction_db;
      const double stored = DiffractionLossDb(m, SampleProfile(t, r, a, b), r.wavelength_m());
      ASSERT_NEAR(fused, stored, 1e-9) << DiffractionName(m) << " trial " << trial;
    }
  }
}

TEST(RadioTest, CoincidentTerminalsUseMinimumDistance) {
  const Terrain t = FlatTerrain(20, 10.0);
  const ChannelGain g = ChannelGainDb(t, RadioModel{}, {55, 55, 1.5}, {55, 55, 1.5}, Link::kUav);
  EXPECT_EQ(g.distance_m, kMinLinkDistanceM);
  EXPECT_TRUE(std::isfinite(g.total_db()));
}

}  // namespace
}  // namespace uavrelay
