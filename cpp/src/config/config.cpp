// Validation of the typed configuration (the one place its rules live),
// comparison, file loading and the conversions the environment uses. YAML
// parsing is in config_yaml.cpp, emission in config_emit.cpp; the rules are
// listed in docs/config.md.
#include "uavrelay/config/config.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "config/config_fields.hpp"
#include "uavrelay/config/agent_options.hpp"
#include "uavrelay/config/train_options.hpp"
#include "uavrelay/error.hpp"

namespace uavrelay {
namespace {

using config_internal::ForEachField;
using config_internal::NullableString;

// Bounds of ours (the paper gives none): they keep every derived quantity
// finite and catch unit mistakes.
constexpr double kMaxAreaM = 1.0e6;    // 1000 km
constexpr int kMaxCells = 4096;        // MapCompressor's limit
constexpr double kMaxHeightM = 1.0e4;  // antenna heights AGL
constexpr double kMaxReliefM = 1.0e4;
constexpr double kMaxDistanceM = 1.0e7;
constexpr double kMaxAbsDb = 1000.0;  // powers and losses, dB(m)
constexpr double kMaxCarrierHz = 1.0e12;
constexpr double kMaxEarthK = 1.0e6;
constexpr double kMaxAbsWeight = 1.0e6;      // reward weights and penalty
constexpr double kMaxHintLeadSteps = 100.0;  // env.observation.oracle_hint_lead
constexpr int kMaxHintMoves = 101;           // ... _moves (points per axis)
constexpr int kMaxHintSamples = 1000;        // ... _samples
constexpr double kMaxSpeedMs = 1.0e4;        // user speeds
constexpr double kMaxDurationS = 1.0e7;      // step duration, pauses
constexpr int kMaxUsers = 10000;
constexpr int kMaxUavs = 100;
constexpr int kMaxSteps = 10000000;
constexpr int kMaxStackDepth = 64;
constexpr int kMaxMaps = 10000000;  // fit batches and warm-up maps
constexpr std::size_t kMaxFileBytes = 16u << 20;

[[noreturn]] void Fail(const std::string& path, const std::string& what) {
  throw std::invalid_argument(path + ": " + what);
}

void IntIn(const std::string& path, std::int64_t v, std::int64_t lo, std::int64_t hi) {
  if (v < lo) Fail(path, "must be >= " + std::to_string(lo) + ", got " + std::to_string(v));
  if (v > hi) Fail(path, "must be <= " + std::to_string(hi) + ", got " + std::to_string(v));
}

// Finite and in [lo, hi] ((lo, hi] when lo_open).
void RealIn(const std::string& path, double v, double lo, double hi, bool lo_open = false) {
  if (!std::isfinite(v)) Fail(path, "must be finite, got " + FormatValue(v));
  if (lo_open && !(v > lo)) Fail(path, "must be > " + FormatValue(lo) + ", got " + FormatValue(v));
  if (v < lo) Fail(path, "must be >= " + FormatValue(lo) + ", got " + FormatValue(v));
  if (v > hi) Fail(path, "must be <= " + FormatValue(hi) + ", got " + FormatValue(v));
}

void OneOf(const std::string& path, const std::string& v, const std::vector<std::string>& allowed) {
  std::string list;
  for (const std::string& a : allowed) {
    if (v == a) return;
    list += (list.empty() ? "" : ", ") + a;
  }
  Fail(path, "must be one of " + list + "; got '" + config_internal::Printable(v, 60) + "'");
}

// Runs a parser of the core (ParseDiffraction, ParseCompressionMode) and
// puts the section in front of the field it names.
template <typename F>
void ParsedBy(const std::string& section, F&& parse) {
  try {
    parse();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(section + "." + e.what());
  }
}

// The lower end of a range: `name` must not exceed `bound_name`'s value.
void NotAbove(const std::string& name, double value, const std::string& bound_name, double bound) {
  if (value > bound) {
    Fail(name,
         "must be <= " + bound_name + " (" + FormatValue(bound) + "), got " + FormatValue(value));
  }
}

void ValidateTerrain(const EnvConfig& env) {
  const TerrainConfig& t = env.terrain;
  OneOf("env.terrain.source", t.source, {"synthetic", "file"});
  RealIn("env.terrain.relief_m", t.relief_m, 0.0, kMaxReliefM);
  RealIn("env.terrain.forest_fraction", t.forest_fraction, 0.0, 1.0);
  if (t.seed) IntIn("env.terrain.seed", *t.seed, 0, INT64_MAX);
  if (!config_internal::IsUtf8(t.dem_path)) Fail("env.terrain.dem_path", "must be UTF-8 text");
  if (!config_internal::IsUtf8(t.forest_path)) {
    Fail("env.terrain.forest_path", "must be UTF-8 text");
  }
  if (t.source == "file" && t.dem_path.empty()) {
    Fail("env.terrain.dem_path", "required when env.terrain.source is 'file'");
  }
  OneOf("env.terrain.forest_resampling", t.forest_resampling, {"mode", "nearest"});
  if (t.center) {
    const double x = (*t.center)[0], y = (*t.center)[1];
    if (!std::isfinite(x) || !std::isfinite(y)) {
      Fail("env.terrain.center",
           "must be finite, got [" + FormatValue(x) + ", " + FormatValue(y) + "]");
    }
    if (t.center_is_lonlat && !(std::abs(x) <= 180.0 && std::abs(y) <= 90.0)) {
      Fail("env.terrain.center",
           "must be [longitude in [-180, 180], latitude in "
           "[-90, 90]] with center_is_lonlat, got [" +
               FormatValue(x) + ", " + FormatValue(y) + "]");
    }
  }
}

void ValidateRadioAndAgents(const EnvConfig& env) {
  const RadioConfig& r = env.radio;
  RealIn("env.radio.carrier_hz", r.carrier_hz, 0.0, kMaxCarrierHz, /*lo_open=*/true);
  ParsedBy("env.radio", [&] { ParseDiffraction(r.diffraction); });
  RealIn("env.radio.earth_k", r.earth_k, 0.0, kMaxEarthK, /*lo_open=*/true);
  RealIn("env.radio.forest_loss_db", r.forest_loss_db, 0.0, kMaxAbsDb);
  RealIn("env.radio.canopy_height_m", r.canopy_height_m, 0.0, kMaxHeightM);

  const UsersConfig& u = env.users;
  IntIn("env.users.count", u.count, 1, kMaxUsers);
  RealIn("env.users.height_m", u.height_m, 0.0, kMaxHeightM);
  RealIn("env.users.max_spread_m", u.max_spread_m, 0.0, kMaxDistanceM, /*lo_open=*/true);

  RealIn("env.bs.height_m", env.bs.height_m, 0.0, kMaxHeightM);
  RealIn("env.bs.power_dbm", env.bs.power_dbm, -kMaxAbsDb, kMaxAbsDb);

  const UavsConfig& a = env.uavs;
  IntIn("env.uavs.count", a.count, 1, kMaxUavs);
  RealIn("env.uavs.power_dbm", a.power_dbm, -kMaxAbsDb, kMaxAbsDb);
  RealIn("env.uavs.min_height_m", a.min_height_m, 0.0, kMaxHeightM);
  RealIn("env.uavs.max_height_m", a.max_height_m, 0.0, kMaxHeightM);
  NotAbove("env.uavs.min_height_m", a.min_height_m, "env.uavs.max_height_m", a.max_height_m);
  OneOf("env.uavs.start", a.start, {"above_bs", "random"});
  RealIn("env.uavs.start_height_m", a.start_height_m, 0.0, kMaxHeightM);
  if (a.start_height_m < a.min_height_m || a.start_height_m > a.max_height_m) {
    Fail("env.uavs.start_height_m",
         "must be in [env.uavs.min_height_m, env.uavs.max_height_m] = [" +
             FormatValue(a.min_height_m) + ", " + FormatValue(a.max_height_m) + "], got " +
             FormatValue(a.start_height_m));
  }
  RealIn("env.movement.max_horizontal_m", env.movement.max_horizontal_m, 0.0, kMaxDistanceM);
  RealIn("env.movement.max_vertical_m", env.movement.max_vertical_m, 0.0, kMaxDistanceM);
}

void ValidateLearningProblem(const EnvConfig& env) {
  IntIn("env.episode.steps", env.episode.steps, 1, kMaxSteps);
  OneOf("env.scenario.redraw", env.scenario.redraw, {"per_episode", "per_run"});

  const RewardConfig& w = env.reward;
  RealIn("env.reward.c1", w.c1, -kMaxAbsWeight, kMaxAbsWeight);
  RealIn("env.reward.c2", w.c2, -kMaxAbsWeight, kMaxAbsWeight);
  RealIn("env.reward.c3", w.c3, -kMaxAbsWeight, kMaxAbsWeight);
  OneOf("env.reward.r1", w.r1, {"step", "graded", "overshoot"});
  OneOf("env.reward.r2", w.r2, {"signed", "printed"});
  OneOf("env.reward.r3", w.r3,
        {"printed", "normalised_min", "normalised_cell_min", "within_oracle"});
  RealIn("env.reward.oracle_margin_db", w.oracle_margin_db, 0.0, kMaxAbsDb);
  if (w.backhaul_min_dbm) {
    RealIn("env.reward.backhaul_min_dbm", *w.backhaul_min_dbm, -kMaxAbsDb, kMaxAbsDb);
  }
  RealIn("env.reward.backhaul_penalty", w.backhaul_penalty, 0.0, kMaxAbsWeight);

  const ObservationConfig& o = env.observation;
  OneOf("env.observation.mode", o.mode, ObservationModes());
  OneOf("env.observation.vector", o.vector, {"absolute", "relative", "relative_per_uav"});
  IntIn("env.observation.vector_history", o.vector_history, 0, 16);
  RealIn("env.observation.min_dbm", o.min_dbm, -kMaxAbsDb, kMaxAbsDb);
  RealIn("env.observation.max_dbm", o.max_dbm, -kMaxAbsDb, kMaxAbsDb);
  RealIn("env.observation.coverage_threshold_dbm", o.coverage_threshold_dbm, -kMaxAbsDb, kMaxAbsDb);
  if (!(o.min_dbm < o.max_dbm)) {
    Fail("env.observation.min_dbm", "must be < env.observation.max_dbm (" + FormatValue(o.max_dbm) +
                                        "), got " + FormatValue(o.min_dbm));
  }

  const PcaConfig& p = env.pca;
  ParsedBy("env.pca", [&] { ParseCompressionMode(p.mode); });
  std::string named;
  if (p.n_components) named += "n_components=" + std::to_string(*p.n_components);
  if (p.fraction) named += (named.empty() ? "" : ", ") + ("fraction=" + FormatValue(*p.fraction));
  if (p.variance) named += (named.empty() ? "" : ", ") + ("variance=" + FormatValue(*p.variance));
  if (p.n_components.has_value() + p.fraction.has_value() + p.variance.has_value() > 1) {
    Fail("env.pca", "set at most one of n_components, fraction, variance; got " + named);
  }
  if (p.n_components) {
    const bool rows = p.mode == "rows";
    const std::int64_t features =
        rows ? env.cells : static_cast<std::int64_t>(env.cells) * env.cells;
    if (*p.n_components < 1 || *p.n_components > features) {
      Fail("env.pca.n_components", "must be in [1, " + std::to_string(features) +
                                       "] (the features of a map in " + p.mode +
                                       " mode at env.grid.cells " + std::to_string(env.cells) +
                                       "), got " + std::to_string(*p.n_components));
    }
  }
  if (p.fraction) RealIn("env.pca.fraction", *p.fraction, 0.0, 1.0, /*lo_open=*/true);
  if (p.variance) RealIn("env.pca.variance", *p.variance, 0.0, 1.0, /*lo_open=*/true);
  IntIn("env.pca.stack_depth", p.stack_depth, 1, kMaxStackDepth);
  IntIn("env.pca.fit_batch_maps", p.fit_batch_maps, 1, kMaxMaps);
  const bool compressed = o.mode == "pca" || o.mode == "pca_stack";
  if (compressed && p.warmup_maps < 1) {
    Fail("env.pca.warmup_maps", "must be >= 1 when env.observation.mode is '" + o.mode + "', got " +
                                    std::to_string(p.warmup_maps));
  }
  IntIn("env.pca.warmup_maps", p.warmup_maps, 0, kMaxMaps);
}

// The scenario distribution and the splits (docs/env.md).
void ValidateScenario(const EnvConfig& env) {
  const UsersConfig& u = env.users;
  if (u.min_count && *u.min_count < 1) {
    Fail("env.users.min_count", "must be >= 1, got " + std::to_string(*u.min_count));
  }
  if (u.min_count && *u.min_count > u.count) {
    Fail("env.users.min_count", "must be <= env.users.count (" + std::to_string(u.count) +
                                    "), got " + std::to_string(*u.min_count));
  }
  if (u.min_spread_m) {
    RealIn("env.users.min_spread_m", *u.min_spread_m, 0.0, kMaxDistanceM);
    NotAbove("env.users.min_spread_m", *u.min_spread_m, "env.users.max_spread_m", u.max_spread_m);
  }
  OneOf("env.users.layout", u.layout, {"uniform", "clustered"});
  IntIn("env.users.clusters", u.clusters, 1, kMaxUsers);
  RealIn("env.users.cluster_radius_m", u.cluster_radius_m, 0.0, kMaxDistanceM);
  OneOf("env.bs.placement", env.bs.placement, {"anywhere", "edge"});
  RealIn("env.bs.edge_margin_m", env.bs.edge_margin_m, 0.0, kMaxDistanceM, /*lo_open=*/true);
  if (env.bs.placement == "edge" && env.bs.edge_margin_m > 0.5 * env.area_m) {
    Fail("env.bs.edge_margin_m", "must be <= env.area_m / 2 (" + FormatValue(0.5 * env.area_m) +
                                     ") with env.bs.placement 'edge', got " +
                                     FormatValue(env.bs.edge_margin_m));
  }
  OneOf("env.scenario.split", env.scenario.split, {"none", "train", "heldout"});

  const TerrainConfig& t = env.terrain;
  IntIn("env.terrain.pool_size", t.pool_size, 0, kHeldoutTerrainSeedBase);
  OneOf("env.terrain.split", t.split, {"none", "train", "heldout"});
  RealIn("env.terrain.heldout_fraction", t.heldout_fraction, 0.0, 1.0, /*lo_open=*/true);
  if (t.heldout_fraction >= 1.0) {
    Fail("env.terrain.heldout_fraction", "must be < 1, got " + FormatValue(t.heldout_fraction));
  }
  if (t.split != "none" && t.source == "synthetic" && t.seed) {
    Fail("env.terrain.seed", "must be null with env.terrain.split '" + t.split +
                                 "' (the split fixes the synthetic seeds), got " +
                                 std::to_string(*t.seed));
  }
}

void ValidateChannels(const ObservationConfig& o) {
  const std::vector<std::string>& known = ObservationChannels();
  if (o.channels.empty()) Fail("env.observation.channels", "must name at least one channel");
  std::string list;
  for (std::size_t i = 0; i < o.channels.size(); ++i) {
    const std::string path = "env.observation.channels[" + std::to_string(i) + "]";
    OneOf(path, o.channels[i], known);
    if (std::find(o.channels.begin(), o.channels.begin() + i, o.channels[i]) !=
        o.channels.begin() + i) {
      Fail(path, "'" + o.channels[i] + "' is listed twice");
    }
    list += (i ? ", " : "") + o.channels[i];
  }
  const bool plain = o.channels == std::vector<std::string>{"coverage"};
  if (o.mode != "raw" && !plain) {
    Fail("env.observation.channels",
         "must be [coverage] unless env.observation.mode is raw (the PCA basis is fitted to "
         "coverage maps); got [" +
             list + "] with mode " + o.mode);
  }
  if (o.mode != "raw" && o.centered) {
    Fail("env.observation.centered",
         "must be false unless env.observation.mode is raw (the PCA basis is fitted to "
         "coverage maps in the area's frame); got true with mode " +
             o.mode);
  }
}

// User mobility, users known roughly, UAV separation (docs/env.md).
void ValidateMotion(const EnvConfig& env) {
  const UsersConfig& u = env.users;
  OneOf("env.users.mobility", u.mobility,
        {"static", "random_walk", "random_waypoint", "gauss_markov"});
  RealIn("env.users.speed_m_per_step", u.speed_m_per_step, 0.0, kMaxDistanceM);
  RealIn("env.users.min_speed_m_s", u.min_speed_m_s, 0.0, kMaxSpeedMs);
  RealIn("env.users.max_speed_m_s", u.max_speed_m_s, 0.0, kMaxSpeedMs);
  NotAbove("env.users.min_speed_m_s", u.min_speed_m_s, "env.users.max_speed_m_s", u.max_speed_m_s);
  if (u.mobility == "random_waypoint" && !(u.min_speed_m_s > 0.0)) {
    // Legs at speeds near 0 never end: the model's mean speed decays to 0
    // (Yoon, Liu and Noble 2003).
    Fail("env.users.min_speed_m_s", "must be > 0 with env.users.mobility 'random_waypoint', got " +
                                        FormatValue(u.min_speed_m_s));
  }
  RealIn("env.users.pause_s", u.pause_s, 0.0, kMaxDurationS);
  RealIn("env.users.gauss_markov_alpha", u.gauss_markov_alpha, 0.0, 1.0);
  RealIn("env.users.gauss_markov_speed_std_m_s", u.gauss_markov_speed_std_m_s, 0.0, kMaxSpeedMs);
  RealIn("env.users.gauss_markov_direction_std_rad", u.gauss_markov_direction_std_rad, 0.0, 100.0);
  RealIn("env.episode.step_duration_s", env.episode.step_duration_s, 0.0, kMaxDurationS,
         /*lo_open=*/true);
  RealIn("env.uavs.min_separation_m", env.uavs.min_separation_m, 0.0, kMaxDistanceM);
  RealIn("env.reward.separation_penalty", env.reward.separation_penalty, 0.0, kMaxAbsWeight);
  RealIn("env.observation.user_noise_m", env.observation.user_noise_m, 0.0, kMaxDistanceM);
  OneOf("env.observation.user_noise_redraw", env.observation.user_noise_redraw,
        {"per_episode", "per_step"});
  OneOf("env.action.base", env.action.base, {"none", "oracle_hint"});
  RealIn("env.action.residual_scale", env.action.residual_scale, 0.0, 1.0);
  if (env.action.residual_scale != 1.0 && env.action.base == "none") {
    Fail("env.action.residual_scale",
         "scales the correction of env.action.base: oracle_hint, got " +
             std::to_string(env.action.residual_scale) + " with base none");
  }
  if (env.action.base == "oracle_hint" && !env.observation.oracle_hint) {
    Fail("env.action.base",
         "'oracle_hint' needs env.observation.oracle_hint: true (the policy sees the move "
         "it corrects)");
  }
  RealIn("env.observation.oracle_hint_lead", env.observation.oracle_hint_lead, 0.0,
         kMaxHintLeadSteps);
  OneOf("env.observation.oracle_hint_search", env.observation.oracle_hint_search,
        {"global", "reachable"});
  IntIn("env.observation.oracle_hint_moves", env.observation.oracle_hint_moves, 2, kMaxHintMoves);
  IntIn("env.observation.oracle_hint_samples", env.observation.oracle_hint_samples, 1,
        kMaxHintSamples);
  RealIn("env.observation.oracle_hint_spread_m", env.observation.oracle_hint_spread_m, 0.0,
         kMaxDistanceM);
  RealIn("env.observation.oracle_hint_margin_db", env.observation.oracle_hint_margin_db, 0.0,
         kMaxAbsDb);
  OneOf("env.observation.oracle_hint_ties", env.observation.oracle_hint_ties, {"power", "nearest"});
  IntIn("env.observation.oracle_hint_tie_hits", env.observation.oracle_hint_tie_hits, 0,
        kMaxHintSamples);
  if (env.observation.oracle_hint_tie_hits > env.observation.oracle_hint_samples) {
    Fail("env.observation.oracle_hint_tie_hits",
         "must be <= env.observation.oracle_hint_samples (" +
             std::to_string(env.observation.oracle_hint_samples) + "), got " +
             std::to_string(env.observation.oracle_hint_tie_hits));
  }
  if (env.observation.oracle_hint_search == "reachable" && !env.observation.oracle_hint) {
    Fail("env.observation.oracle_hint_search",
         "'reachable' needs env.observation.oracle_hint: true (it is the hint's search)");
  }
  if (env.observation.oracle_hint_lead > 0.0 && !env.observation.oracle_hint) {
    Fail("env.observation.oracle_hint_lead",
         "needs env.observation.oracle_hint: true (it moves the hint's users), got " +
             std::to_string(env.observation.oracle_hint_lead) + " without it");
  }
  if (env.observation.oracle_hint && env.uavs.count != 1) {
    Fail("env.observation.oracle_hint",
         "needs env.uavs.count 1 (the hint is one UAV's oracle position), got " +
             std::to_string(env.uavs.count));
  }
}

bool Same(const NullableString<const std::string>& a, const NullableString<const std::string>& b) {
  return a.value == b.value;
}
template <typename T>
bool Same(const T& a, const T& b) {
  return a == b;
}

}  // namespace

void Config::Validate() const {
  IntIn("seed", seed, 0, INT64_MAX);
  RealIn("env.area_m", env.area_m, 0.0, kMaxAreaM, /*lo_open=*/true);
  IntIn("env.grid.cells", env.cells, 2, kMaxCells);
  ValidateTerrain(env);
  ValidateRadioAndAgents(env);
  ValidateLearningProblem(env);
  ValidateScenario(env);
  ValidateChannels(env.observation);
  ValidateMotion(env);
  const std::vector<std::string>& known = ExtraConfigSections();
  for (const auto& [name, text] : extra_sections) {
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      Fail(name, "not a configuration section (extra sections are agent, train)");
    }
    config_internal::ParseSectionText(name, text);
    if (name == "train") TrainOptionsFromYaml(text);
    if (name == "agent") {
      for (const std::string& algorithm : AgentAlgorithms()) {
        AgentOptionsFromYaml(text, algorithm);
      }
    }
  }
}

bool operator==(const Config& a, const Config& b) {
  bool equal = true;
  ForEachField([&](const char*, const auto& x, const auto& y) { equal = equal && Same(x, y); }, a,
               b);
  return equal && a.extra_sections == b.extra_sections;
}

void RequireTrainable(const Config& config) {
  if (config.env.scenario.split == "heldout") {
    throw std::invalid_argument("env.scenario.split: heldout cannot be trained on");
  }
  if (config.env.terrain.split == "heldout") {
    throw std::invalid_argument("env.terrain.split: heldout cannot be trained on");
  }
}

Config DefaultConfig(const ConfigOverrides& overrides) {
  return WithOverrides(Config{}, overrides);
}

Config LoadConfig(const std::string& path, const ConfigOverrides& overrides) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(path + ": cannot read (a directory)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot read");
  std::string text;
  char buffer[65536];
  while (in.read(buffer, sizeof(buffer)) || in.gcount() > 0) {
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxFileBytes) {
      throw Error(path + ": cannot read: larger than 16 MiB, not a configuration file");
    }
  }
  if (in.bad()) throw Error(path + ": cannot read");
  return ConfigFromYaml(text, path, overrides);
}

RadioModel ToRadioModel(const RadioConfig& radio) {
  RadioModel model;
  model.carrier_hz = radio.carrier_hz;
  ParsedBy("env.radio", [&] { model.diffraction = ParseDiffraction(radio.diffraction); });
  model.earth_k = radio.earth_k;
  model.forest_loss_db = radio.forest_loss_db;
  model.canopy_height_m = radio.canopy_height_m;
  return model;
}

MapCompressorOptions ToCompressorOptions(const PcaConfig& pca) {
  MapCompressorOptions options;
  ParsedBy("env.pca", [&] { options.mode = ParseCompressionMode(pca.mode); });
  options.pca = PcaOptions{};
  options.pca.n_components = pca.n_components;
  options.pca.fraction = pca.fraction;
  options.pca.variance = pca.variance;
  options.stack_depth = pca.stack_depth;
  options.fit_batch_maps = pca.fit_batch_maps;
  return options;
}

}  // namespace uavrelay
