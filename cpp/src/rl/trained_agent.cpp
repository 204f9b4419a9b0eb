// A trained agent from a checkpoint, and its evaluation (trained_agent.hpp).
#include "uavrelay/rl/trained_agent.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "uavrelay/env/baselines.hpp"
#include "uavrelay/error.hpp"
#include "uavrelay/rl/checkpoint.hpp"

namespace uavrelay::rl {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

std::uint64_t EvaluationSeed(std::uint64_t run_seed, std::int64_t episode_index) {
  return EvaluationResetSeed(run_seed, episode_index);
}

struct TrainedAgent::Impl {
  std::string source;
  Config config;
  std::string algorithm;
  std::uint64_t seed = 0;
  std::int64_t episodes = 0;
  AgentOptions options;
  ObservationShape shape;
  std::string env_state;
  std::unique_ptr<Td3Agent> agent;
};

TrainedAgent::TrainedAgent() : impl_(std::make_unique<Impl>()) {}
TrainedAgent::~TrainedAgent() = default;
TrainedAgent::TrainedAgent(TrainedAgent&&) noexcept = default;
TrainedAgent& TrainedAgent::operator=(TrainedAgent&&) noexcept = default;

TrainedAgent TrainedAgent::Load(const std::string& run_folder_or_checkpoint) {
  const std::string path = ResolveCheckpointPath(run_folder_or_checkpoint);
  Checkpoint c = LoadCheckpointFile(path);
  TrainedAgent t;
  Impl& m = *t.impl_;
  m.source = path;
  try {
    m.config = ConfigFromYaml(c.config_yaml, path + " (configuration)");
  } catch (const std::invalid_argument& e) {
    throw Error(path + ": the stored configuration is not valid here: " + e.what());
  }
  m.algorithm = c.algorithm;
  m.seed = c.seed;
  m.episodes = c.episodes_done;
  m.shape = c.shape;
  m.env_state = std::move(c.env_state);
  const auto it = m.config.extra_sections.find("agent");
  try {
    m.options =
        AgentOptionsFromYaml(it == m.config.extra_sections.end() ? "" : it->second, c.algorithm);
  } catch (const std::invalid_argument& e) {
    throw Error(path + ": the stored agent options are not valid here: " + e.what());
  }
  m.agent = std::make_unique<Td3Agent>(m.options, m.shape);
  m.agent->Load(c.agent_state);
  return t;
}

const Config& TrainedAgent::config() const { return impl_->config; }
const AgentOptions& TrainedAgent::agent_options() const { return impl_->options; }
const std::string& TrainedAgent::algorithm() const { return impl_->algorithm; }
std::uint64_t TrainedAgent::seed() const { return impl_->seed; }
std::int64_t TrainedAgent::episodes_trained() const { return impl_->episodes; }
const std::string& TrainedAgent::source() const { return impl_->source; }
const ObservationShape& TrainedAgent::shape() const { return impl_->shape; }
Td3Agent& TrainedAgent::agent() { return *impl_->agent; }

std::vector<float> TrainedAgent::Act(const float* map, int map_rows, int map_cols,
                                     const float* vector, int vector_size, bool explore,
                                     std::mt19937_64& rng) {
  const ObservationShape& s = impl_->shape;
  if (map_rows != s.map_rows || map_cols != s.map_cols) {
    throw std::invalid_argument("observation map: must have shape (" + std::to_string(s.map_rows) +
                                ", " + std::to_string(s.map_cols) + ") as in training, got (" +
                                std::to_string(map_rows) + ", " + std::to_string(map_cols) + ")");
  }
  if (vector_size != s.vector_size) {
    throw std::invalid_argument("observation vector: must have " + std::to_string(s.vector_size) +
                                " values as in training, got " + std::to_string(vector_size));
  }
  for (int i = 0; i < map_rows * map_cols; ++i) {
    if (!std::isfinite(map[i])) {
      throw std::invalid_argument("observation map[" + std::to_string(i) +
                                  "]: must be finite, got " + FormatValue(map[i]));
    }
  }
  for (int i = 0; i < vector_size; ++i) {
    if (!std::isfinite(vector[i])) {
      throw std::invalid_argument("observation vector[" + std::to_string(i) +
                                  "]: must be finite, got " + FormatValue(vector[i]));
    }
  }
  return impl_->agent->Act(map, vector, explore, rng);
}

std::vector<float> TrainedAgent::Act(const Observation& o, bool explore, std::mt19937_64& rng) {
  return Act(o.map.data(), static_cast<int>(o.map.rows()), static_cast<int>(o.map.cols()),
             o.vector.data(), static_cast<int>(o.vector.size()), explore, rng);
}

std::unique_ptr<Environment> TrainedAgent::MakeEnvironment() const {
  auto env = std::make_unique<Environment>(impl_->config);
  env->LoadState(impl_->env_state, impl_->source);
  return env;
}

EvaluationResult Evaluate(TrainedAgent& agent, const EvaluationOptions& options) {
  if (options.episodes < 1) {
    throw std::invalid_argument("episodes: must be >= 1, got " + std::to_string(options.episodes));
  }
  std::unique_ptr<Environment> env = agent.MakeEnvironment();
  const RewardConfig& reward = env->config().env.reward;
  std::mt19937_64 rng(DeriveSeed(agent.seed(), 105));
  EvaluationResult result;
  double fraction_sum = 0.0, gap_sum = 0.0;
  int fraction_n = 0;
  for (int i = 0; i < options.episodes; ++i) {
    EvaluationEpisode e;
    e.seed = EvaluationSeed(agent.seed(), static_cast<std::int64_t>(options.seed_offset) + i);
    const Observation* obs = &env->Reset(e.seed);
    while (true) {
      const std::vector<float> a = agent.Act(*obs, options.explore, rng);
      const auto step = env->Step(a.data(), static_cast<int>(a.size()));
      ++e.steps;
      e.episode_return += step.reward;
      obs = &step.observation;
      if (step.terminated || step.truncated) {
        e.min_user_power_dbm = step.info.power.min_user_power_dbm;
        e.mean_user_power_dbm = step.info.power.mean_user_power_dbm;
        e.coverage = step.info.coverage.covered_fraction;
        e.final_uavs = step.info.scenario.uavs;
        e.final_hover_reward = reward.c1 * InBoundsR1(reward) + reward.c3 * step.info.power.r3 -
                               step.info.reward.penalty;
        break;
      }
    }
    e.mean_reward = e.episode_return / e.steps;
    e.oracle_hover_reward = e.oracle_fraction = kNaN;
    e.oracle_min_user_power_dbm = e.min_power_gap_db = kNaN;
    if (options.oracle) {
      OracleOptions by_reward = options.oracle_options;
      by_reward.objective = "r3";
      const OracleResult best = BestPosition(*env, by_reward);
      e.oracle_hover_reward = best.hover_reward;
      e.oracle_uavs = best.uavs;
      if (best.hover_reward > 0) {
        e.oracle_fraction = e.final_hover_reward / best.hover_reward;
        fraction_sum += e.oracle_fraction;
        ++fraction_n;
      }
      OracleOptions by_power = options.oracle_options;
      by_power.objective = "min_power";
      const OracleResult strongest = BestPosition(*env, by_power);
      e.oracle_min_user_power_dbm = strongest.power.min_user_power_dbm;
      e.min_power_gap_db = e.oracle_min_user_power_dbm - e.min_user_power_dbm;
      gap_sum += e.min_power_gap_db;
    }
    result.mean_return += e.episode_return / options.episodes;
    result.episodes.push_back(std::move(e));
  }
  result.mean_oracle_fraction = fraction_n ? fraction_sum / fraction_n : kNaN;
  result.mean_min_power_gap_db = options.oracle ? gap_sum / options.episodes : kNaN;
  result.oracle_flight_fraction = kNaN;
  if (options.baselines) {
    std::unique_ptr<Environment> reference = agent.MakeEnvironment();
    BaselineOptions b;
    b.episodes = options.episodes;
    b.seed_offset = options.seed_offset;
    b.random_seed = agent.seed();
    b.oracle = options.oracle_options;
    b.oracle.objective = "min_power";
    result.baselines = RunBaselines(*reference, b);
    const double flight = result.baselines.oracle_flight.mean_return;
    if (flight > 0.0) result.oracle_flight_fraction = result.mean_return / flight;
  }
  return result;
}

}  // namespace uavrelay::rl
