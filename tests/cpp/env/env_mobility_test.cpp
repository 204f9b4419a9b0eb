// Moving users, users known roughly and the UAVs' separation
// (env_mobility.cpp): the mobility models' speeds and bounds, trajectories
// that do not depend on the actions, the observation error in the
// observation only, and separation never broken.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "env/env_test_config.hpp"
#include "uavrelay/env/env.hpp"

namespace uavrelay {
namespace {

using testing_env::Actions;
using testing_env::SmallConfig;
using testing_env::StepWith;

Config Moving(const std::string& model, double min_speed, double max_speed, double duration) {
  Config c = SmallConfig("raw");
  c.env.users.mobility = model;
  c.env.users.min_speed_m_s = min_speed;
  c.env.users.max_speed_m_s = max_speed;
  c.env.episode.step_duration_s = duration;
  c.env.episode.steps = 200;
  c.env.users.count = 8;
  return c;
}

double Horizontal(const Point3& a, const Point3& b) { return std::hypot(a.x - b.x, a.y - b.y); }

// Per-step displacements of every user over one episode of hovering.
std::vector<double> Displacements(Environment& env, std::uint64_t seed) {
  env.Reset(seed);
  std::vector<double> out;
  const std::vector<float> hover(env.action_size(), 0.0f);
  for (bool done = false; !done;) {
    const std::vector<Point3> before = env.scenario().users;
    done = StepWith(env, hover).truncated;
    const std::vector<Point3>& after = env.scenario().users;
    const double a = env.terrain().size_m();
    for (std::size_t j = 0; j < after.size(); ++j) {
      EXPECT_GE(after[j].x, 0.0);
      EXPECT_LE(after[j].x, a);
      EXPECT_GE(after[j].y, 0.0);
      EXPECT_LE(after[j].y, a);
      out.push_back(Horizontal(before[j], after[j]));
    }
  }
  return out;
}

double Mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s / v.size();
}

TEST(Mobility, RandomWaypointMovesAtItsSpeedsInsideTheArea) {
  // Legs of 1-2 m/s for 10 s: at most 20 m per step, and a straight leg
  // covers speed x 10 s (less only on a step that turns at a waypoint).
  Environment env(Moving("random_waypoint", 1.0, 2.0, 10.0));
  const std::vector<double> d = Displacements(env, 3);
  EXPECT_LE(*std::max_element(d.begin(), d.end()), 20.0 + 1e-9);
  EXPECT_GT(Mean(d), 0.9 * 10.0);
  EXPECT_LT(Mean(d), 2.0 * 10.0);
}

TEST(Mobility, RandomWaypointPausesAtWaypoints) {
  Config c = Moving("random_waypoint", 10.0, 10.0, 10.0);
  c.env.users.pause_s = 1000.0;  // long pauses: most steps are still
  Environment env(c);
  const std::vector<double> d = Displacements(env, 4);
  const auto still = std::count_if(d.begin(), d.end(), [](double x) { return x == 0.0; });
  EXPECT_GT(still, static_cast<long>(d.size() / 4));
  EXPECT_LE(*std::max_element(d.begin(), d.end()), 100.0 + 1e-9);
}

TEST(Mobility, GaussMarkovMeanSpeedIsTheDrawnMean) {
  // One-second steps: the displacement is the speed (no turn inside a
  // step); the stationary mean of the speed process is its mean speed,
  // uniform in [10, 20] m/s, so the mean over users and time is near 15.
  Config c = Moving("gauss_markov", 10.0, 20.0, 1.0);
  c.env.users.count = 40;
  c.env.area_m = 200000.0;  // wide: the border rarely turns anyone
  Environment env(c);
  const std::vector<double> d = Displacements(env, 5);
  EXPECT_NEAR(Mean(d), 15.0, 1.5);
  for (double x : d) EXPECT_LE(x, 20.0 + 8.0 * c.env.users.gauss_markov_speed_std_m_s);
}

TEST(Mobility, GaussMarkovStaysInsideTheArea) {
  Config c = Moving("gauss_markov", 15.0, 20.0, 25.0);  // vehicles: many border turns
  Environment env(c);
  const std::vector<double> d = Displacements(env, 6);
  EXPECT_GT(Mean(d), 0.0);
}

TEST(Mobility, TrajectoriesDoNotDependOnTheActions) {
  for (const std::string model : {"random_walk", "random_waypoint", "gauss_markov"}) {
    Config c = Moving(model, 5.0, 15.0, 10.0);
    c.env.users.speed_m_per_step = 80.0;
    c.env.episode.steps = 20;
    Environment hover(c), fly(c);
    hover.Reset(11);
    fly.Reset(11);
    const std::vector<float> zero(hover.action_size(), 0.0f);
    for (int t = 0; t < 20; ++t) {
      StepWith(hover, zero);
      StepWith(fly, Actions(fly.action_size(), t));
      for (std::size_t j = 0; j < hover.scenario().users.size(); ++j) {
        EXPECT_EQ(hover.scenario().users[j].x, fly.scenario().users[j].x) << model;
        EXPECT_EQ(hover.scenario().users[j].y, fly.scenario().users[j].y) << model;
      }
    }
  }
}

TEST(UserNoise, OnlyTheObservationSeesIt) {
  Config c = SmallConfig("raw");
  c.env.observation.vector = "relative";
  Config noisy = c;
  noisy.env.observation.user_noise_m = 400.0;
  Environment clean_env(c), noisy_env(noisy);
  clean_env.Reset(21);
  noisy_env.Reset(21);
  // Same users, BS, start and powers; only the observed positions differ.
  for (int t = 0; t < 5; ++t) {
    const Scenario& a = clean_env.scenario();
    const Scenario& b = noisy_env.scenario();
    double moved = 0.0;
    for (std::size_t j = 0; j < a.users.size(); ++j) {
      EXPECT_EQ(a.users[j].x, b.users[j].x);
      EXPECT_EQ(a.observed_users[j].x, a.users[j].x);
      moved += Horizontal(b.observed_users[j], b.users[j]);
    }
    EXPECT_GT(moved, 0.0);
    EXPECT_EQ(clean_env.info().power.user_power_dbm, noisy_env.info().power.user_power_dbm);
    EXPECT_EQ(clean_env.info().reward.total, noisy_env.info().reward.total);
    EXPECT_NE(clean_env.observation().vector, noisy_env.observation().vector);
    const std::vector<float> a_t = Actions(clean_env.action_size(), t);
    StepWith(clean_env, a_t);
    StepWith(noisy_env, a_t);
  }
}

TEST(UserNoise, PerEpisodeIsFixedAndPerStepRedraws) {
  for (const std::string redraw : {"per_episode", "per_step"}) {
    Config c = SmallConfig("raw");
    c.env.observation.user_noise_m = 300.0;
    c.env.observation.user_noise_redraw = redraw;
    Environment env(c);
    env.Reset(5);
    const std::vector<Point3> first = env.scenario().observed_users;
    StepWith(env, std::vector<float>(env.action_size(), 0.0f));
    const bool same = env.scenario().observed_users[0].x == first[0].x;
    EXPECT_EQ(same, redraw == "per_episode") << redraw;
    // The error's size: per axis a standard deviation of 300 m (clipped at
    // the border), so a few hundred metres, never kilometres on average.
    double sum = 0.0;
    for (std::size_t j = 0; j < first.size(); ++j) {
      sum += Horizontal(first[j], env.scenario().users[j]);
    }
    EXPECT_LT(sum / first.size(), 1500.0);
    // A seed gives the same error again.
    env.Reset(5);
    EXPECT_EQ(env.scenario().observed_users[0].x, first[0].x);
  }
}

TEST(UserNoise, CheckpointStateKeepsTheErrorStream) {
  Config c = SmallConfig("raw");
  c.env.observation.user_noise_m = 300.0;
  Environment a(c), b(c);
  a.Reset(8);
  for (int t = 0; t < c.env.episode.steps; ++t) StepWith(a, Actions(a.action_size(), t));
  b.LoadState(a.SaveState(), "test");
  a.Reset();
  b.Reset();
  EXPECT_EQ(a.scenario().observed_users[1].y, b.scenario().observed_users[1].y);
}

double Distance3(const Environment& env, const Point3& p, const Point3& q) {
  const Terrain& t = env.terrain();
  const double dz = (t.GroundAt(p.x, p.y) + p.z) - (t.GroundAt(q.x, q.y) + q.z);
  return std::sqrt((p.x - q.x) * (p.x - q.x) + (p.y - q.y) * (p.y - q.y) + dz * dz);
}

TEST(Separation, NeverBrokenAndHeldMovesPay) {
  for (const std::string start : {"above_bs", "random"}) {
    Config c = SmallConfig("raw");
    c.env.uavs.count = 3;
    c.env.uavs.start = start;
    c.env.uavs.min_separation_m = 600.0;
    c.env.episode.steps = 60;
    c.env.reward.separation_penalty = 2.0;
    Environment env(c);
    int held = 0;
    for (std::uint64_t seed = 0; seed < 4; ++seed) {
      env.Reset(seed);
      for (int t = 0; t < c.env.episode.steps; ++t) {
        // UAV 1 and 2 chase UAV 0: moves toward each other get held.
        std::vector<float> a(9, 0.0f);
        const Scenario& s = env.scenario();
        for (int u = 1; u < 3; ++u) {
          a[3 * u] = static_cast<float>(std::clamp((s.uavs[0].x - s.uavs[u].x) / 500.0, -1.0, 1.0));
          a[3 * u + 1] =
              static_cast<float>(std::clamp((s.uavs[0].y - s.uavs[u].y) / 500.0, -1.0, 1.0));
        }
        const auto r = StepWith(env, a);
        if (r.info.separation_blocked) {
          ++held;
          EXPECT_GE(r.info.reward.penalty, 2.0);
        }
        for (int u = 0; u < 3; ++u) {
          for (int v = u + 1; v < 3; ++v) {
            EXPECT_GE(Distance3(env, s.uavs[u], s.uavs[v]), 600.0) << start << " step " << t;
          }
        }
      }
    }
    EXPECT_GT(held, 0) << start;
  }
}

TEST(Separation, OffByDefault) {
  Config c = SmallConfig("raw");
  c.env.uavs.count = 2;
  Environment env(c);
  env.Reset(1);
  // The default start circle: 100 m around the BS, so 200 m apart.
  EXPECT_NEAR(Horizontal(env.scenario().uavs[0], env.scenario().uavs[1]), 200.0, 1e-6);
  const auto r = StepWith(env, {0.0f, 0.0f, 0.0f, -0.4f, 0.0f, 0.0f});
  EXPECT_FALSE(r.info.separation_blocked);
}

}  // namespace
}  // namespace uavrelay
