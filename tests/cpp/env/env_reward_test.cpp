// Environment (env.hpp, env_reward.cpp): bounds clipping and r1, the signs
// of r2 (signed and printed), r2 against its definition, r3 and the total
// from the info powers, the powers against the checked channel model, the
// backhaul penalty and the coverage summary; on 16 x 16 grids.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "env/env_test_config.hpp"
#include "uavrelay/env/env.hpp"
#include "uavrelay/env/oracle.hpp"
#include "uavrelay/radio/radio.hpp"

namespace uavrelay {
namespace {

using testing_env::Actions;
using testing_env::SamePoints;
using testing_env::SmallConfig;
using testing_env::StepWith;

// ---- bounds and r1 -------------------------------------------------------

TEST(EnvironmentBounds, AttemptedExitIsClippedAndZeroesR1) {
  Config c = SmallConfig();
  c.env.movement.max_horizontal_m = c.env.area_m;  // one step always exits
  c.env.movement.max_vertical_m = 1000.0;
  Environment env(c);
  env.Reset();
  StepInfo r = StepWith(env, {1.0f, 0.0f, 0.0f}).info;
  EXPECT_TRUE(r.out_of_bounds);
  EXPECT_EQ(r.reward.r1, 0.0);
  EXPECT_EQ(env.scenario().uavs[0].x, c.env.area_m);

  r = StepWith(env, {-0.01f, 0.0f, 0.0f}).info;  // back inside
  EXPECT_FALSE(r.out_of_bounds);
  EXPECT_EQ(r.reward.r1, 1.0);
  EXPECT_NEAR(env.scenario().uavs[0].x, c.env.area_m - 0.01 * c.env.area_m,
              1e-3);  // -0.01f in float

  r = StepWith(env, {0.0f, 0.0f, 1.0f}).info;  // above max height
  EXPECT_TRUE(r.out_of_bounds);
  EXPECT_EQ(env.scenario().uavs[0].z, c.env.uavs.max_height_m);

  r = StepWith(env, {-1.0f, -1.0f, -1.0f}).info;  // every lower bound
  EXPECT_TRUE(r.out_of_bounds);
  EXPECT_EQ(r.reward.r1, 0.0);
  EXPECT_EQ(env.scenario().uavs[0].x, 0.0);
  EXPECT_EQ(env.scenario().uavs[0].y, 0.0);
  EXPECT_EQ(env.scenario().uavs[0].z, c.env.uavs.min_height_m);
}

TEST(EnvironmentBounds, GradedR1FallsWithTheAttemptedOvershoot) {
  Config c = SmallConfig();
  c.env.reward.r1 = "graded";
  c.env.movement.max_horizontal_m = 1000.0;
  c.env.movement.max_vertical_m = 30.0;
  c.env.uavs.start_height_m = c.env.uavs.max_height_m - 15.0;
  Environment env(c);
  env.Reset();
  // Inside the bounds: 1, as the step reading.
  StepInfo r = StepWith(env, {0.0f, 0.0f, 0.1f}).info;
  EXPECT_FALSE(r.out_of_bounds);
  EXPECT_EQ(r.reward.r1, 1.0);
  // At 288 m, +27 m: 15 m past the 300 m ceiling = 0.5 of the 30 m step.
  r = StepWith(env, {0.0f, 0.0f, 0.9f}).info;
  EXPECT_TRUE(r.out_of_bounds);
  EXPECT_NEAR(r.reward.r1, 1.0 - 15.0 / 30.0, 1e-6);
  EXPECT_EQ(env.scenario().uavs[0].z, c.env.uavs.max_height_m);
  // At the ceiling, pushing at full speed: 0, as the step reading.
  r = StepWith(env, {0.0f, 0.0f, 1.0f}).info;
  EXPECT_NEAR(r.reward.r1, 0.0, 1e-9);
  // Horizontal overshoot counts against the horizontal step; the largest wins.
  Config h = c;
  h.env.uavs.start_height_m = 100.0;
  Environment e2(h);
  e2.Reset();
  const double x0 = e2.scenario().uavs[0].x;
  const float push = static_cast<float>((h.env.area_m - x0 + 250.0) / 1000.0);
  if (push <= 1.0f) {
    r = StepWith(e2, {push, 0.0f, 0.0f}).info;
    EXPECT_NEAR(r.reward.r1, 0.75, 1e-3);
    EXPECT_NEAR(r.reward.total,
                h.env.reward.c1 * r.reward.r1 + h.env.reward.c2 * r.reward.r2 +
                    h.env.reward.c3 * r.reward.r3,
                1e-9);
  }
}

TEST(EnvironmentBounds, ActionsOutsideUnitBoxAreClipped) {
  const Config c = SmallConfig();
  Environment a(c), b(c);
  a.Reset();
  b.Reset();
  const auto ra = StepWith(a, {5.0f, -7.0f, 0.3f});
  const auto rb = StepWith(b, {1.0f, -1.0f, 0.3f});
  EXPECT_TRUE(SamePoints(a.scenario().uavs, b.scenario().uavs));
  EXPECT_EQ(ra.reward, rb.reward);
}

// ---- rewards -------------------------------------------------------------

// A seed whose UAV starts far from the users' cluster, with room to move
// 500 m away from it.
struct FarStart {
  Config config;
  double dx = 0.0, dy = 0.0;  // unit vector from the UAV to the centroid
};

FarStart FindFarStart(const std::string& r2) {
  for (int seed = 0; seed < 200; ++seed) {
    Config c = SmallConfig("raw", seed);
    c.env.users.max_spread_m = 1000.0;
    c.env.reward.r2 = r2;
    Environment env(c);
    env.Reset();
    const Scenario& s = env.scenario();
    double cx = 0.0, cy = 0.0;
    for (const Point3& u : s.users) {
      cx += u.x / s.users.size();
      cy += u.y / s.users.size();
    }
    const Point3& p = s.uavs[0];
    const double d = std::hypot(cx - p.x, cy - p.y);
    if (d < 3000.0) continue;
    FarStart f{c, (cx - p.x) / d, (cy - p.y) / d};
    const double ax = p.x - 500.0 * f.dx, ay = p.y - 500.0 * f.dy;
    if (ax < 0 || ay < 0 || ax > c.env.area_m || ay > c.env.area_m) continue;
    return f;
  }
  ADD_FAILURE() << "no seed with a far start";
  return {};
}

TEST(EnvironmentReward, SignedR2PositiveTowardUsersNegativeAway) {
  const FarStart f = FindFarStart("signed");
  Environment env(f.config);
  env.Reset();
  const float tx = static_cast<float>(f.dx), ty = static_cast<float>(f.dy);
  EXPECT_GT(StepWith(env, {tx, ty, 0.0f}).info.reward.r2, 0.0);
  env.Reset();
  const double away = StepWith(env, {-tx, -ty, 0.0f}).info.reward.r2;
  EXPECT_LT(away, 0.0);
  env.Reset();
  EXPECT_EQ(StepWith(env, {0.0f, 0.0f, 0.0f}).info.reward.r2, 0.0);
}

TEST(EnvironmentReward, PrintedR2IsNonNegativeAndMatchesTheSignedMagnitude) {
  const FarStart signed_start = FindFarStart("signed");
  const FarStart f = FindFarStart("printed");
  Environment env(f.config), env_signed(signed_start.config);
  const float tx = static_cast<float>(f.dx), ty = static_cast<float>(f.dy);
  for (float s : {1.0f, -1.0f}) {
    env.Reset();
    env_signed.Reset();
    const double printed = StepWith(env, {s * tx, s * ty, 0.5f}).info.reward.r2;
    const double with_sign = StepWith(env_signed, {s * tx, s * ty, 0.5f}).info.reward.r2;
    EXPECT_GT(printed, 0.0);
    EXPECT_DOUBLE_EQ(printed, std::fabs(with_sign));
  }
}

TEST(EnvironmentReward, R2IsDisplacementOverMeanUserDistance) {
  Config c = SmallConfig();
  c.env.radio.diffraction = "none";
  Environment env(c);
  env.Reset();
  const Point3 before = env.scenario().uavs[0];
  const auto r = StepWith(env, {0.4f, -0.3f, 0.2f});
  const Point3 after = env.scenario().uavs[0];
  const Terrain& t = env.terrain();
  auto abs_z = [&](const Point3& p) { return t.GroundAt(p.x, p.y) + p.z; };
  auto mean_distance = [&](const Point3& p) {
    double sum = 0.0;
    for (const Point3& u : env.scenario().users) {
      sum += std::sqrt(std::pow(u.x - p.x, 2) + std::pow(u.y - p.y, 2) +
                       std::pow(abs_z(u) - abs_z(p), 2));
    }
    return sum / env.scenario().users.size();
  };
  const double displacement =
      std::sqrt(std::pow(after.x - before.x, 2) + std::pow(after.y - before.y, 2) +
                std::pow(abs_z(after) - abs_z(before), 2));
  const double sign = mean_distance(before) > mean_distance(after) ? 1.0 : -1.0;
  EXPECT_NEAR(r.info.reward.r2, sign * displacement / mean_distance(after), 1e-12);
}

TEST(EnvironmentReward, R3AndTotalFromTheInfoPowers) {
  Config c = SmallConfig();
  c.env.reward.c1 = 0.5;
  c.env.reward.c2 = 2.0;
  c.env.reward.c3 = 3.0;
  Environment env(c);
  env.Reset();
  for (int t = 0; t < 5; ++t) {
    const auto r = StepWith(env, Actions(3, t));
    const PowerEvaluation& p = r.info.power;
    ASSERT_EQ(p.user_power_dbm.size(), 4u);
    const double min = *std::min_element(p.user_power_dbm.begin(), p.user_power_dbm.end());
    double mean_abs = 0.0, mean = 0.0;
    for (double v : p.user_power_dbm) {
      mean_abs += std::fabs(v) / 4.0;
      mean += v / 4.0;
    }
    EXPECT_DOUBLE_EQ(p.min_user_power_dbm, min);
    EXPECT_NEAR(p.mean_user_power_dbm, mean, 1e-9);
    EXPECT_NEAR(p.r3, min / mean_abs, 1e-12);
    EXPECT_EQ(r.info.reward.r3, p.r3);
    const RewardTerms& w = r.info.reward;
    EXPECT_EQ(w.penalty, 0.0);
    EXPECT_DOUBLE_EQ(w.total, 0.5 * w.r1 + 2.0 * w.r2 + 3.0 * w.r3);
    EXPECT_EQ(r.reward, w.total);
  }
}

TEST(EnvironmentReward, PowersMatchTheCheckedChannelModel) {
  Environment env(SmallConfig());
  env.Reset();
  StepWith(env, {0.3f, 0.3f, 0.3f});
  const Scenario& s = env.scenario();
  const PowerEvaluation& p = env.info().power;
  const Config& c = env.config();
  for (std::size_t j = 0; j < s.users.size(); ++j) {
    const double expected =
        c.env.uavs.power_dbm +
        ChannelGainDb(env.terrain(), env.radio(), s.uavs[0], s.users[j], Link::kUav).total_db();
    EXPECT_NEAR(p.user_power_dbm[j], expected, 1e-9);
    EXPECT_EQ(p.user_server[j], 0);
  }
  const double backhaul =
      c.env.bs.power_dbm +
      ChannelGainDb(env.terrain(), env.radio(), s.bs, s.uavs[0], Link::kBs).total_db();
  EXPECT_NEAR(p.backhaul_power_dbm[0], backhaul, 1e-9);
  // EvaluatePower is the same function on the same positions.
  const PowerEvaluation q = env.EvaluatePower(s.uavs);
  EXPECT_EQ(q.user_power_dbm, p.user_power_dbm);
  EXPECT_EQ(q.r3, p.r3);
}

TEST(EnvironmentReward, BackhaulPenaltyWhenBelowTheMinimum) {
  for (double min_dbm : {1000.0, -1000.0}) {
    Config c = SmallConfig();
    c.env.reward.backhaul_min_dbm = min_dbm;
    c.env.reward.backhaul_penalty = 2.5;
    Environment env(c);
    env.Reset();
    const auto r = StepWith(env, {0.1f, 0.1f, 0.1f});
    const RewardTerms& w = r.info.reward;
    EXPECT_EQ(w.penalty, min_dbm > 0 ? 2.5 : 0.0);
    EXPECT_DOUBLE_EQ(w.total, w.r1 + w.r2 + w.r3 - w.penalty);
  }
}

TEST(EnvironmentReward, CoverageSummaryOfTheMap) {
  Environment env(SmallConfig());
  env.Reset();
  const StepInfo& info = StepWith(env, {0.2f, 0.0f, 0.0f}).info;
  EXPECT_EQ(info.coverage.threshold_dbm, env.config().env.observation.coverage_threshold_dbm);
  const auto [lo, hi] = std::minmax_element(env.coverage_map().begin(), env.coverage_map().end());
  EXPECT_EQ(info.coverage.min_dbm, *lo);
  EXPECT_EQ(info.coverage.max_dbm, *hi);
  EXPECT_GE(info.coverage.covered_fraction, 0.0);
  EXPECT_LE(info.coverage.covered_fraction, 1.0);
}

TEST(EnvironmentReward, WithinOracleIsTheBenchmarksThreeDecibelIndicator) {
  Config c = SmallConfig("raw");
  c.env.reward.r3 = "within_oracle";
  c.env.reward.r1 = "overshoot";  // 0 in bounds
  c.env.reward.c2 = 0.0;
  c.env.episode.steps = 30;
  c.env.users.mobility = "random_waypoint";
  c.env.users.min_speed_m_s = 1.0;
  c.env.users.max_speed_m_s = 2.0;
  int hits = 0, misses = 0;
  for (const std::uint64_t seed : {1, 2, 3, 4}) {
    Environment env(c);
    env.Reset(seed);
    OracleOptions one;
    one.num_threads = 1;
    for (int t = 0; t < 30; ++t) {
      // Toward the present oracle, so some steps land within 3 dB and some do not.
      const Point3 target = BestPosition(env, one).uavs[0];
      const Point3& p = env.scenario().uavs[0];
      const std::vector<float> a = {
          static_cast<float>(
              std::clamp((target.x - p.x) / c.env.movement.max_horizontal_m, -1.0, 1.0)),
          static_cast<float>(
              std::clamp((target.y - p.y) / c.env.movement.max_horizontal_m, -1.0, 1.0)),
          0.0f};
      const Environment::StepResult r = env.Step(a.data(), 3);
      const double best = BestPosition(env, one).power.min_user_power_dbm;  // users after the step
      const bool within = r.info.power.min_user_power_dbm >= best - 3.0;
      EXPECT_EQ(r.info.reward.r3, within ? 1.0 : 0.0);
      (within ? hits : misses) += 1;
      EXPECT_DOUBLE_EQ(r.info.reward.total, c.env.reward.c1 * r.info.reward.r1 +
                                                c.env.reward.c3 * r.info.reward.r3 -
                                                r.info.reward.penalty);
    }
  }
  EXPECT_GT(hits, 0);
  EXPECT_GT(misses, 0);
  // At the oracle's position the hover reward counts the indicator as met.
  Environment env(c);
  env.Reset(std::uint64_t{1});
  OracleOptions one;
  one.num_threads = 1;
  EXPECT_DOUBLE_EQ(BestPosition(env, one).hover_reward, c.env.reward.c3 * 1.0);
}

}  // namespace
}  // namespace uavrelay
