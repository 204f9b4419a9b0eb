// BestPosition's joint pair search and what-if users (oracle.hpp): exact
// against brute force over every pair of a tiny grid (each UAV's start
// added), never worse than the
// coordinate sweep on the same grid, the minimum separation kept, the
// users override, and its errors.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "env/env_test_config.hpp"
#include "uavrelay/env/oracle.hpp"

namespace uavrelay {
namespace {

using testing_env::MessageOf;
using testing_env::SmallConfig;

Config TwoRelays(std::int64_t seed) {
  Config c = SmallConfig("raw", seed);
  c.env.uavs.count = 2;
  c.env.users.count = 6;
  c.env.users.max_spread_m = 7000.0;  // spread out: two relays help
  return c;
}

OracleOptions Tiny(const std::string& method) {
  OracleOptions o;
  o.grid_xy = 4;
  o.grid_z = 2;
  o.refinements = 0;
  o.method = method;
  o.num_threads = 2;
  return o;
}

// The same grid as the oracle's coarse one: grid_xy points per axis over
// [0, area], grid_z heights over [min, max].
std::vector<Point3> Grid(const Environment& env, int gxy, int gz) {
  const double a = env.terrain().size_m();
  const UavsConfig& u = env.config().env.uavs;
  std::vector<Point3> out;
  for (int k = 0; k < gz; ++k) {
    for (int j = 0; j < gxy; ++j) {
      for (int i = 0; i < gxy; ++i) {
        const double z = k + 1 == gz
                             ? u.max_height_m
                             : u.min_height_m + (u.max_height_m - u.min_height_m) * k / (gz - 1);
        const double y = j + 1 == gxy ? a : a * j / (gxy - 1);
        const double x = i + 1 == gxy ? a : a * i / (gxy - 1);
        out.push_back({x, y, z});
      }
    }
  }
  return out;
}

TEST(OracleJoint, ExactOverEveryPairOfItsGrid) {
  for (std::int64_t seed : {1, 2, 3}) {
    Environment env(TwoRelays(seed));
    env.Reset();
    const OracleResult joint = BestPosition(env, Tiny("joint"));
    double brute = env.EvaluatePower(env.scenario().uavs).min_user_power_dbm;  // the start
    // Each UAV's candidates: the grid and its own start.
    std::vector<Point3> first = Grid(env, 4, 2), second = first;
    first.push_back(env.scenario().uavs[0]);
    second.push_back(env.scenario().uavs[1]);
    for (const Point3& p : first) {
      for (const Point3& q : second) {
        brute = std::fmax(brute, env.EvaluatePower({p, q}).min_user_power_dbm);
      }
    }
    EXPECT_DOUBLE_EQ(joint.objective, brute) << seed;
    EXPECT_DOUBLE_EQ(env.EvaluatePower(joint.uavs).min_user_power_dbm, joint.objective);
    // The sweep on the same grid picks a pair of it too: never better.
    const OracleResult sweep = BestPosition(env, Tiny("sweep"));
    EXPECT_LE(sweep.objective, joint.objective) << seed;
  }
}

TEST(OracleJoint, CellMinR3IsScoredAsTheEnvironmentScoresIt) {
  Config c = TwoRelays(2);
  c.env.reward.r3 = "normalised_cell_min";
  Environment env(c);
  env.Reset();
  OracleOptions o = Tiny("joint");
  o.objective = "r3";
  const OracleResult r = BestPosition(env, o);
  EXPECT_DOUBLE_EQ(r.objective, env.EvaluatePower(r.uavs).r3);
  double brute = env.EvaluatePower(env.scenario().uavs).r3;
  std::vector<Point3> first = Grid(env, 4, 2), second = first;
  first.push_back(env.scenario().uavs[0]);
  second.push_back(env.scenario().uavs[1]);
  for (const Point3& p : first) {
    for (const Point3& q : second) brute = std::fmax(brute, env.EvaluatePower({p, q}).r3);
  }
  EXPECT_DOUBLE_EQ(r.objective, brute);
  // Its definition: the mean over serving UAVs of the weakest served user.
  const PowerEvaluation p = env.EvaluatePower(r.uavs);
  double lo[2] = {1e9, 1e9};
  for (std::size_t j = 0; j < p.user_power_dbm.size(); ++j) {
    lo[p.user_server[j]] = std::fmin(lo[p.user_server[j]], p.user_power_dbm[j]);
  }
  double sum = 0.0;
  int cells = 0;
  for (double v : lo) {
    if (v < 1e9)
      sum +=
          (v - c.env.observation.min_dbm) / (c.env.observation.max_dbm - c.env.observation.min_dbm),
          ++cells;
  }
  EXPECT_NEAR(p.r3, sum / cells, 1e-12);
}

TEST(OracleJoint, RefinementsAndSweepsNeverWorsenIt) {
  Environment env(TwoRelays(4));
  env.Reset();
  OracleOptions coarse = Tiny("joint");
  OracleOptions refined = coarse;
  refined.refinements = 2;
  EXPECT_GE(BestPosition(env, refined).objective, BestPosition(env, coarse).objective);
  // The default grid: joint at least as good as the default sweep.
  OracleOptions joint;
  joint.method = "joint";
  joint.grid_xy = 6;
  joint.grid_z = 3;
  OracleOptions sweep = joint;
  sweep.method = "sweep";
  EXPECT_GE(BestPosition(env, joint).objective, BestPosition(env, sweep).objective);
}

TEST(OracleJoint, KeepsTheMinimumSeparation) {
  for (const std::string method : {"joint", "sweep"}) {
    Config c = TwoRelays(5);
    c.env.users.max_spread_m = 500.0;  // one tight group: both relays want the same spot
    c.env.uavs.min_separation_m = 3000.0;
    Environment env(c);
    env.Reset();
    OracleOptions o = Tiny(method);
    o.refinements = 2;
    const OracleResult r = BestPosition(env, o);
    const Point3& p = r.uavs[0];
    const Point3& q = r.uavs[1];
    const Terrain& t = env.terrain();
    const double dz = (t.GroundAt(p.x, p.y) + p.z) - (t.GroundAt(q.x, q.y) + q.z);
    EXPECT_GE(std::sqrt((p.x - q.x) * (p.x - q.x) + (p.y - q.y) * (p.y - q.y) + dz * dz), 3000.0)
        << method;
  }
}

TEST(OracleJoint, WhatIfUsers) {
  Environment env(SmallConfig("raw", 6));
  env.Reset();
  OracleOptions o;
  o.grid_xy = 5;
  o.grid_z = 2;
  o.refinements = 1;
  // The scenario's users given explicitly: the same answer.
  o.users = env.scenario().users;
  const OracleResult same = BestPosition(env, o);
  o.users.reset();
  EXPECT_EQ(BestPosition(env, o).objective, same.objective);
  // Users moved 3 km east: the answer is for them, and the powers too.
  std::vector<Point3> moved = env.scenario().users;
  for (Point3& u : moved) u.x = std::fmin(u.x + 3000.0, env.terrain().size_m());
  o.users = moved;
  const OracleResult r = BestPosition(env, o);
  EXPECT_DOUBLE_EQ(r.objective, env.EvaluatePower(r.uavs, moved).min_user_power_dbm);
  EXPECT_GE(env.EvaluatePower(same.uavs).min_user_power_dbm,
            env.EvaluatePower(r.uavs).min_user_power_dbm - 1e-9);
}

TEST(OracleJoint, Errors) {
  Config c = TwoRelays(1);
  c.env.uavs.count = 3;
  Environment three(c);
  three.Reset();
  OracleOptions o;
  o.method = "joint";
  EXPECT_EQ(MessageOf([&] { BestPosition(three, o); }),
            "method: joint searches pairs of positions, for at most 2 UAVs; this environment "
            "has 3 (use sweep)");
  o.method = "pairs";
  EXPECT_EQ(MessageOf([&] { BestPosition(three, o); }),
            "method: must be sweep or joint, got \"pairs\"");
  Environment one(SmallConfig());
  one.Reset();
  o.method = "sweep";
  o.users = std::vector<Point3>{};
  EXPECT_EQ(MessageOf([&] { BestPosition(one, o); }), "users: needs at least one user, got none");
}

}  // namespace
}  // namespace uavrelay
