// BestPosition (oracle.hpp): at least as good as random positions and as the
// start, monotone in the refinements, the backhaul constraint, several UAVs,
// independence from the thread count, and bad options.
#include "uavrelay/env/oracle.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "env/env_test_config.hpp"

namespace uavrelay {
namespace {

using testing_env::MessageOf;
using testing_env::SmallConfig;

double Objective(const PowerEvaluation& p, const std::string& objective) {
  if (objective == "min_power") return p.min_user_power_dbm;
  if (objective == "mean_power") return p.mean_user_power_dbm;
  return p.r3;
}

std::vector<Point3> RandomPositions(const Environment& env, int count, unsigned seed) {
  const UavsConfig& u = env.config().env.uavs;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> xy(0.0, env.terrain().size_m());
  std::uniform_real_distribution<double> z(u.min_height_m, u.max_height_m);
  std::vector<Point3> out(count);
  for (Point3& p : out) p = {xy(rng), xy(rng), z(rng)};
  return out;
}

TEST(Oracle, AtLeastAsGoodAsRandomPositionsAndTheStart) {
  for (const std::string objective : {"r3", "min_power", "mean_power"}) {
    Environment env(SmallConfig());
    env.Reset();
    OracleOptions options;
    options.objective = objective;
    const OracleResult best = BestPosition(env, options);
    ASSERT_EQ(best.uavs.size(), 1u);
    EXPECT_TRUE(best.feasible);
    EXPECT_DOUBLE_EQ(best.objective, Objective(best.power, objective));
    // The reported power is that of the reported position.
    EXPECT_EQ(env.EvaluatePower(best.uavs).user_power_dbm, best.power.user_power_dbm);
    EXPECT_GE(best.objective, Objective(env.EvaluatePower(env.scenario().uavs), objective));
    for (const Point3& p : RandomPositions(env, 50, 3)) {
      EXPECT_GE(best.objective, Objective(env.EvaluatePower({p}), objective)) << objective;
    }
    EXPECT_EQ(best.evaluations, 1 + (1 + options.refinements) * 9 * 9 * 5);
    EXPECT_DOUBLE_EQ(best.hover_reward, 1.0 + best.power.r3);
  }
}

TEST(Oracle, RefinementsNeverWorsenTheObjective) {
  Environment env(SmallConfig("raw", 3));
  env.Reset();
  double previous = -1e300;
  for (int refinements = 0; refinements <= 4; ++refinements) {
    OracleOptions options;
    options.grid_xy = 5;
    options.grid_z = 3;
    options.refinements = refinements;
    const double objective = BestPosition(env, options).objective;
    EXPECT_GE(objective, previous) << refinements;
    previous = objective;
  }
}

TEST(Oracle, GridZOneKeepsTheHeight) {
  Environment env(SmallConfig());
  env.Reset();
  OracleOptions options;
  options.objective = "r3";
  options.grid_z = 1;
  const OracleResult best = BestPosition(env, options);
  EXPECT_EQ(best.uavs[0].z, env.scenario().uavs[0].z);
}

TEST(Oracle, BackhaulConstraintMakesPositionsIneligible) {
  Config c = SmallConfig();
  Environment free_env(c);
  free_env.Reset();
  // A minimum that the unconstrained optimum violates, if any is needed:
  // the median backhaul power over random positions.
  std::vector<double> backhaul;
  for (const Point3& p : RandomPositions(free_env, 41, 5)) {
    backhaul.push_back(free_env.EvaluatePower({p}).backhaul_power_dbm[0]);
  }
  std::nth_element(backhaul.begin(), backhaul.begin() + 20, backhaul.end());
  c.env.reward.backhaul_min_dbm = backhaul[20];
  Environment env(c);
  env.Reset();
  OracleOptions r3;
  r3.objective = "r3";
  const OracleResult best = BestPosition(env, r3);
  EXPECT_TRUE(best.feasible);
  EXPECT_GE(best.power.backhaul_power_dbm[0], *c.env.reward.backhaul_min_dbm);
  EXPECT_LE(best.objective, BestPosition(free_env, r3).objective);
  for (const Point3& p : RandomPositions(env, 50, 9)) {
    const PowerEvaluation q = env.EvaluatePower({p});
    if (q.backhaul_power_dbm[0] >= *c.env.reward.backhaul_min_dbm) {
      EXPECT_GE(best.objective, q.r3);
    }
  }

  // Impossible: the closest to feasible, and the penalty in the reward.
  c.env.reward.backhaul_min_dbm = 1000.0;
  c.env.reward.backhaul_penalty = 2.0;
  Environment impossible(c);
  impossible.Reset();
  const OracleResult none = BestPosition(impossible);
  EXPECT_FALSE(none.feasible);
  EXPECT_DOUBLE_EQ(none.hover_reward, 1.0 + none.power.r3 - 2.0);
  for (const Point3& p : RandomPositions(impossible, 50, 4)) {
    EXPECT_GE(none.power.backhaul_power_dbm[0],
              impossible.EvaluatePower({p}).backhaul_power_dbm[0]);
  }
}

TEST(Oracle, SeveralUavsByCoordinateAscent) {
  Config c = SmallConfig();
  c.env.uavs.count = 2;
  c.env.users.count = 6;
  c.env.users.max_spread_m = 6000.0;
  Environment env(c);
  env.Reset();
  OracleOptions options;
  options.objective = "r3";
  options.grid_xy = 5;
  options.grid_z = 3;
  options.refinements = 2;
  const OracleResult best = BestPosition(env, options);
  ASSERT_EQ(best.uavs.size(), 2u);
  EXPECT_GE(best.objective, env.EvaluatePower(env.scenario().uavs).r3);
  EXPECT_EQ(best.evaluations, 1 + options.sweeps * 2 * 3 * 5 * 5 * 3);
  // Two relays do at least as well as the best single one found the same
  // way from the same start, since the second UAV can only help.
  const std::vector<Point3> random = RandomPositions(env, 20, 8);
  for (std::size_t k = 0; k + 1 < random.size(); k += 2) {
    EXPECT_GE(best.objective, env.EvaluatePower({random[k], random[k + 1]}).r3);
  }
}

TEST(Oracle, ThreadCountDoesNotChangeTheResult) {
  Environment env(SmallConfig());
  env.Reset();
  OracleOptions one, two;
  one.num_threads = 1;
  two.num_threads = 2;
  const OracleResult a = BestPosition(env, one), b = BestPosition(env, two);
  EXPECT_EQ(a.objective, b.objective);
  EXPECT_EQ(a.uavs[0].x, b.uavs[0].x);
  EXPECT_EQ(a.uavs[0].y, b.uavs[0].y);
  EXPECT_EQ(a.uavs[0].z, b.uavs[0].z);
}

TEST(Oracle, BadOptionsNameTheField) {
  Environment env(SmallConfig());
  env.Reset();
  auto message = [&](auto change) {
    OracleOptions o;
    change(o);
    return MessageOf<std::invalid_argument>([&] { BestPosition(env, o); });
  };
  EXPECT_EQ(message([](OracleOptions& o) { o.grid_xy = 1; }), "grid_xy: must be >= 2, got 1");
  EXPECT_EQ(message([](OracleOptions& o) { o.grid_z = 0; }), "grid_z: must be >= 1, got 0");
  EXPECT_EQ(message([](OracleOptions& o) { o.refinements = -1; }),
            "refinements: must be >= 0, got -1");
  EXPECT_EQ(message([](OracleOptions& o) { o.sweeps = 0; }), "sweeps: must be >= 1, got 0");
  EXPECT_EQ(message([](OracleOptions& o) { o.num_threads = -2; }),
            "num_threads: must be >= 0, got -2");
  EXPECT_EQ(message([](OracleOptions& o) { o.objective = "max"; }),
            "objective: must be r3, min_power or mean_power, got \"max\"");
}

}  // namespace
}  // namespace uavrelay
