// Reference policies (baselines.hpp): random, hover and the oracle flight.
#include "uavrelay/env/baselines.hpp"

#include <algorithm>
#include <random>
#include <stdexcept>

#include "random_bits.hpp"

namespace uavrelay {
namespace {

constexpr std::uint64_t kEvaluationStream = 104;  // trainer.hpp

using internal::Uniform01;

}  // namespace

const std::vector<std::string>& BaselinePolicies() {
  static const std::vector<std::string> kPolicies = {"random", "hover", "oracle_flight"};
  return kPolicies;
}

std::uint64_t EvaluationResetSeed(std::uint64_t run_seed, std::int64_t episode_index) {
  return DeriveSeed(run_seed, kEvaluationStream) + static_cast<std::uint64_t>(episode_index);
}

std::vector<float> OracleFlightAction(const Environment& env, const std::vector<Point3>& targets) {
  const std::vector<Point3>& uavs = env.scenario().uavs;
  if (targets.size() != uavs.size()) {
    throw std::invalid_argument("targets: must have one position per UAV (" +
                                std::to_string(uavs.size()) + "), got " +
                                std::to_string(targets.size()));
  }
  const MovementConfig& m = env.config().env.movement;
  std::vector<float> action(3 * uavs.size());
  for (std::size_t u = 0; u < uavs.size(); ++u) {
    const double d[3] = {(targets[u].x - uavs[u].x) / m.max_horizontal_m,
                         (targets[u].y - uavs[u].y) / m.max_horizontal_m,
                         (targets[u].z - uavs[u].z) / m.max_vertical_m};
    for (int k = 0; k < 3; ++k) {
      action[3 * u + k] = static_cast<float>(std::clamp(d[k], -1.0, 1.0));
    }
  }
  return action;
}

BaselineResult RunBaseline(Environment& env, const std::string& policy,
                           const BaselineOptions& options) {
  const auto& names = BaselinePolicies();
  if (std::find(names.begin(), names.end(), policy) == names.end()) {
    throw std::invalid_argument("policy: must be random, hover or oracle_flight, got \"" + policy +
                                "\"");
  }
  if (options.episodes < 1) {
    throw std::invalid_argument("episodes: must be >= 1, got " + std::to_string(options.episodes));
  }
  const auto run_seed = static_cast<std::uint64_t>(env.config().seed);
  std::mt19937_64 rng(DeriveSeed(options.random_seed, kEvaluationStream + 1));
  BaselineResult result;
  result.policy = policy;
  std::vector<float> action(env.action_size(), 0.0f);
  for (int i = 0; i < options.episodes; ++i) {
    BaselineEpisode e;
    e.seed = EvaluationResetSeed(run_seed, static_cast<std::int64_t>(options.seed_offset) + i);
    env.Reset(e.seed);
    std::vector<Point3> targets;
    if (policy == "oracle_flight") targets = BestPosition(env, options.oracle).uavs;
    int inside = 0;
    while (true) {
      if (policy == "random") {
        for (float& a : action) a = static_cast<float>(2.0 * Uniform01(rng) - 1.0);
      } else if (policy == "oracle_flight") {
        action = OracleFlightAction(env, targets);
      }
      const auto step = env.Step(action.data(), static_cast<int>(action.size()));
      ++e.steps;
      e.episode_return += step.reward;
      inside += step.info.out_of_bounds ? 0 : 1;
      if (step.terminated || step.truncated) {
        e.min_user_power_dbm = step.info.power.min_user_power_dbm;
        e.final_uavs = step.info.scenario.uavs;
        break;
      }
    }
    e.mean_r1 = static_cast<double>(inside) / e.steps;
    result.mean_return += e.episode_return / options.episodes;
    result.mean_min_user_power_dbm += e.min_user_power_dbm / options.episodes;
    result.episodes.push_back(std::move(e));
  }
  return result;
}

Baselines RunBaselines(Environment& env, const BaselineOptions& options) {
  const Environment::PlainMoves plain(env);  // moves, not corrections of a hint
  Baselines b;
  b.random = RunBaseline(env, "random", options);
  b.hover = RunBaseline(env, "hover", options);
  b.oracle_flight = RunBaseline(env, "oracle_flight", options);
  const OracleResult best = BestPosition(env, options.oracle);
  b.oracle_uavs = best.uavs;
  b.oracle_min_user_power_dbm = best.power.min_user_power_dbm;
  return b;
}

}  // namespace uavrelay
