// Environment (env.hpp): determinism and seeds, per-run and per-episode
// scenarios, truncation and the reset contract, bad actions, observation
// shapes and ranges in every mode, user mobility and several UAVs; on
// 16 x 16 grids. Bounds and rewards: env_reward_test.cpp.
#include "uavrelay/env/env.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "env/env_test_config.hpp"
#include "uavrelay/coverage/coverage.hpp"
#include "uavrelay/error.hpp"
#include "uavrelay/radio/radio.hpp"

namespace uavrelay {
namespace {

using testing_env::Actions;
using testing_env::Distance2d;
using testing_env::MessageOf;
using testing_env::SameObservation;
using testing_env::SamePoint;
using testing_env::SamePoints;
using testing_env::SmallConfig;
using testing_env::StepWith;

// ---- seeds and determinism --------------------------------------------------

TEST(EnvironmentSeeds, DeriveSeedIsStableAndSeparatesStreams) {
  EXPECT_EQ(DeriveSeed(0, 1), DeriveSeed(0, 1));
  EXPECT_NE(DeriveSeed(0, 1), DeriveSeed(0, 2));
  EXPECT_NE(DeriveSeed(0, 1), DeriveSeed(1, 1));
  EXPECT_NE(DeriveSeed(1, 0), DeriveSeed(0, 1));
  // Pinned: changing the mix changes every recorded trajectory.
  EXPECT_EQ(DeriveSeed(0, 0), 0xA706DD2F4D197E6Full);
}

TEST(EnvironmentSeeds, SameSeedSameTrajectory) {
  for (const std::string mode : {"raw", "pca_stack"}) {
    Config c = SmallConfig(mode);
    c.env.users.mobility = "random_walk";
    c.env.users.speed_m_per_step = 40.0;
    c.env.uavs.start = "random";
    Environment a(c), b(c);
    EXPECT_TRUE(SameObservation(a.Reset(), b.Reset()));
    for (int t = 0; t < 12; ++t) {
      const std::vector<float> act = Actions(a.action_size(), t);
      const auto ra = a.Step(act.data(), a.action_size());
      const auto rb = b.Step(act.data(), b.action_size());
      ASSERT_EQ(ra.reward, rb.reward) << mode << " step " << t;
      ASSERT_EQ(ra.truncated, rb.truncated);
      ASSERT_TRUE(SameObservation(ra.observation, rb.observation));
      ASSERT_EQ(a.coverage_map(), b.coverage_map());
      if (ra.truncated) {
        a.Reset();
        b.Reset();
      }
    }
  }
}

TEST(EnvironmentSeeds, DifferentSeedsDiffer) {
  Environment a(SmallConfig("raw", 1)), b(SmallConfig("raw", 2));
  a.Reset();
  b.Reset();
  EXPECT_FALSE(SamePoint(a.scenario().bs, b.scenario().bs));
  EXPECT_FALSE(SamePoints(a.scenario().users, b.scenario().users));
  EXPECT_NE(a.coverage_map(), b.coverage_map());
  EXPECT_NE(a.terrain().elevation(), b.terrain().elevation());
}

TEST(EnvironmentSeeds, ResetSeedRestartsTheEpisodeStream) {
  Config c = SmallConfig();
  c.env.uavs.start = "random";
  c.env.scenario.redraw = "per_episode";
  Environment a(c), b(c);
  // A fresh environment's streams are those of Reset(config.seed).
  a.Reset();
  b.Reset(static_cast<std::uint64_t>(c.seed));
  EXPECT_TRUE(SamePoints(a.scenario().uavs, b.scenario().uavs));
  EXPECT_TRUE(SamePoints(a.scenario().users, b.scenario().users));
  a.Reset(99);
  const Scenario first = a.scenario();
  a.Reset();  // continues the stream
  EXPECT_FALSE(SamePoints(first.users, a.scenario().users));
  a.Reset(99);
  EXPECT_TRUE(SamePoints(first.users, a.scenario().users));
  EXPECT_TRUE(SamePoints(first.uavs, a.scenario().uavs));
}

TEST(EnvironmentSeeds, TerrainSeedOverridesTheRunSeed) {
  Config c1 = SmallConfig("raw", 1), c2 = SmallConfig("raw", 2);
  c1.env.terrain.seed = 5;
  c2.env.terrain.seed = 5;
  EXPECT_EQ(Environment(c1).terrain().elevation(), Environment(c2).terrain().elevation());
}

// ---- scenario ---------------------------------------------------------------

TEST(EnvironmentScenario, PerRunKeepsUsersAndBsAcrossResets) {
  Config c = SmallConfig();
  c.env.scenario.redraw = "per_run";
  Environment env(c);
  env.Reset();
  const Scenario first = env.scenario();
  env.Reset(123);
  EXPECT_TRUE(SamePoint(first.bs, env.scenario().bs));
  EXPECT_TRUE(SamePoints(first.users, env.scenario().users));
}

TEST(EnvironmentScenario, PerEpisodeRedrawsAtEveryReset) {
  Config c = SmallConfig();
  c.env.scenario.redraw = "per_episode";
  Environment env(c);
  env.Reset();
  const Scenario first = env.scenario();
  env.Reset();
  EXPECT_FALSE(SamePoint(first.bs, env.scenario().bs));
  EXPECT_FALSE(SamePoints(first.users, env.scenario().users));
}

TEST(EnvironmentScenario, UsersWithinSpreadBsAndUavAboveIt) {
  Config c = SmallConfig();
  c.env.users.count = 12;
  c.env.scenario.redraw = "per_episode";
  Environment env(c);
  for (int episode = 0; episode < 10; ++episode) {
    env.Reset();
    const Scenario& s = env.scenario();
    ASSERT_EQ(s.users.size(), 12u);
    for (const Point3& u : s.users) {
      EXPECT_GE(u.x, 0.0);
      EXPECT_LE(u.x, c.env.area_m);
      EXPECT_GE(u.y, 0.0);
      EXPECT_LE(u.y, c.env.area_m);
      EXPECT_EQ(u.z, c.env.users.height_m);
      for (const Point3& v : s.users) {
        EXPECT_LE(Distance2d(u, v), c.env.users.max_spread_m + 1e-9);
      }
    }
    EXPECT_EQ(s.bs.z, c.env.bs.height_m);
    ASSERT_EQ(s.uavs.size(), 1u);
    EXPECT_EQ(s.uavs[0].x, s.bs.x);
    EXPECT_EQ(s.uavs[0].y, s.bs.y);
    EXPECT_EQ(s.uavs[0].z, c.env.uavs.start_height_m);
  }
}

TEST(EnvironmentScenario, RandomStartInsideTheBox) {
  Config c = SmallConfig();
  c.env.uavs.start = "random";
  Environment env(c);
  for (int episode = 0; episode < 20; ++episode) {
    env.Reset();
    const Point3& p = env.scenario().uavs[0];
    EXPECT_TRUE(p.x >= 0.0 && p.x <= c.env.area_m);
    EXPECT_TRUE(p.y >= 0.0 && p.y <= c.env.area_m);
    EXPECT_TRUE(p.z >= c.env.uavs.min_height_m && p.z <= c.env.uavs.max_height_m);
  }
}

TEST(EnvironmentScenario, ResetAtAGivenStartPlacesTheUavsThere) {
  Config c = SmallConfig("raw");
  c.env.uavs.start = "random";
  Environment given(c), drawn(c);
  const std::vector<Point3> start = {{1234.0, 2345.0, 77.0}};
  const Observation& o = given.Reset(std::nullopt, start);
  drawn.Reset();
  EXPECT_TRUE(SamePoints(given.scenario().uavs, start));
  EXPECT_TRUE(SamePoints(given.info().scenario.uavs, start));
  EXPECT_FLOAT_EQ(o.vector[3], 1234.0f / c.env.area_m);
  EXPECT_FLOAT_EQ(o.vector[5], 77.0f / c.env.uavs.max_height_m);
  // The map and the power terms are those of the given position.
  CoverageOptions options;
  options.tx_power_dbm = c.env.uavs.power_dbm;
  options.rx_height_m = c.env.users.height_m;
  EXPECT_EQ(given.coverage_map(), CoverageMap(given.terrain(), given.radio(), start, options));
  EXPECT_DOUBLE_EQ(given.info().power.min_user_power_dbm,
                   given.EvaluatePower(start).min_user_power_dbm);
  // The episode stream advanced as a plain Reset's: the next starts agree.
  given.Reset();
  drawn.Reset();
  EXPECT_TRUE(SamePoints(given.scenario().uavs, drawn.scenario().uavs));
  // The episode then runs as usual.
  given.Reset(std::nullopt, start);
  EXPECT_NO_THROW(StepWith(given, Actions(3, 0)));
}

TEST(EnvironmentScenario, ResetAtRejectsBadStarts) {
  Config c = SmallConfig();
  Environment env(c);
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] { env.Reset(std::nullopt, {}); }),
            "start: must have 1 point(s) (one per UAV), got 0");
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] {
              env.Reset(std::nullopt, {{-5.0, 10.0, 50.0}});
            }),
            "start[0].x: must be in [0, " + FormatValue(c.env.area_m) + "], got -5");
  EXPECT_NE(MessageOf<std::invalid_argument>([&] {
              env.Reset(std::nullopt, {{10.0, 10.0, c.env.uavs.max_height_m + 1.0}});
            }).find("start[0].z: must be in ["),
            std::string::npos);
  EXPECT_NE(MessageOf<std::invalid_argument>([&] {
              env.Reset(std::nullopt, {{10.0, std::nan(""), 50.0}});
            }).find("start[0].y"),
            std::string::npos);
  // A rejected start leaves the environment as it was: not started.
  EXPECT_TRUE(env.needs_reset());
}

// ---- episode contract ----------------------------------------------------

TEST(EnvironmentEpisode, TruncatesAfterTheConfiguredSteps) {
  Config c = SmallConfig();
  c.env.episode.steps = 3;
  Environment env(c);
  EXPECT_TRUE(env.needs_reset());
  EXPECT_EQ(MessageOf<std::logic_error>([&] {
              StepWith(env, {0, 0, 0});
            }),
            "Environment.step: call reset() first");
  env.Reset();
  for (int t = 1; t <= 3; ++t) {
    const auto r = StepWith(env, {0.1f, 0.1f, 0.0f});
    EXPECT_FALSE(r.terminated);
    EXPECT_EQ(r.truncated, t == 3);
    EXPECT_EQ(r.info.step, t);
  }
  EXPECT_TRUE(env.needs_reset());
  EXPECT_EQ(MessageOf<std::logic_error>([&] {
              StepWith(env, {0, 0, 0});
            }),
            "Environment.step: the episode has ended (truncated after 3 "
            "steps); call reset()");
  env.Reset();
  EXPECT_FALSE(env.needs_reset());
  EXPECT_EQ(env.info().step, 0);
  EXPECT_FALSE(StepWith(env, {0, 0, 0}).truncated);
}

TEST(EnvironmentEpisode, BadActionsThrowAndLeaveTheEnvUsable) {
  Environment env(SmallConfig());
  env.Reset();
  StepWith(env, {0.1f, 0.0f, 0.0f});
  const Scenario before = env.scenario();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] {
              StepWith(env, {0, 0});
            }),
            "action: must have 3 values (3 per UAV), got 2");
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] {
              StepWith(env, {0, 0, 0, 0});
            }),
            "action: must have 3 values (3 per UAV), got 4");
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] {
              StepWith(env, {0, nan, 0});
            }),
            "action[1]: must be finite, got nan");
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] {
              StepWith(env, {0, 0, inf});
            }),
            "action[2]: must be finite, got inf");
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] {
              StepWith(env, {-inf, 0, 0});
            }),
            "action[0]: must be finite, got -inf");
  EXPECT_EQ(env.info().step, 1);
  EXPECT_TRUE(SamePoints(before.uavs, env.scenario().uavs));
  EXPECT_EQ(StepWith(env, {0.1f, 0.0f, 0.0f}).info.step, 2);
}

TEST(EnvironmentEpisode, MovedEnvironmentKeepsWorking) {
  Environment a(SmallConfig("pca_stack"));
  a.Reset();
  Environment b(std::move(a));
  EXPECT_EQ(StepWith(b, {0.1f, 0.2f, 0.0f}).info.step, 1);
}

TEST(EnvironmentEpisode, InvalidConfigNamesTheKey) {
  Config c = SmallConfig();
  c.env.observation.mode = "bogus";
  EXPECT_NE(
      MessageOf<std::invalid_argument>([&] { Environment env(c); }).find("env.observation.mode"),
      std::string::npos);
  c = SmallConfig("pca");
  c.env.pca.warmup_maps = 0;
  EXPECT_NE(MessageOf<std::invalid_argument>([&] { Environment env(c); }).find("warmup_maps"),
            std::string::npos);
}

TEST(EnvironmentEpisode, EvaluatePowerRejectsBadPositions) {
  Environment env(SmallConfig());
  EXPECT_NE(MessageOf<std::invalid_argument>([&] { env.EvaluatePower({}); }).find("uavs"),
            std::string::npos);
  EXPECT_NE(MessageOf<std::invalid_argument>([&] {
              env.EvaluatePower({{-5.0, 10.0, 50.0}});
            }).find("uavs[0]"),
            std::string::npos);
}

// ---- observations --------------------------------------------------------

TEST(EnvironmentObservation, RawMapIsTheNormalisedCoverageMap) {
  Environment env(SmallConfig("raw"));
  EXPECT_EQ(env.map_shape(), std::make_pair(16, 16));
  EXPECT_EQ(env.compressor(), nullptr);
  env.Reset();
  for (int t = 0; t < 5; ++t) {
    const Observation& o = StepWith(env, Actions(3, t)).observation;
    ASSERT_EQ(o.map.rows(), 16);
    ASSERT_EQ(o.map.cols(), 16);
    EXPECT_GE(o.map.minCoeff(), 0.0f);
    EXPECT_LE(o.map.maxCoeff(), 1.0f);
    const ObservationConfig& oc = env.config().env.observation;
    for (int k = 0; k < 256; ++k) {
      const double v =
          std::clamp((env.coverage_map()[k] - oc.min_dbm) / (oc.max_dbm - oc.min_dbm), 0.0, 1.0);
      ASSERT_NEAR(o.map(k / 16, k % 16), v, 1e-6);
    }
  }
  // The coverage map is the library's, best server over the UAVs.
  CoverageOptions options;
  options.tx_power_dbm = env.config().env.uavs.power_dbm;
  options.rx_height_m = env.config().env.users.height_m;
  EXPECT_EQ(env.coverage_map(),
            CoverageMap(env.terrain(), env.radio(), env.scenario().uavs, options));
}

TEST(EnvironmentObservation, VectorIsNormalisedPositions) {
  Config c = SmallConfig();
  c.env.uavs.start = "random";
  Environment env(c);
  EXPECT_EQ(env.vector_size(), 3 * (1 + 1 + 4));
  env.Reset();
  for (int t = 0; t < 5; ++t) {
    const Observation& o = StepWith(env, Actions(3, t)).observation;
    ASSERT_EQ(static_cast<int>(o.vector.size()), env.vector_size());
    for (float v : o.vector) {
      EXPECT_GE(v, 0.0f);
      EXPECT_LE(v, 1.0f);
    }
    const Scenario& s = env.scenario();
    EXPECT_FLOAT_EQ(o.vector[0], s.bs.x / c.env.area_m);
    EXPECT_FLOAT_EQ(o.vector[2], s.bs.z / c.env.uavs.max_height_m);
    EXPECT_FLOAT_EQ(o.vector[3], s.uavs[0].x / c.env.area_m);
    EXPECT_FLOAT_EQ(o.vector[5], s.uavs[0].z / c.env.uavs.max_height_m);
    EXPECT_FLOAT_EQ(o.vector[7], s.users[0].y / c.env.area_m);
  }
}

TEST(EnvironmentObservation, PcaMapIsTheScaledCompressedMap) {
  Config c = SmallConfig("pca");
  c.env.pca.fit_while_acting = false;
  Environment env(c);
  ASSERT_NE(env.compressor(), nullptr);
  EXPECT_TRUE(env.compressor()->pca().frozen());
  EXPECT_EQ(env.compressor()->pca().n_samples_seen(), 20 * 16);
  const auto shape = env.compressor()->image_shape();
  EXPECT_EQ(env.map_shape(), shape);
  EXPECT_EQ(shape.first, 16);
  EXPECT_LT(shape.second, 16);
  env.Reset();
  const Observation& o = StepWith(env, {0.2f, 0.2f, 0.2f}).observation;
  ASSERT_EQ(o.map.rows(), shape.first);
  ASSERT_EQ(o.map.cols(), shape.second);
  const RowMatrixXf expected =
      env.compressor()->Compress(Eigen::Map<const RowMatrixXf>(env.coverage_map().data(), 16, 16)) /
      static_cast<float>(c.env.observation.max_dbm - c.env.observation.min_dbm);
  EXPECT_LT((o.map - expected).cwiseAbs().maxCoeff(), 1e-5f);
}

TEST(EnvironmentObservation, PcaStackShiftsAndKeepsItsShape) {
  Config c = SmallConfig("pca_stack");
  c.env.episode.steps = 30;
  c.env.pca.fit_while_acting = true;
  Environment env(c);
  const auto [rows, k] = env.compressor()->image_shape();
  EXPECT_EQ(env.map_shape(), std::make_pair(rows, 4 * k));
  EXPECT_EQ(env.map_shape(), env.compressor()->stack_shape());
  const Observation& first = env.Reset();
  ASSERT_EQ(first.map.cols(), 4 * k);
  for (int i = 0; i < 3; ++i) {  // every slot holds the first map
    EXPECT_EQ(first.map.middleCols(i * k, k), first.map.rightCols(k));
  }
  RowMatrixXf previous = first.map;
  const std::int64_t seen = env.compressor()->pca().n_samples_seen();
  for (int t = 0; t < 5; ++t) {
    const Observation& o = StepWith(env, Actions(3, t)).observation;
    EXPECT_EQ(o.map.leftCols(3 * k), previous.rightCols(3 * k));
    previous = o.map;
  }
  // Fit while acting: partial fits every 10 maps, the shape stays.
  for (int t = 5; t < 25; ++t) StepWith(env, Actions(3, t));
  EXPECT_EQ(env.compressor()->pca().n_samples_seen(), seen + 20 * 16);
  EXPECT_EQ(env.map_shape(), std::make_pair(rows, 4 * k));
  EXPECT_EQ(env.observation().map.cols(), 4 * k);
  EXPECT_TRUE(env.observation().map.allFinite());
}

TEST(EnvironmentObservation, PcaBasisStaysTheWarmupsByDefault) {
  Config c = SmallConfig("pca_stack");
  c.env.episode.steps = 30;
  ASSERT_FALSE(c.env.pca.fit_while_acting);
  Environment env(c);
  const std::int64_t seen = env.compressor()->pca().n_samples_seen();
  const RowMatrixXd basis = env.compressor()->pca().components();
  env.Reset();
  for (int t = 0; t < 25; ++t) StepWith(env, Actions(3, t));
  EXPECT_EQ(env.compressor()->pca().n_samples_seen(), seen);
  EXPECT_EQ(env.compressor()->pca().components(), basis);
  EXPECT_EQ(env.compressor()->pending(), 0);
}

// ---- mobility and several UAVs ----------------------------------------------

TEST(EnvironmentMobility, RandomWalkMovesUsersStaticDoesNot) {
  Config c = SmallConfig();
  c.env.users.mobility = "random_walk";
  c.env.users.speed_m_per_step = 50.0;
  Environment walk(c);
  c.env.users.mobility = "static";
  Environment still(c);
  walk.Reset();
  still.Reset();
  const std::vector<Point3> start = walk.scenario().users;
  for (int t = 0; t < 4; ++t) {
    const std::vector<Point3> before = walk.scenario().users;
    const std::vector<Point3> still_before = still.scenario().users;
    StepWith(walk, {0, 0, 0});
    StepWith(still, {0, 0, 0});
    int moved = 0;
    for (std::size_t j = 0; j < before.size(); ++j) {
      const double d = Distance2d(before[j], walk.scenario().users[j]);
      EXPECT_LE(d, 50.0 + 1e-9);
      moved += std::fabs(d - 50.0) < 1e-6;
    }
    EXPECT_GT(moved, 0);
    EXPECT_TRUE(SamePoints(still_before, still.scenario().users));
  }
  walk.Reset();  // per_run: the users return to the run's positions
  EXPECT_TRUE(SamePoints(start, walk.scenario().users));
}

TEST(EnvironmentUavs, SeveralUavsServeTheirBestUsers) {
  Config c = SmallConfig();
  c.env.uavs.count = 2;
  c.env.users.count = 6;
  c.env.users.max_spread_m = 6000.0;
  Environment env(c);
  EXPECT_EQ(env.action_size(), 6);
  EXPECT_EQ(env.vector_size(), 3 * (1 + 2 + 6));
  env.Reset();
  for (const Point3& p : env.scenario().uavs) {  // on the start circle
    if (p.x > 0 && p.y > 0 && p.x < c.env.area_m && p.y < c.env.area_m) {
      EXPECT_NEAR(Distance2d(p, env.scenario().bs), 100.0, 1e-6);
    }
  }
  EXPECT_EQ(MessageOf<std::invalid_argument>([&] {
              StepWith(env, {0, 0, 0});
            }),
            "action: must have 6 values (3 per UAV), got 3");
  StepWith(env, {1.0f, 0.0f, 0.5f, -1.0f, 0.0f, 0.0f});
  const Scenario& s = env.scenario();
  const PowerEvaluation& both = env.info().power;
  const PowerEvaluation one = env.EvaluatePower({s.uavs[0]});
  const PowerEvaluation two = env.EvaluatePower({s.uavs[1]});
  ASSERT_EQ(both.backhaul_power_dbm.size(), 2u);
  for (std::size_t j = 0; j < s.users.size(); ++j) {
    EXPECT_EQ(both.user_power_dbm[j], std::max(one.user_power_dbm[j], two.user_power_dbm[j]));
    EXPECT_EQ(both.user_server[j], two.user_power_dbm[j] > one.user_power_dbm[j] ? 1 : 0);
  }
  EXPECT_EQ(both.backhaul_power_dbm[0], one.backhaul_power_dbm[0]);
  EXPECT_EQ(both.backhaul_power_dbm[1], two.backhaul_power_dbm[0]);
  // The map takes the best server per cell.
  CoverageOptions options;
  options.tx_power_dbm = c.env.uavs.power_dbm;
  options.rx_height_m = c.env.users.height_m;
  const std::vector<float> m0 = CoverageMap(env.terrain(), env.radio(), {s.uavs[0]}, options);
  const std::vector<float> m1 = CoverageMap(env.terrain(), env.radio(), {s.uavs[1]}, options);
  for (std::size_t k = 0; k < m0.size(); ++k) {
    ASSERT_EQ(env.coverage_map()[k], std::max(m0[k], m1[k]));
  }
}

TEST(EnvironmentUavs, SeveralUavsWithPcaStack) {
  Config c = SmallConfig("pca_stack");
  c.env.uavs.count = 3;
  Environment env(c);
  env.Reset();
  for (int t = 0; t < 5; ++t) {
    const auto r = StepWith(env, Actions(9, t));
    EXPECT_EQ(r.observation.map.cols(), env.map_shape().second);
    EXPECT_TRUE(std::isfinite(r.reward));
  }
}

}  // namespace
}  // namespace uavrelay

namespace uavrelay {
namespace {

// Checkpoint state: a new environment of the same config plus LoadState
// continues exactly like the original, including unfitted PCA maps.
TEST(EnvironmentState, SaveLoadContinuesExactly) {
  Config c = testing_env::SmallConfig("pca_stack");
  c.env.episode.steps = 7;  // 7 steps per episode, fits every 20 maps: pending
  c.env.pca.fit_batch_maps = 20;
  c.env.users.mobility = "random_walk";
  c.env.users.speed_m_per_step = 50.0;
  c.env.uavs.start = "random";
  Environment a(c);
  std::vector<float> action = {0.3f, -0.5f, 0.2f};
  auto run_episode = [&](Environment& env) {
    env.Reset();
    double total = 0.0;
    for (int t = 0; t < 7; ++t) total += env.Step(action.data(), 3).reward;
    return total;
  };
  run_episode(a);
  run_episode(a);
  EXPECT_THROW(
      {
        Environment mid(c);
        mid.Reset();
        mid.Step(action.data(), 3);
        mid.SaveState();
      },
      std::logic_error);
  const std::string state = a.SaveState();
  Environment b(c);
  b.LoadState(state, "test state");
  for (int e = 0; e < 3; ++e) {
    EXPECT_EQ(run_episode(a), run_episode(b)) << "episode " << e;
    EXPECT_TRUE(testing_env::SameObservation(a.observation(), b.observation()));
  }
  Config other = c;
  other.env.users.count += 1;
  Environment d(other);
  EXPECT_THROW(d.LoadState(state, "test state"), Error);
  std::string corrupt = state;
  corrupt[corrupt.size() / 2] ^= 0x7f;
  EXPECT_THROW(b.LoadState(corrupt, "test state"), Error);
}

}  // namespace
}  // namespace uavrelay
