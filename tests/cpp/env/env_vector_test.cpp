// Environment (env.hpp, env_vector.cpp): the observation's vector part in
// the relative frame (env.observation.vector: relative), checked value by
// value against the scenario and info, and the absolute default unchanged.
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

Config Relative(int users, std::optional<int> min_count = std::nullopt) {
  Config c = SmallConfig("raw");
  c.env.users.count = users;
  c.env.users.min_count = min_count;
  c.env.observation.vector = "relative";
  return c;
}

double Scaled(const Config& c, double dbm) {
  const ObservationConfig& o = c.env.observation;
  return std::clamp((dbm - o.min_dbm) / (o.max_dbm - o.min_dbm), 0.0, 1.0);
}

void ExpectRelative(const Environment& env) {
  const Config& c = env.config();
  const Scenario& s = env.scenario();
  const std::vector<float>& v = env.observation().vector;
  const double a = c.env.area_m, zmax = c.env.uavs.max_height_m;
  const Point3& me = s.uavs[0];
  ASSERT_EQ(static_cast<int>(v.size()), env.vector_size());
  EXPECT_FLOAT_EQ(v[0], static_cast<float>((s.bs.x - me.x) / a));
  EXPECT_FLOAT_EQ(v[1], static_cast<float>((s.bs.y - me.y) / a));
  EXPECT_FLOAT_EQ(v[2], static_cast<float>(Scaled(c, env.info().power.backhaul_power_dbm[0])));
  EXPECT_FLOAT_EQ(v[3], static_cast<float>(me.x / a));
  EXPECT_FLOAT_EQ(v[4], static_cast<float>(me.y / a));
  EXPECT_FLOAT_EQ(v[5], static_cast<float>(me.z / zmax));
  const std::vector<double>& p = env.info().power.user_power_dbm;
  const std::size_t n = s.users.size();
  ASSERT_EQ(p.size(), n);
  std::vector<double> sorted = p;
  std::sort(sorted.begin(), sorted.end());
  const int first = 3 * (1 + env.num_uavs());
  for (int i = 0; i < c.env.users.count; ++i) {
    const float* slot = v.data() + first + 3 * i;
    // Which drawn user this slot holds: the one at its offset.
    bool found = false;
    for (std::size_t j = 0; j < n && !found; ++j) {
      found = slot[0] == static_cast<float>((s.users[j].x - me.x) / a) &&
              slot[1] == static_cast<float>((s.users[j].y - me.y) / a) &&
              slot[2] == static_cast<float>(Scaled(c, p[j]));
    }
    EXPECT_TRUE(found) << "user slot " << i;
    // Weakest first, cyclically over the drawn users.
    EXPECT_FLOAT_EQ(slot[2], static_cast<float>(Scaled(c, sorted[i % n]))) << "user slot " << i;
  }
}

TEST(RelativeVector, OffsetsFromTheRelayAndUsersWeakestFirst) {
  Environment env(Relative(6));
  env.Reset(std::uint64_t{5});
  ExpectRelative(env);
  const std::vector<float> action = {0.7f, -0.4f, 0.2f};
  for (int t = 0; t < 3; ++t) {
    env.Step(action.data(), 3);
    ExpectRelative(env);
  }
}

TEST(RelativeVector, FewerDrawnUsersFillTheSlotsCyclically) {
  Config c = Relative(7, 2);
  c.env.scenario.redraw = "per_episode";
  Environment env(c);
  bool fewer = false;
  for (std::uint64_t seed = 0; seed < 20 && !fewer; ++seed) {
    env.Reset(seed);
    ExpectRelative(env);
    fewer = env.scenario().users.size() < 7;
  }
  EXPECT_TRUE(fewer) << "no draw had fewer users than slots";
}

TEST(RelativeVector, AbsoluteDefaultIsUnchangedAndValuesAreChecked) {
  Config c = SmallConfig("raw");
  EXPECT_EQ(c.env.observation.vector, "absolute");
  Environment env(c);
  const Observation& o = env.Reset(std::uint64_t{2});
  const Scenario& s = env.scenario();
  EXPECT_FLOAT_EQ(o.vector[0], static_cast<float>(s.bs.x / c.env.area_m));
  EXPECT_FLOAT_EQ(o.vector[3], static_cast<float>(s.uavs[0].x / c.env.area_m));
  c.env.observation.vector = "egocentric";
  EXPECT_NE(MessageOf([&] { c.Validate(); }).find("env.observation.vector"), std::string::npos);
}

}  // namespace
}  // namespace uavrelay

namespace uavrelay {
namespace {

// env.observation.vector_history: previous frames after the current one,
// newest first; a reset fills them with its own frame.
TEST(RelativeVector, PerUavWritesTheFrameFromEveryUav) {
  Config c = Relative(5);
  c.env.uavs.count = 3;
  c.env.observation.vector = "relative_per_uav";
  Config first = c;
  first.env.observation.vector = "relative";
  Environment each(c), one(first);
  each.Reset(std::uint64_t{2});
  one.Reset(std::uint64_t{2});
  const int frame = 3 * (1 + 3 + 5);
  ASSERT_EQ(each.vector_size(), 3 * frame);
  const std::vector<float>& v = each.observation().vector;
  // UAV 0's frame is the relative vector.
  const std::vector<float>& r = one.observation().vector;
  EXPECT_EQ(std::vector<float>(v.begin(), v.begin() + frame), r);
  // UAV 2's frame: its backhaul, its own position, then UAVs 0 and 1 as
  // offsets from it, then the users in the same order, from it.
  const Scenario& s = each.scenario();
  const double a = c.env.area_m;
  const float* f = v.data() + 2 * frame;
  const Point3& me = s.uavs[2];
  EXPECT_FLOAT_EQ(f[0], static_cast<float>((s.bs.x - me.x) / a));
  EXPECT_FLOAT_EQ(f[2], static_cast<float>(Scaled(c, each.info().power.backhaul_power_dbm[2])));
  EXPECT_FLOAT_EQ(f[3], static_cast<float>(me.x / a));
  EXPECT_FLOAT_EQ(f[6], static_cast<float>((s.uavs[0].x - me.x) / a));
  EXPECT_FLOAT_EQ(f[10], static_cast<float>((s.uavs[1].y - me.y) / a));
  for (int i = 0; i < 5; ++i) {
    EXPECT_FLOAT_EQ(f[12 + 3 * i + 2], r[12 + 3 * i + 2]);  // the same users' powers
  }
}

TEST(VectorHistory, PreviousFramesFollowTheCurrentNewestFirst) {
  Config c = testing_env::SmallConfig("raw");
  c.env.observation.vector = "relative";
  Config plain_config = c;
  c.env.observation.vector_history = 2;
  Environment env(c), plain(plain_config);
  const int frame = plain.vector_size();
  ASSERT_EQ(env.vector_size(), 3 * frame);
  std::vector<std::vector<float>> frames;  // plain's vector after reset and each step
  frames.push_back(plain.Reset(std::uint64_t{4}).vector);
  const std::vector<float>& v0 = env.Reset(std::uint64_t{4}).vector;
  for (int h = 0; h < 3; ++h) {
    EXPECT_EQ(std::vector<float>(v0.begin() + h * frame, v0.begin() + (h + 1) * frame), frames[0]);
  }
  const std::vector<float> action = {0.5f, -0.3f, 0.4f};
  for (int t = 1; t <= 3; ++t) {
    frames.push_back(plain.Step(action.data(), 3).observation.vector);
    const std::vector<float>& v = env.Step(action.data(), 3).observation.vector;
    for (int h = 0; h < 3; ++h) {
      const std::vector<float>& want = frames[std::max(0, t - h)];
      EXPECT_EQ(std::vector<float>(v.begin() + h * frame, v.begin() + (h + 1) * frame), want)
          << "step " << t << " frame " << h;
    }
  }
  c.env.observation.vector_history = 17;
  EXPECT_NE(testing_env::MessageOf([&] { c.Validate(); }).find("env.observation.vector_history"),
            std::string::npos);
}

}  // namespace
}  // namespace uavrelay

namespace uavrelay {
namespace {

// env.observation.oracle_hint: one more slot ends each frame, the oracle's
// position for the users the observation shows.
Point3 HintFor(const Environment& env) {
  OracleOptions options;
  options.num_threads = 1;
  options.users = env.scenario().observed_users;
  return BestPosition(env, options).uavs[0];
}

TEST(OracleHint, RelativeSlotIsTheOracleForTheObservedUsers) {
  Config c = Relative(4);
  c.env.users.mobility = "random_waypoint";
  c.env.users.min_speed_m_s = 5.0;
  c.env.users.max_speed_m_s = 10.0;
  c.env.observation.user_noise_m = 300.0;
  c.env.observation.vector_history = 1;
  Config plain_config = c;
  c.env.observation.oracle_hint = true;
  Environment env(c), plain(plain_config);
  const int frame = plain.vector_size() / 2 + 3;
  ASSERT_EQ(env.vector_size(), plain.vector_size() + 6);
  env.Reset(std::uint64_t{3});
  plain.Reset(std::uint64_t{3});
  const std::vector<float> action = {0.6f, 0.2f, -0.5f};
  std::vector<float> previous;
  for (int t = 0; t < 3; ++t) {
    const std::vector<float>& v = env.observation().vector;
    const std::vector<float>& p = plain.observation().vector;
    // The plain frame, then the hint; the previous frame after it.
    EXPECT_EQ(std::vector<float>(v.begin(), v.begin() + frame - 3),
              std::vector<float>(p.begin(), p.begin() + frame - 3));
    const Point3 h = HintFor(env);
    const Point3& me = env.scenario().uavs[0];
    const double a = c.env.area_m, zmax = c.env.uavs.max_height_m;
    EXPECT_FLOAT_EQ(v[frame - 3], static_cast<float>(std::clamp((h.x - me.x) / a, -1.0, 1.0)));
    EXPECT_FLOAT_EQ(v[frame - 2], static_cast<float>(std::clamp((h.y - me.y) / a, -1.0, 1.0)));
    EXPECT_FLOAT_EQ(v[frame - 1], static_cast<float>(std::clamp((h.z - me.z) / zmax, -1.0, 1.0)));
    if (t > 0) EXPECT_EQ(std::vector<float>(v.begin() + frame, v.end()), previous);
    previous.assign(v.begin(), v.begin() + frame);
    env.Step(action.data(), 3);
    plain.Step(action.data(), 3);
  }
  // The noisy positions, not the true ones, are what the hint searched for.
  OracleOptions truth;
  truth.num_threads = 1;
  EXPECT_NE(BestPosition(env, truth).uavs[0].x, HintFor(env).x);
}

TEST(OracleHint, AbsoluteSlotAndOneUavOnly) {
  Config c = SmallConfig("raw");
  c.env.observation.oracle_hint = true;
  Environment env(c);
  const std::vector<float>& v = env.Reset(std::uint64_t{2}).vector;
  const Point3 h = HintFor(env);
  ASSERT_EQ(static_cast<int>(v.size()), 3 * (1 + 1 + c.env.users.count + 1));
  EXPECT_FLOAT_EQ(v[v.size() - 3], static_cast<float>(h.x / c.env.area_m));
  EXPECT_FLOAT_EQ(v[v.size() - 1], static_cast<float>(h.z / c.env.uavs.max_height_m));
  c.env.uavs.count = 2;
  const std::string message = MessageOf([&] { c.Validate(); });
  EXPECT_NE(message.find("env.observation.oracle_hint"), std::string::npos) << message;
  EXPECT_NE(message.find("got 2"), std::string::npos) << message;
}

}  // namespace
}  // namespace uavrelay
