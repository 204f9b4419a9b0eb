// Reference policies (baselines.hpp): the oracle flight's action, hover and
// random returns against hand-run episodes, seeds of the trainer's
// evaluation, and errors.
#include "uavrelay/env/baselines.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "env/env_test_config.hpp"
#include "uavrelay/env/oracle.hpp"

namespace uavrelay {
namespace {

using testing_env::MessageOf;
using testing_env::SmallConfig;

Config FlightConfig() {
  Config c = SmallConfig();
  c.env.episode.steps = 12;
  c.env.movement.max_horizontal_m = 1000.0;
  c.env.reward.c2 = 0.0;
  c.env.reward.r3 = "normalised_min";  // grows with the weakest user's power
  return c;
}

TEST(Baselines, OracleFlightActionIsFullSpeedThenExact) {
  Environment env(FlightConfig());
  env.Reset();
  const Point3 p = env.scenario().uavs[0];
  const std::vector<float> far = OracleFlightAction(env, {{p.x + 5000.0, p.y - 250.0, p.z + 3.0}});
  EXPECT_EQ(far[0], 1.0f);
  EXPECT_FLOAT_EQ(far[1], -0.25f);
  EXPECT_FLOAT_EQ(far[2], 0.1f);
  const std::vector<float> here = OracleFlightAction(env, {p});
  for (float a : here) EXPECT_EQ(a, 0.0f);
  EXPECT_EQ(MessageOf([&] {
              OracleFlightAction(env, {p, p});
            }),
            "targets: must have one position per UAV (1), got 2");
}

TEST(Baselines, HoverAndFlightEqualHandRunEpisodes) {
  const Config c = FlightConfig();
  Environment env(c);
  BaselineOptions o;
  o.episodes = 2;
  const BaselineResult hover = RunBaseline(env, "hover", o);
  const BaselineResult flight = RunBaseline(env, "oracle_flight", o);
  ASSERT_EQ(hover.episodes.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    const std::uint64_t seed = EvaluationResetSeed(static_cast<std::uint64_t>(c.seed), i);
    EXPECT_EQ(hover.episodes[i].seed, seed);
    // Hover by hand: the zero action.
    Environment h(c);
    h.Reset(seed);
    double ret = 0.0;
    const float zero[3] = {0.0f, 0.0f, 0.0f};
    for (int s = 0; s < c.env.episode.steps; ++s) ret += h.Step(zero, 3).reward;
    EXPECT_DOUBLE_EQ(hover.episodes[i].episode_return, ret);
    // The flight by hand, towards the oracle of the episode's scenario.
    Environment f(c);
    f.Reset(seed);
    const std::vector<Point3> target = BestPosition(f).uavs;
    double fret = 0.0, last_min = 0.0;
    for (int s = 0; s < c.env.episode.steps; ++s) {
      const std::vector<float> a = OracleFlightAction(f, target);
      const auto step = f.Step(a.data(), 3);
      fret += step.reward;
      last_min = step.info.power.min_user_power_dbm;
    }
    EXPECT_DOUBLE_EQ(flight.episodes[i].episode_return, fret);
    EXPECT_DOUBLE_EQ(flight.episodes[i].min_user_power_dbm, last_min);
    EXPECT_EQ(flight.episodes[i].mean_r1, 1.0);  // the flight never pushes out
  }
  // The flight reaches the oracle within 12 steps on this 8 km area, so its
  // weakest user ends at the oracle's power, far above hovering's.
  EXPECT_GT(flight.mean_return, hover.mean_return);
  EXPECT_GT(flight.mean_min_user_power_dbm, hover.mean_min_user_power_dbm);
}

TEST(Baselines, RandomIsSeededAndAllThreeRun) {
  Environment env(FlightConfig());
  BaselineOptions o;
  o.random_seed = 3;
  const double a = RunBaseline(env, "random", o).mean_return;
  const double b = RunBaseline(env, "random", o).mean_return;
  EXPECT_EQ(a, b);
  o.random_seed = 4;
  EXPECT_NE(RunBaseline(env, "random", o).mean_return, a);
  const Baselines all = RunBaselines(env);
  EXPECT_EQ(all.random.policy, "random");
  EXPECT_EQ(all.hover.policy, "hover");
  EXPECT_EQ(all.oracle_flight.policy, "oracle_flight");
  EXPECT_EQ(all.oracle_uavs.size(), 1u);
  // The flight ends at the oracle, from where the search finds no worse point.
  EXPECT_GE(all.oracle_min_user_power_dbm, all.oracle_flight.mean_min_user_power_dbm - 1e-9);
}

TEST(Baselines, BadArgumentsNameTheField) {
  Environment env(FlightConfig());
  EXPECT_EQ(MessageOf([&] { RunBaseline(env, "greedy"); }),
            "policy: must be random, hover or oracle_flight, got \"greedy\"");
  BaselineOptions o;
  o.episodes = 0;
  EXPECT_EQ(MessageOf([&] { RunBaseline(env, "hover", o); }), "episodes: must be >= 1, got 0");
}

}  // namespace
}  // namespace uavrelay
