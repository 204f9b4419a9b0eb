// Environment (env_hint.cpp): the oracle hint's lead (users extrapolated at
// constant velocity) and its reachable search (a one-step lookahead robust
// to the prediction's error).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "env/env_test_config.hpp"
#include "uavrelay/env/env.hpp"
#include "uavrelay/env/oracle.hpp"

namespace uavrelay {
namespace {

using testing_env::MessageOf;
using testing_env::SmallConfig;

Config Reachable() {
  Config c = SmallConfig("raw");
  c.env.observation.oracle_hint = true;
  c.env.observation.oracle_hint_search = "reachable";
  c.env.action.base = "oracle_hint";
  return c;
}

double Weakest(const Environment& env, const Point3& p, const std::vector<Point3>& users) {
  const PowerEvaluation e = env.EvaluatePower({p}, users);
  return *std::min_element(e.user_power_dbm.begin(), e.user_power_dbm.end());
}

// A zero action of a residual env flies exactly to the hint (a reachable
// hint is one move away); the position after one step.
Point3 HintAfterStep(Environment* env) {
  const std::vector<float> zero(3, 0.0f);
  env->Step(zero.data(), 3);
  return env->scenario().uavs[0];
}

TEST(OracleHint, ReachableWithoutErrorIsTheBestMoveOfOneStep) {
  Config c = Reachable();
  c.env.observation.oracle_hint_samples = 1;
  c.env.observation.oracle_hint_spread_m = 0.0;
  for (const std::uint64_t seed : {1, 2, 3}) {
    Environment env(c);
    env.Reset(seed);
    const Point3 me = env.scenario().uavs[0];
    const std::vector<Point3> users = env.scenario().observed_users;
    // Brute force over the 5 x 5 x 3 moves, clipped to the bounds.
    Point3 best{};
    double best_dbm = -1e300;
    for (int ix = 0; ix < 5; ++ix) {
      for (int iy = 0; iy < 5; ++iy) {
        for (int iz = -1; iz <= 1; ++iz) {
          const Point3 p{std::clamp(me.x + (ix - 2) * 0.5 * c.env.movement.max_horizontal_m, 0.0,
                                    c.env.area_m),
                         std::clamp(me.y + (iy - 2) * 0.5 * c.env.movement.max_horizontal_m, 0.0,
                                    c.env.area_m),
                         std::clamp(me.z + iz * c.env.movement.max_vertical_m,
                                    c.env.uavs.min_height_m, c.env.uavs.max_height_m)};
          const double w = Weakest(env, p, users);
          if (w > best_dbm) best_dbm = w, best = p;
        }
      }
    }
    const Point3 h = HintAfterStep(&env);
    EXPECT_NEAR(h.x, best.x, 1e-6) << seed;
    EXPECT_NEAR(h.y, best.y, 1e-6) << seed;
    EXPECT_NEAR(h.z, best.z, 1e-6) << seed;
  }
}

// The 5 x 5 x 3 moves of one step from the relay's position, clipped.
std::vector<Point3> Moves(const Config& c, const Point3& me) {
  std::vector<Point3> moves;
  for (int ix = 0; ix < 5; ++ix) {
    for (int iy = 0; iy < 5; ++iy) {
      for (int iz = -1; iz <= 1; ++iz) {
        moves.push_back(
            {std::clamp(me.x + (ix - 2) * 0.5 * c.env.movement.max_horizontal_m, 0.0, c.env.area_m),
             std::clamp(me.y + (iy - 2) * 0.5 * c.env.movement.max_horizontal_m, 0.0, c.env.area_m),
             std::clamp(me.z + iz * c.env.movement.max_vertical_m, c.env.uavs.min_height_m,
                        c.env.uavs.max_height_m)});
      }
    }
  }
  return moves;
}

double SquaredDistance(const Point3& a, const Point3& b) {
  return (a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z);
}

TEST(OracleHint, NearestTieBreakTakesTheTiedMoveNearestTheGlobalAnswer) {
  Config c = Reachable();
  c.env.observation.oracle_hint_samples = 1;
  c.env.observation.oracle_hint_spread_m = 0.0;
  c.env.observation.oracle_hint_ties = "nearest";
  c.env.observation.oracle_hint_tie_hits = 1;  // every move ties
  int moved = 0;
  for (const std::uint64_t seed : {1, 2, 3}) {
    Environment env(c);
    env.Reset(seed);
    const Point3 me = env.scenario().uavs[0];
    OracleOptions options;
    options.num_threads = 1;
    options.users = env.scenario().observed_users;
    const Point3 answer = BestPosition(env, options).uavs[0];
    const std::vector<Point3> moves = Moves(c, me);
    const Point3 best =
        *std::min_element(moves.begin(), moves.end(), [&](const Point3& a, const Point3& b) {
          return SquaredDistance(a, answer) < SquaredDistance(b, answer);
        });
    const Point3 h = HintAfterStep(&env);
    EXPECT_NEAR(h.x, best.x, 1e-6) << seed;
    EXPECT_NEAR(h.y, best.y, 1e-6) << seed;
    EXPECT_NEAR(h.z, best.z, 1e-6) << seed;
    moved += SquaredDistance(h, me) > 1.0 ? 1 : 0;
  }
  EXPECT_GT(moved, 0);
  // Without ties allowed the hits decide first: the move of most power.
  c.env.observation.oracle_hint_tie_hits = 0;
  Config power = c;
  power.env.observation.oracle_hint_ties = "power";
  Environment a(c), b(power);
  a.Reset(std::uint64_t{2});
  b.Reset(std::uint64_t{2});
  const Point3 me = a.scenario().uavs[0];
  const std::vector<Point3> moves = Moves(c, me);
  const std::vector<Point3> users = a.scenario().observed_users;
  OracleOptions options;
  options.num_threads = 1;
  options.users = users;
  const double reference = Weakest(a, BestPosition(a, options).uavs[0], users) - 3.0;
  const bool any = std::any_of(moves.begin(), moves.end(),
                               [&](const Point3& m) { return Weakest(a, m, users) >= reference; });
  const Point3 p = HintAfterStep(&a), q = HintAfterStep(&b);
  EXPECT_EQ(Weakest(a, p, users) >= reference, any);
  EXPECT_EQ(Weakest(b, q, users) >= reference, any);
  c.env.observation.oracle_hint_tie_hits = 2;
  const std::string message = MessageOf([&] { c.Validate(); });
  EXPECT_NE(message.find("env.observation.oracle_hint_tie_hits"), std::string::npos) << message;
  EXPECT_NE(message.find("oracle_hint_samples (1)"), std::string::npos) << message;
}

TEST(OracleHint, ReachableSamplesAreOneMoveAwayAndReproducible) {
  Config c = Reachable();
  c.env.observation.oracle_hint_spread_m = 300.0;
  c.env.observation.oracle_hint_samples = 8;
  c.env.users.mobility = "gauss_markov";
  c.env.users.min_speed_m_s = 10.0;
  c.env.users.max_speed_m_s = 20.0;
  c.env.episode.step_duration_s = 25.0;
  c.env.observation.oracle_hint_lead = 1.0;
  Environment a(c), b(c);
  a.Reset(std::uint64_t{4});
  b.Reset(std::uint64_t{4});
  const double h = c.env.movement.max_horizontal_m, v = c.env.movement.max_vertical_m;
  for (int t = 0; t < 4; ++t) {
    const Point3 me = a.scenario().uavs[0];
    const Point3 p = HintAfterStep(&a), q = HintAfterStep(&b);
    EXPECT_EQ(p.x, q.x);
    EXPECT_EQ(p.y, q.y);
    EXPECT_EQ(p.z, q.z);
    // On the lattice of the move box (or clipped to a bound).
    for (const double d : {p.x - me.x, p.y - me.y}) {
      EXPECT_LE(std::abs(d), h + 1e-6);
      const double k = d / (0.5 * h);
      const bool clipped = p.x == 0.0 || p.x == c.env.area_m || p.y == 0.0 || p.y == c.env.area_m;
      if (!clipped) EXPECT_NEAR(k, std::round(k), 1e-9);
    }
    EXPECT_LE(std::abs(p.z - me.z), v + 1e-6);
  }
  // Without a sampled error every sample is the prediction: one sample's answer.
  Config one = c, many = c;
  one.env.observation.oracle_hint_spread_m = many.env.observation.oracle_hint_spread_m = 0.0;
  one.env.observation.oracle_hint_samples = 1;
  Environment e1(one), e8(many);
  e1.Reset(std::uint64_t{6});
  e8.Reset(std::uint64_t{6});
  for (int t = 0; t < 3; ++t) {
    const Point3 p = HintAfterStep(&e1), q = HintAfterStep(&e8);
    EXPECT_EQ(p.x, q.x);
    EXPECT_EQ(p.y, q.y);
    EXPECT_EQ(p.z, q.z);
  }
  c.env.observation.oracle_hint = false;
  c.env.action.base = "none";
  c.env.observation.oracle_hint_lead = 0.0;
  const std::string message = MessageOf([&] { c.Validate(); });
  EXPECT_NE(message.find("env.observation.oracle_hint_search"), std::string::npos) << message;
}

TEST(OracleHint, LeadSearchesTheUsersExtrapolatedAtConstantVelocity) {
  Config c = SmallConfig("raw");
  c.env.observation.vector = "relative";
  c.env.users.mobility = "gauss_markov";
  c.env.users.min_speed_m_s = 10.0;
  c.env.users.max_speed_m_s = 20.0;
  c.env.episode.step_duration_s = 25.0;
  c.env.observation.oracle_hint = true;
  c.env.observation.oracle_hint_lead = 1.5;
  Environment env(c);
  const int frame = env.vector_size();
  const std::vector<float> action = {0.3f, -0.4f, 0.2f};
  const auto slot_for = [&](const std::vector<Point3>& users) {
    OracleOptions o;
    o.num_threads = 1;
    o.users = users;
    const Point3 h = BestPosition(env, o).uavs[0];
    const Point3& me = env.scenario().uavs[0];
    const double a = c.env.area_m;
    return std::vector<float>{static_cast<float>(std::clamp((h.x - me.x) / a, -1.0, 1.0)),
                              static_cast<float>(std::clamp((h.y - me.y) / a, -1.0, 1.0))};
  };
  const auto slot = [&](const std::vector<float>& v) {
    return std::vector<float>{v[frame - 3], v[frame - 2]};
  };
  // At a reset no displacement is known: the present users.
  EXPECT_EQ(slot(env.Reset(std::uint64_t{5}).vector), slot_for(env.scenario().observed_users));
  for (int t = 0; t < 3; ++t) {
    const std::vector<Point3> before = env.scenario().observed_users;
    env.Step(action.data(), 3);
    std::vector<Point3> led = env.scenario().observed_users;
    double moved = 0.0;
    for (std::size_t j = 0; j < led.size(); ++j) {
      const double dx = led[j].x - before[j].x, dy = led[j].y - before[j].y;
      moved += std::hypot(dx, dy);
      led[j].x = std::clamp(led[j].x + 1.5 * dx, 0.0, c.env.area_m);
      led[j].y = std::clamp(led[j].y + 1.5 * dy, 0.0, c.env.area_m);
    }
    EXPECT_GT(moved, 0.0);
    EXPECT_EQ(slot(env.observation().vector), slot_for(led));
    EXPECT_NE(slot(env.observation().vector), slot_for(env.scenario().observed_users));
  }
  c.env.observation.oracle_hint = false;
  const std::string message = MessageOf([&] { c.Validate(); });
  EXPECT_NE(message.find("env.observation.oracle_hint_lead"), std::string::npos) << message;
  c.env.observation.oracle_hint = true;
  c.env.observation.oracle_hint_lead = -1.0;
  EXPECT_NE(MessageOf([&] { c.Validate(); }).find("oracle_hint_lead"), std::string::npos);
}

}  // namespace
}  // namespace uavrelay
