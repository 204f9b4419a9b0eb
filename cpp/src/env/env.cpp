// Environment (env.hpp): construction, Reset, Step and the observation.
// The scenario draws live in env_scenario.cpp, the power and reward terms in
// env_reward.cpp.
#include "uavrelay/env/env.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "uavrelay/error.hpp"
#include "uavrelay/io/byte_stream.hpp"

namespace uavrelay {
namespace {

// Streams of DeriveSeed (stable: changing them changes every trajectory).
constexpr std::uint64_t kScenarioStream = 1;
constexpr std::uint64_t kEpisodeStream = 2;
// The layout streams of the splits (env.scenario.split), per run and per
// episode; train and heldout never share one, and neither is a stream of
// split "none".
constexpr std::uint64_t kTrainRunLayoutStream = 5;
constexpr std::uint64_t kHeldoutRunLayoutStream = 6;
constexpr std::uint64_t kTrainEpisodeLayoutStream = 7;
constexpr std::uint64_t kHeldoutEpisodeLayoutStream = 8;
// The observation's error on the users' positions (env_mobility.cpp).
constexpr std::uint64_t kUserNoiseStream = 9;

bool HasUserNoise(const Config& c) { return c.env.observation.user_noise_m > 0.0; }

bool HasSplit(const Config& c) { return c.env.scenario.split != "none"; }
std::uint64_t RunLayoutStream(const Config& c) {
  if (!HasSplit(c)) return kScenarioStream;
  return c.env.scenario.split == "train" ? kTrainRunLayoutStream : kHeldoutRunLayoutStream;
}
std::uint64_t EpisodeLayoutStream(const Config& c) {
  return c.env.scenario.split == "train" ? kTrainEpisodeLayoutStream : kHeldoutEpisodeLayoutStream;
}

double Clamp(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }

// The action that moves `offset` metres along an axis at full speed `max`
// per step (env.action.base): the tracking baseline's move, in [-1, 1].
double BaseMove(double offset, double max) {
  return max > 0.0 ? Clamp(offset / max, -1.0, 1.0) : 0.0;
}

}  // namespace

Environment::Environment(const Config& config)
    : Environment(config, static_cast<std::uint64_t>(config.seed)) {}

Environment::Environment(const Config& config, std::uint64_t warmup_seed) : config_(config) {
  config_.Validate();
  const EnvConfig& env = config_.env;
  const std::string& mode = env.observation.mode;
  if (mode != "raw" && mode != "pca" && mode != "pca_stack") {
    throw std::invalid_argument("env.observation.mode: must be raw, pca or pca_stack, got \"" +
                                mode + "\"");
  }
  if (mode != "raw" && env.pca.warmup_maps < 1) {
    throw std::invalid_argument("env.pca.warmup_maps: must be >= 1 for observation mode " + mode +
                                " (the compressor's shape comes from the warm-up), got " +
                                std::to_string(env.pca.warmup_maps));
  }
  if (!(env.observation.max_dbm > env.observation.min_dbm)) {
    throw std::invalid_argument("env.observation.max_dbm: must be > env.observation.min_dbm (" +
                                FormatValue(env.observation.min_dbm) + "), got " +
                                FormatValue(env.observation.max_dbm));
  }
  num_uavs_ = env.uavs.count;
  BuildTerrain();
  area_m_ = terrain_->size_m();
  radio_ = ToRadioModel(env.radio);
  radio_.Validate();
  log10_carrier_ = std::log10(radio_.carrier_hz);
  wavelength_m_ = radio_.wavelength_m();
  coverage_options_.tx_power_dbm = env.uavs.power_dbm;
  coverage_options_.rx_height_m = env.users.height_m;
  coverage_options_.link = Link::kUav;
  coverage_options_.num_threads = 1;  // VectorEnvironment parallelises

  const auto seed = static_cast<std::uint64_t>(config_.seed);
  scenario_rng_.seed(DeriveSeed(seed, RunLayoutStream(config_)));
  episode_rng_.seed(DeriveSeed(seed, kEpisodeStream));
  if (HasSplit(config_)) layout_rng_.seed(DeriveSeed(seed, EpisodeLayoutStream(config_)));
  noise_rng_.seed(DeriveSeed(seed, kUserNoiseStream));
  // The per-run scenario; per_episode redraws it at every Reset, but one is
  // drawn here too so that scenario() is valid before the first Reset.
  DrawScenario(scenario_rng_);
  run_scenario_ = scenario_;
  PlaceUavs(scenario_rng_);
  scenario_.observed_users = scenario_.users;

  const int g = terrain_->cells();
  map_dbm_.assign(static_cast<std::size_t>(g) * g, 0.0f);
  scratch_.distances_m.reserve(2 * g + 2);
  scratch_.heights_m.reserve(2 * g + 2);
  previous_uavs_.resize(num_uavs_);
  distance_before_.resize(num_uavs_);
  DrawHintSamples();
  info_.power.user_power_dbm.resize(scenario_.users.size());
  info_.power.user_server.resize(scenario_.users.size());
  info_.power.backhaul_power_dbm.resize(num_uavs_);

  const int channels = map_channels();
  if (!plain_map()) channel_maps_.assign(static_cast<std::size_t>(channels) * g * g, 0.0f);
  if (mode != "raw") {
    compressor_ = std::make_unique<MapCompressor>(g, ToCompressorOptions(env.pca));
    WarmUpCompressor(warmup_seed);
  }
  const auto [rows, cols] = map_shape();
  obs_.map.setZero(rows, cols);
  obs_.vector.assign(vector_size(), 0.0f);
  info_.scenario = scenario_;
}

Environment::~Environment() = default;
Environment::Environment(Environment&&) noexcept = default;

std::pair<int, int> Environment::map_shape() const {
  const std::string& mode = config_.env.observation.mode;
  if (mode == "pca") return compressor_->image_shape();
  if (mode == "pca_stack") return compressor_->stack_shape();
  const int g = terrain_->cells();
  const int side = config_.env.observation.centered ? 2 * g - 1 : g;
  return {map_channels() * side, side};
}

int Environment::map_channels() const {
  const ObservationConfig& o = config_.env.observation;
  return o.mode == "raw" ? static_cast<int>(o.channels.size()) : 1;
}

int Environment::vector_size() const {
  const int frames = config_.env.observation.vector == "relative_per_uav" ? num_uavs_ : 1;
  const int hint = config_.env.observation.oracle_hint ? 1 : 0;
  return 3 * (1 + num_uavs_ + config_.env.users.count + hint) * frames *
         (1 + config_.env.observation.vector_history);
}

const Observation& Environment::Reset(std::optional<std::uint64_t> seed) {
  return StartEpisode(seed, nullptr);
}

const Observation& Environment::Reset(std::optional<std::uint64_t> seed,
                                      const std::vector<Point3>& start) {
  if (static_cast<int>(start.size()) != num_uavs_) {
    throw std::invalid_argument("start: must have " + std::to_string(num_uavs_) +
                                " point(s) (one per UAV), got " + std::to_string(start.size()));
  }
  const UavsConfig& uavs = config_.env.uavs;
  for (std::size_t u = 0; u < start.size(); ++u) {
    const std::string name = "start[" + std::to_string(u) + "]";
    const auto require = [&](const char* axis, double v, double lo, double hi) {
      if (!(v >= lo && v <= hi)) {
        throw std::invalid_argument(name + "." + axis + ": must be in [" + FormatValue(lo) + ", " +
                                    FormatValue(hi) + "], got " + FormatValue(v));
      }
    };
    require("x", start[u].x, 0.0, area_m_);
    require("y", start[u].y, 0.0, area_m_);
    require("z", start[u].z, uavs.min_height_m, uavs.max_height_m);
  }
  return StartEpisode(seed, &start);
}

const Observation& Environment::StartEpisode(std::optional<std::uint64_t> seed,
                                             const std::vector<Point3>* start) {
  if (seed) episode_rng_.seed(DeriveSeed(*seed, kEpisodeStream));
  if (seed && HasSplit(config_)) layout_rng_.seed(DeriveSeed(*seed, EpisodeLayoutStream(config_)));
  if (seed) noise_rng_.seed(DeriveSeed(*seed, kUserNoiseStream));
  if (config_.env.scenario.redraw == "per_episode") {
    DrawScenario(HasSplit(config_) ? layout_rng_ : episode_rng_);
  } else {
    scenario_.bs = run_scenario_.bs;
    scenario_.users = run_scenario_.users;  // undoes the users' random walk
  }
  PlaceUavs(episode_rng_);  // drawn even under `start`, so the stream advances alike
  if (start) scenario_.uavs = *start;
  StartMotion();  // after the UAVs, so that their draws are those of static users
  step_ = 0;
  needs_reset_ = false;
  episode_ended_ = false;
  UpdateCoverage();
  info_.step = 0;
  info_.reward = RewardTerms{};
  info_.out_of_bounds = false;
  info_.separation_blocked = false;
  info_.scenario = scenario_;
  if (compressor_) compressor_->ResetHistory();
  Observe();
  return obs_;
}

void Environment::RequireAction(const float* action, int size) const {
  if (needs_reset_) {
    if (episode_ended_) {
      throw std::logic_error("Environment.step: the episode has ended (truncated after " +
                             std::to_string(step_) + " steps); call reset()");
    }
    throw std::logic_error("Environment.step: call reset() first");
  }
  if (size != action_size()) {
    throw std::invalid_argument("action: must have " + std::to_string(action_size()) +
                                " values (3 per UAV), got " + std::to_string(size));
  }
  if (action == nullptr) {
    throw std::invalid_argument("action: null pointer with " + std::to_string(size) + " values");
  }
  for (int k = 0; k < size; ++k) {
    if (!std::isfinite(action[k])) {
      throw std::invalid_argument("action[" + std::to_string(k) + "]: must be finite, got " +
                                  FormatValue(action[k]));
    }
  }
}

void Environment::set_action_base(const std::string& base) {
  Config c = config_;
  c.env.action.base = base;
  c.Validate();  // the value, and the hint "oracle_hint" needs
  config_.env.action.base = base;
}

Environment::PlainMoves::PlainMoves(Environment& env)
    : env_(env), base_(env.config_.env.action.base) {
  env_.config_.env.action.base = "none";  // always valid
}

Environment::PlainMoves::~PlainMoves() { env_.config_.env.action.base = base_; }

Environment::StepResult Environment::Step(const float* action, int size) {
  RequireAction(action, size);  // nothing changes before this passes
  const EnvConfig& env = config_.env;
  MoveUsers();

  bool out_of_bounds = false;
  double overshoot = 0.0;  // fraction of the axis's max step
  const double zmin = env.uavs.min_height_m, zmax = env.uavs.max_height_m;
  for (int u = 0; u < num_uavs_; ++u) {
    Point3& p = scenario_.uavs[u];
    previous_uavs_[u] = p;
    double ax = Clamp(action[3 * u], -1.0, 1.0);
    double ay = Clamp(action[3 * u + 1], -1.0, 1.0);
    double az = Clamp(action[3 * u + 2], -1.0, 1.0);
    if (env.action.base == "oracle_hint") {  // one UAV (config validation)
      const double k = env.action.residual_scale;
      ax = Clamp(k * ax + BaseMove(hint_.x - p.x, env.movement.max_horizontal_m), -1.0, 1.0);
      ay = Clamp(k * ay + BaseMove(hint_.y - p.y, env.movement.max_horizontal_m), -1.0, 1.0);
      az = Clamp(k * az + BaseMove(hint_.z - p.z, env.movement.max_vertical_m), -1.0, 1.0);
    }
    const double x = p.x + ax * env.movement.max_horizontal_m;
    const double y = p.y + ay * env.movement.max_horizontal_m;
    const double z = p.z + az * env.movement.max_vertical_m;
    if (x < 0.0 || x > area_m_ || y < 0.0 || y > area_m_ || z < zmin || z > zmax) {
      out_of_bounds = true;
      const double h = env.movement.max_horizontal_m;
      const double v = env.movement.max_vertical_m;
      const double past_x = std::fmax(-x, x - area_m_);
      const double past_y = std::fmax(-y, y - area_m_);
      const double past_z = std::fmax(zmin - z, z - zmax);
      // A move of 0 m per step cannot overshoot; guard the division anyway.
      if (h > 0.0) overshoot = std::fmax(overshoot, std::fmax(past_x, past_y) / h);
      if (v > 0.0) overshoot = std::fmax(overshoot, past_z / v);
    }
    // Distances before the move, to the users' current positions, so that
    // the sign of r2 reflects the UAV's own motion.
    distance_before_[u] = MeanUserDistance(p);
    p = {Clamp(x, 0.0, area_m_), Clamp(y, 0.0, area_m_), Clamp(z, zmin, zmax)};
  }
  const bool held = HoldSeparated();

  UpdateCoverage();
  ++step_;
  info_.step = step_;
  info_.out_of_bounds = out_of_bounds;
  info_.separation_blocked = held;
  info_.reward = ScoreStep(out_of_bounds, overshoot);
  if (held) {
    info_.reward.penalty += env.reward.separation_penalty;
    info_.reward.total -= env.reward.separation_penalty;
  }
  info_.scenario.bs = scenario_.bs;
  info_.scenario.users = scenario_.users;  // same sizes: no allocation
  info_.scenario.uavs = scenario_.uavs;
  info_.scenario.observed_users = scenario_.observed_users;

  if (compressor_ && env.pca.fit_while_acting) {
    // Before Push, so that a partial fit here (which recompresses the
    // history) also compresses the current map with the new basis.
    compressor_->Observe(
        Eigen::Map<const RowMatrixXf>(map_dbm_.data(), terrain_->cells(), terrain_->cells()));
  }
  Observe();
  const bool truncated = step_ >= env.episode.steps;
  if (truncated) {
    needs_reset_ = true;
    episode_ended_ = true;
  }
  return StepResult{obs_, info_.reward.total, /*terminated=*/false, truncated, info_};
}

void Environment::UpdateCoverage() {
  map_dbm_ = CoverageMap(*terrain_, radio_, scenario_.uavs, coverage_options_);
  EvaluatePowerInto(scenario_.uavs, &scratch_, &info_.power);
  info_.coverage = SummarizeCoverage(map_dbm_, config_.env.observation.coverage_threshold_dbm);
}

void Environment::Observe() {
  const ObservationConfig& o = config_.env.observation;
  const int g = terrain_->cells();
  const Eigen::Map<const RowMatrixXf> map(map_dbm_.data(), g, g);
  const float scale = static_cast<float>(1.0 / (o.max_dbm - o.min_dbm));
  if (o.mode == "raw" && !plain_map()) {
    RenderChannels();
  } else if (o.mode == "raw") {
    const float lo = static_cast<float>(o.min_dbm);
    obs_.map = ((map.array() - lo) * scale).cwiseMax(0.0f).cwiseMin(1.0f);
  } else if (o.mode == "pca") {
    obs_.map = compressor_->Compress(map) * scale;
  } else {
    obs_.map = compressor_->Push(map) * scale;
  }

  ObserveVector();
}

// ---- checkpoint state -------------------------------------------------------

namespace {
constexpr char kEnvStateMagic[8] = {'U', 'A', 'V', 'R', 'E', 'N', 'V', '1'};
constexpr std::uint32_t kEnvStateVersion = 1;
// What an environment state depends on: the seed and the env section (the
// agents' and trainer's sections do not change the environment).
std::string EnvironmentIdentity(const Config& config) {
  Config c = config;
  c.extra_sections.clear();
  return ConfigToYaml(c);
}

}  // namespace

std::string Environment::SaveState() const {
  if (!needs_reset_) {
    throw std::logic_error(
        "Environment.save_state: only at an episode boundary (after the last "
        "step, before reset)");
  }
  ByteWriter out(kEnvStateMagic, kEnvStateVersion);
  out.Str(EnvironmentIdentity(config_));
  std::ostringstream rng;
  rng << episode_rng_;
  out.Str(rng.str());
  if (HasSplit(config_)) {  // the split's layout stream (the config says whether)
    std::ostringstream layout;
    layout << layout_rng_;
    out.Str(layout.str());
  }
  if (HasUserNoise(config_)) {  // the observation error's stream (likewise)
    std::ostringstream noise;
    noise << noise_rng_;
    out.Str(noise.str());
  }
  out.U32(compressor_ ? 1 : 0);
  if (compressor_) compressor_->WriteState(out);  // last: checks the end
  return out.Finish();
}

void Environment::LoadState(const std::string& bytes, const std::string& source) {
  ByteReader in(bytes, kEnvStateMagic, kEnvStateVersion, source);
  if (in.Str("config") != EnvironmentIdentity(config_)) {
    in.Fail("the environment state was written for another configuration");
  }
  std::istringstream rng(in.Str("episode stream"));
  std::mt19937_64 episode;
  rng >> episode;
  if (rng.fail()) in.Fail("bad episode random state");
  std::mt19937_64 layout_stream;
  if (HasSplit(config_)) {
    std::istringstream layout(in.Str("layout stream"));
    layout >> layout_stream;
    if (layout.fail()) in.Fail("bad layout random state");
  }
  std::mt19937_64 noise_stream;
  if (HasUserNoise(config_)) {
    std::istringstream noise(in.Str("user noise stream"));
    noise >> noise_stream;
    if (noise.fail()) in.Fail("bad user noise random state");
  }
  const bool has_compressor = in.U32("compressor") != 0;
  if (has_compressor != (compressor_ != nullptr)) {
    in.Fail("compressor presence differs from this configuration");
  }
  if (compressor_) {
    MapCompressor loaded = MapCompressor::ReadState(in);
    if (loaded.image_shape() != compressor_->image_shape()) {
      in.Fail("compressor image shape differs from this environment's");
    }
    *compressor_ = std::move(loaded);
  } else {
    in.ExpectEnd();
  }
  episode_rng_ = episode;
  if (HasSplit(config_)) layout_rng_ = layout_stream;
  if (HasUserNoise(config_)) noise_rng_ = noise_stream;
  needs_reset_ = true;
  episode_ended_ = true;
  step_ = 0;
}

}  // namespace uavrelay
