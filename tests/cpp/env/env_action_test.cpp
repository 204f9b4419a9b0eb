// Environment (env.hpp, env.cpp Step): env.action.base "oracle_hint", the
// action as a correction of the full-speed move toward the oracle's hint.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "env/env_test_config.hpp"
#include "uavrelay/env/baselines.hpp"
#include "uavrelay/env/env.hpp"
#include "uavrelay/env/oracle.hpp"

namespace uavrelay {
namespace {

using testing_env::MessageOf;
using testing_env::SmallConfig;

Config Residual() {
  Config c = SmallConfig("raw");
  c.env.observation.vector = "relative";
  c.env.observation.oracle_hint = true;
  c.env.action.base = "oracle_hint";
  c.env.users.mobility = "random_waypoint";
  c.env.users.min_speed_m_s = 5.0;
  c.env.users.max_speed_m_s = 10.0;
  return c;
}

Point3 HintFor(const Environment& env) {
  OracleOptions options;
  options.num_threads = 1;
  options.users = env.scenario().observed_users;
  return BestPosition(env, options).uavs[0];
}

// Where one UAV at p ends after the per-axis action a, times
// env.action.residual_scale, added to the move toward `hint`.
Point3 Expected(const Config& c, const Point3& p, const Point3& hint, const float* a) {
  const double h = c.env.movement.max_horizontal_m, v = c.env.movement.max_vertical_m;
  const double k = c.env.action.residual_scale;
  const auto axis = [k](double action, double offset, double max) {
    return std::clamp(k * action + std::clamp(offset / max, -1.0, 1.0), -1.0, 1.0) * max;
  };
  Point3 q{p.x + axis(a[0], hint.x - p.x, h), p.y + axis(a[1], hint.y - p.y, h),
           p.z + axis(a[2], hint.z - p.z, v)};
  q.x = std::clamp(q.x, 0.0, c.env.area_m);
  q.y = std::clamp(q.y, 0.0, c.env.area_m);
  q.z = std::clamp(q.z, c.env.uavs.min_height_m, c.env.uavs.max_height_m);
  return q;
}

// Steps an environment of config c with zero and nonzero corrections and
// checks every position against Expected.
void FlyCorrections(const Config& c) {
  Environment env(c);
  env.Reset(std::uint64_t{4});
  const std::vector<std::vector<float>> actions = {
      {0.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.0f}, {0.3f, -0.8f, 0.5f}, {-1.0f, 1.0f, -1.0f}};
  for (const std::vector<float>& a : actions) {
    const Point3 hint = HintFor(env);  // for the users the last observation showed
    const Point3 want = Expected(c, env.scenario().uavs[0], hint, a.data());
    env.Step(a.data(), 3);
    const Point3& got = env.scenario().uavs[0];
    EXPECT_NEAR(got.x, want.x, 1e-9);
    EXPECT_NEAR(got.y, want.y, 1e-9);
    EXPECT_NEAR(got.z, want.z, 1e-9);
  }
}

TEST(ActionBase, ZeroTracksTheHintAndAnActionCorrectsIt) {
  for (const double scale : {1.0, 0.25}) {
    Config c = Residual();
    c.env.action.residual_scale = scale;
    SCOPED_TRACE(scale);
    FlyCorrections(c);
  }
}

TEST(ActionBase, ZeroHoversWithoutTheBase) {
  Config plain = Residual();
  plain.env.action.base = "none";
  Environment hover(plain);
  hover.Reset(std::uint64_t{4});
  const Point3 start = hover.scenario().uavs[0];
  const std::vector<float> zero = {0.0f, 0.0f, 0.0f};
  hover.Step(zero.data(), 3);
  EXPECT_EQ(hover.scenario().uavs[0].x, start.x);
}

TEST(ActionBase, ValuesAndTheHintItNeedsAreChecked) {
  Config c = Residual();
  c.env.observation.oracle_hint = false;
  std::string message = MessageOf([&] { c.Validate(); });
  EXPECT_NE(message.find("env.action.base: 'oracle_hint' needs env.observation.oracle_hint"),
            std::string::npos)
      << message;
  c.env.action.base = "tracking";
  message = MessageOf([&] { c.Validate(); });
  EXPECT_NE(message.find("env.action.base"), std::string::npos) << message;
  EXPECT_NE(message.find("tracking"), std::string::npos) << message;
  c = Residual();
  c.env.action.residual_scale = 1.5;
  message = MessageOf([&] { c.Validate(); });
  EXPECT_NE(message.find("env.action.residual_scale"), std::string::npos) << message;
  c.env.action.residual_scale = 0.5;
  c.env.action.base = "none";
  message = MessageOf([&] { c.Validate(); });
  EXPECT_NE(message.find("env.action.residual_scale"), std::string::npos) << message;
  EXPECT_NE(message.find("base none"), std::string::npos) << message;
}

TEST(ActionBase, BaselinesFlyMovesAndGiveTheBaseBack) {
  Config plain_config = Residual();
  plain_config.env.action.base = "none";
  Environment residual(Residual()), plain(plain_config);
  BaselineOptions options;
  options.episodes = 2;
  const Baselines a = RunBaselines(residual, options);
  const Baselines b = RunBaselines(plain, options);
  EXPECT_EQ(a.hover.mean_return, b.hover.mean_return);  // hovering, not tracking
  EXPECT_EQ(a.oracle_flight.mean_return, b.oracle_flight.mean_return);
  EXPECT_EQ(a.random.mean_return, b.random.mean_return);
  EXPECT_EQ(residual.config().env.action.base, "oracle_hint");
  EXPECT_NE(MessageOf([&] { residual.set_action_base("tracking"); }).find("env.action.base"),
            std::string::npos);
  EXPECT_EQ(residual.config().env.action.base, "oracle_hint");
}

}  // namespace
}  // namespace uavrelay
