// Environment (env.hpp): the scenario distribution (user count and spread
// ranges, clustered layout, BS on the edge band), the synthetic terrain
// pool and the train / held-out splits, on 16 x 16 grids; and that settings
// equal to the defaults' leave every trajectory unchanged.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "env/env_test_config.hpp"
#include "uavrelay/env/env.hpp"

namespace uavrelay {
namespace {

using testing_env::Actions;
using testing_env::MessageOf;
using testing_env::SameObservation;
using testing_env::SmallConfig;

Config PerEpisode() {
  Config c = SmallConfig("raw");
  c.env.scenario.redraw = "per_episode";
  return c;
}

// The largest distance between two users of the scenario.
double Diameter(const std::vector<Point3>& users) {
  double d = 0.0;
  for (const Point3& a : users) {
    for (const Point3& b : users) d = std::max(d, std::hypot(a.x - b.x, a.y - b.y));
  }
  return d;
}

TEST(ScenarioDistribution, UserCountIsUniformOverItsRange) {
  Config c = PerEpisode();
  c.env.users.count = 6;
  c.env.users.min_count = 2;
  Environment env(c);
  std::vector<int> seen(7, 0);
  for (int e = 0; e < 500; ++e) {
    env.Reset();
    const int n = static_cast<int>(env.scenario().users.size());
    ASSERT_GE(n, 2);
    ASSERT_LE(n, 6);
    ++seen[n];
    // Reward, info and the oracle see the drawn users only.
    ASSERT_EQ(env.info().power.user_power_dbm.size(), static_cast<std::size_t>(n));
    // The vector keeps 6 slots, user slot i holding drawn user i mod n.
    const std::vector<float>& v = env.observation().vector;
    ASSERT_EQ(v.size(), static_cast<std::size_t>(env.vector_size()));
    const int first = 3 * (1 + env.num_uavs());
    for (int i = 0; i < 6; ++i) {
      const Point3& u = env.scenario().users[i % n];
      ASSERT_FLOAT_EQ(v[first + 3 * i], static_cast<float>(u.x / c.env.area_m)) << i;
      ASSERT_FLOAT_EQ(v[first + 3 * i + 1], static_cast<float>(u.y / c.env.area_m)) << i;
    }
  }
  for (int n = 2; n <= 6; ++n) {
    EXPECT_GT(seen[n], 500 / 5 - 40) << n;  // 100 expected, sd about 9
    EXPECT_LT(seen[n], 500 / 5 + 40) << n;
  }
}

TEST(ScenarioDistribution, SpreadIsDrawnInItsRange) {
  Config c = PerEpisode();
  c.env.area_m = 400000.0;  // clipping at the edges is rare
  c.env.users.count = 30;
  c.env.users.min_spread_m = 1000.0;
  c.env.users.max_spread_m = 8000.0;
  Environment env(c);
  double smallest = 1e9, largest = 0.0;
  for (int e = 0; e < 200; ++e) {
    env.Reset();
    const double d = Diameter(env.scenario().users);
    ASSERT_LE(d, 8000.0 + 1e-6);
    smallest = std::min(smallest, d);
    largest = std::max(largest, d);
  }
  // With 30 users in the disc the diameter is close to the spread drawn.
  EXPECT_LT(smallest, 1500.0);
  EXPECT_GT(largest, 7000.0);
  // Unset, the spread is the fixed maximum: every diameter near it.
  c.env.users.min_spread_m.reset();
  Environment fixed(c);
  for (int e = 0; e < 50; ++e) {
    fixed.Reset();
    EXPECT_GT(Diameter(fixed.scenario().users), 6000.0);
  }
}

TEST(ScenarioDistribution, ClusteredUsersGatherAroundFewCentres) {
  Config c = PerEpisode();
  c.env.area_m = 40000.0;
  c.env.cells = 8;
  c.env.users.count = 60;
  c.env.users.max_spread_m = 20000.0;
  c.env.users.layout = "clustered";
  c.env.users.clusters = 2;
  c.env.users.cluster_radius_m = 100.0;
  Environment env(c);
  int separated = 0;
  for (int e = 0; e < 40; ++e) {
    env.Reset();
    // Every user lies within 5 sigma of one of at most 2 points: greedy
    // grouping by 500 m finds at most 2 groups.
    std::vector<Point3> groups;
    for (const Point3& u : env.scenario().users) {
      const bool near = std::any_of(groups.begin(), groups.end(), [&](const Point3& g) {
        return std::hypot(u.x - g.x, u.y - g.y) < 1000.0;
      });
      if (!near) groups.push_back(u);
    }
    EXPECT_LE(groups.size(), 2u);
    separated += groups.size() == 2;
  }
  EXPECT_GT(separated, 20);  // two centres uniform in a 20 km disc are rarely within 1 km
  // Uniform layout: the same users spread over the whole disc.
  c.env.users.layout = "uniform";
  Environment uniform(c);
  uniform.Reset();
  EXPECT_GT(Diameter(uniform.scenario().users), 10000.0);
}

TEST(ScenarioDistribution, EdgePlacementDrawsTheBorderBandUniformly) {
  Config c = PerEpisode();
  c.env.area_m = 10000.0;
  c.env.bs.placement = "edge";
  c.env.bs.edge_margin_m = 1000.0;
  Environment env(c);
  int sides[4] = {0, 0, 0, 0};  // west, east, north (y < m), south
  const int n = 2000;
  for (int e = 0; e < n; ++e) {
    env.Reset();
    const Point3& bs = env.scenario().bs;
    const double border = std::min({bs.x, bs.y, 10000.0 - bs.x, 10000.0 - bs.y});
    ASSERT_GE(border, 0.0);
    ASSERT_LE(border, 1000.0);
    sides[0] += bs.x < 1000.0;
    sides[1] += bs.x > 9000.0;
    sides[2] += bs.y < 1000.0;
    sides[3] += bs.y > 9000.0;
  }
  // Each side's strip (corners included) is 10 km x 1 km of the 36 km2 band:
  // a share of 10 / 36.
  for (int s = 0; s < 4; ++s) EXPECT_NEAR(sides[s] / static_cast<double>(n), 10.0 / 36.0, 0.04);
  // "anywhere": the BS falls in the band about 36% of the time.
  c.env.bs.placement = "anywhere";
  Environment anywhere(c);
  int in_band = 0;
  for (int e = 0; e < n; ++e) {
    anywhere.Reset();
    const Point3& bs = anywhere.scenario().bs;
    in_band += std::min({bs.x, bs.y, 10000.0 - bs.x, 10000.0 - bs.y}) <= 1000.0;
  }
  EXPECT_NEAR(in_band / static_cast<double>(n), 0.36, 0.04);
}

// Settings equal to the defaults' behaviour keep every number: min_count =
// count, min_spread_m = max_spread_m, one pool member, the coverage channel.
TEST(ScenarioDistribution, DefaultEquivalentSettingsChangeNothing) {
  for (const std::string redraw : {"per_run", "per_episode"}) {
    Config base = SmallConfig("raw");
    base.env.scenario.redraw = redraw;
    Config same = base;
    same.env.users.min_count = base.env.users.count;
    same.env.users.min_spread_m = base.env.users.max_spread_m;
    same.env.terrain.pool_size = 1;
    Environment a(base), b(same);
    for (int e = 0; e < 3; ++e) {
      ASSERT_TRUE(SameObservation(a.Reset(), b.Reset())) << redraw;
      for (int t = 0; t < 5; ++t) {
        const std::vector<float> act = Actions(a.action_size(), t);
        const auto ra = a.Step(act.data(), a.action_size());
        const auto rb = b.Step(act.data(), b.action_size());
        ASSERT_EQ(ra.reward, rb.reward);
        ASSERT_TRUE(SameObservation(ra.observation, rb.observation));
      }
    }
    EXPECT_EQ(a.terrain().elevation(), b.terrain().elevation());
  }
}

// ---- terrain pools ----------------------------------------------------------

TEST(TerrainPool, MembersDifferAndAreReusedPerEpisode) {
  Config c = PerEpisode();
  c.env.terrain.pool_size = 3;
  Environment env(c);
  ASSERT_EQ(env.terrain_pool_size(), 3);
  std::vector<std::vector<float>> members(3);
  std::set<int> seen;
  for (int e = 0; e < 40; ++e) {
    env.Reset();
    const int k = env.terrain_index();
    ASSERT_GE(k, 0);
    ASSERT_LT(k, 3);
    seen.insert(k);
    if (members[k].empty()) members[k] = env.terrain().elevation();
    EXPECT_EQ(env.terrain().elevation(), members[k]);  // the same member, reused
  }
  EXPECT_EQ(seen.size(), 3u);
  EXPECT_NE(members[0], members[1]);
  EXPECT_NE(members[1], members[2]);
  // Member k is the synthetic terrain of seed base + k (base: the run seed).
  const Terrain t1 = Terrain::Synthetic(c.env.area_m, c.env.cells, c.seed + 1,
                                        c.env.terrain.relief_m, c.env.terrain.forest_fraction);
  EXPECT_EQ(members[1], t1.elevation());
}

TEST(TerrainPool, PerRunKeepsOneMemberForTheWholeRun) {
  Config c = SmallConfig("raw");
  c.env.terrain.pool_size = 4;
  std::set<int> chosen;
  for (std::int64_t seed = 0; seed < 12; ++seed) {
    c.seed = seed;
    Environment env(c);
    const int k = env.terrain_index();
    chosen.insert(k);
    for (int e = 0; e < 4; ++e) {
      env.Reset(static_cast<std::uint64_t>(e));
      ASSERT_EQ(env.terrain_index(), k);
    }
  }
  EXPECT_GT(chosen.size(), 1u);  // the run seed chooses the member
}

TEST(TerrainPool, PcaWarmUpSpreadsOverTheMembers) {
  Config pooled = SmallConfig("pca_stack");
  pooled.env.terrain.pool_size = 3;
  Environment three(pooled);
  // One terrain: the member the pooled run uses, with the same warm-up seed.
  Config single = SmallConfig("pca_stack");
  single.env.terrain.seed = pooled.seed + three.terrain_index();
  Environment one(single);
  ASSERT_EQ(one.terrain().elevation(), three.terrain().elevation());
  const Eigen::VectorXd& a = one.compressor()->pca().mean();
  const Eigen::VectorXd& b = three.compressor()->pca().mean();
  ASSERT_EQ(a.size(), b.size());
  EXPECT_GT((a - b).cwiseAbs().maxCoeff(), 1e-3);  // maps over other members entered the fit
}

// ---- splits -----------------------------------------------------------------

TEST(Splits, SyntheticSeedsOfTrainAndHeldoutAreDisjoint) {
  Config train = SmallConfig("raw");
  train.env.terrain.split = "train";
  train.env.terrain.pool_size = 3;
  Config heldout = train;
  heldout.env.terrain.split = "heldout";
  Environment a(train), b(heldout);
  for (int k = 0; k < 3; ++k) {
    const Terrain t =
        Terrain::Synthetic(16 * 500.0, 16, static_cast<std::uint64_t>(k),
                           train.env.terrain.relief_m, train.env.terrain.forest_fraction);
    const Terrain h =
        Terrain::Synthetic(16 * 500.0, 16, static_cast<std::uint64_t>(kHeldoutTerrainSeedBase + k),
                           train.env.terrain.relief_m, train.env.terrain.forest_fraction);
    EXPECT_NE(t.elevation(), h.elevation());
  }
  // Member k of train is seed k, of heldout seed 1,000,000 + k, whatever
  // the run's seed.
  train.seed = 99;
  Environment c(train);
  EXPECT_EQ(c.terrain().elevation(),
            Terrain::Synthetic(train.env.area_m, 16, static_cast<std::uint64_t>(c.terrain_index()),
                               train.env.terrain.relief_m, train.env.terrain.forest_fraction)
                .elevation());
  EXPECT_EQ(b.terrain().elevation(),
            Terrain::Synthetic(heldout.env.area_m, 16,
                               static_cast<std::uint64_t>(kHeldoutTerrainSeedBase) +
                                   static_cast<std::uint64_t>(b.terrain_index()),
                               heldout.env.terrain.relief_m, heldout.env.terrain.forest_fraction)
                .elevation());
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] {
              Config bad = train;
              bad.env.terrain.seed = 3;
              bad.Validate();
            }),
            "env.terrain.seed: must be null with env.terrain.split 'train' (the split fixes the "
            "synthetic seeds), got 3");
}

TEST(Splits, HeldoutLayoutsDifferFromTrainForTheSameSeeds) {
  for (const std::string redraw : {"per_run", "per_episode"}) {
    Config none = SmallConfig("raw");
    none.env.scenario.redraw = redraw;
    Config train = none, heldout = none;
    train.env.scenario.split = "train";
    heldout.env.scenario.split = "heldout";
    std::set<double> train_bs;
    for (std::uint64_t seed = 0; seed < 30; ++seed) {
      Config t = train, h = heldout, n = none;
      t.seed = h.seed = n.seed = static_cast<std::int64_t>(seed);
      Environment et(t), eh(h), en(n);
      et.Reset(seed);
      eh.Reset(seed);
      en.Reset(seed);
      EXPECT_NE(et.scenario().bs.x, eh.scenario().bs.x) << redraw << " " << seed;
      EXPECT_NE(et.scenario().bs.x, en.scenario().bs.x) << redraw << " " << seed;
      EXPECT_NE(et.scenario().users[0].x, eh.scenario().users[0].x);
      train_bs.insert(et.scenario().bs.x);
      // The same split and seed give the same layout.
      Environment again(t);
      again.Reset(seed);
      EXPECT_EQ(again.scenario().bs.x, et.scenario().bs.x);
    }
    EXPECT_EQ(train_bs.size(), 30u);
  }
}

TEST(Splits, LayoutStreamSurvivesSaveAndLoad) {
  Config c = SmallConfig("raw");
  c.env.scenario.redraw = "per_episode";
  c.env.scenario.split = "train";
  Environment a(c);
  a.Reset(5);
  for (int t = 0; t < c.env.episode.steps; ++t) {
    const std::vector<float> act = Actions(a.action_size(), t);
    a.Step(act.data(), a.action_size());
  }
  const std::string state = a.SaveState();
  Environment b(c);
  b.LoadState(state, "test");
  a.Reset();
  b.Reset();
  EXPECT_EQ(a.scenario().bs.x, b.scenario().bs.x);
  EXPECT_EQ(a.scenario().users[1].y, b.scenario().users[1].y);
}

TEST(Splits, RequireTrainableRejectsHeldout) {
  Config c;
  RequireTrainable(c);
  c.env.scenario.split = "train";
  c.env.terrain.split = "train";
  RequireTrainable(c);
  c.env.scenario.split = "heldout";
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] { RequireTrainable(c); }),
            "env.scenario.split: heldout cannot be trained on");
  c.env.scenario.split = "train";
  c.env.terrain.split = "heldout";
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] { RequireTrainable(c); }),
            "env.terrain.split: heldout cannot be trained on");
}

}  // namespace
}  // namespace uavrelay
