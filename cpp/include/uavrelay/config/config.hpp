// Typed configuration of an experiment (Table 2, Table 3 and the paper's
// text), loaded from YAML with yaml-cpp and validated in one place.
//
// Every field has a default; a YAML file or an override only sets what it
// names. Keys are dotted paths from the root, the same in YAML, in
// overrides (`--set env.grid.cells=64` on the command line,
// `overrides={"env.grid.cells": 64}` in Python) and in error messages:
//   "env.users.count: must be >= 1, got 0",
//   "env.grid.celss: unknown key (did you mean env.grid.cells?)".
// Unknown keys, wrong types and impossible values are errors
// (std::invalid_argument naming the full key path; parse errors add the
// source, line and column). Nested and dotted spellings are the same key
// ("env: {grid: {cells: 8}}" == "env.grid.cells: 8"). ConfigToYaml writes
// the resolved configuration, which every run stores next to its results;
// ConfigToValue and ConfigFromValue give and take it as plain data
// (config_value.hpp), which is how it crosses to Python.
// The key reference is docs/config.md.
#pragma once

#include <array>
#include <cstdint>
#include <initializer_list>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "uavrelay/config/config_value.hpp"
#include "uavrelay/pca/map_compressor.hpp"
#include "uavrelay/radio/diffraction.hpp"
#include "uavrelay/radio/radio.hpp"

namespace uavrelay {

struct TerrainConfig {
  std::string source = "synthetic";  // "synthetic" or "file"
  // synthetic
  double relief_m = 300.0;
  double forest_fraction = 0.3;
  std::optional<std::int64_t> seed;  // unset: the run's seed
  // file
  std::string dem_path;
  std::string forest_path;
  std::vector<int> forest_classes = {1};
  std::string forest_resampling = "mode";
  std::optional<std::array<double, 2>> center;
  bool center_is_lonlat = true;
  // Terrain pool (docs/env.md): 0 = one terrain; K >= 1 = K members built at
  // construction, one chosen per scenario draw. Synthetic member k has seed
  // base + k; file member k is a tile cut at a drawn centre.
  int pool_size = 0;
  // "none", "train" (synthetic base seed 0, DEM west of the split line) or
  // "heldout" (base seed kHeldoutTerrainSeedBase, DEM east of it).
  std::string split = "none";
  double heldout_fraction = 0.4;  // the DEM's east share, along x
};

// The first synthetic terrain seed of the held-out split (train's is 0);
// env.terrain.pool_size is at most this, so the two never share a seed.
inline constexpr std::int64_t kHeldoutTerrainSeedBase = 1000000;

// RadioModel's fields (radio.hpp), with its defaults.
struct RadioConfig {
  double carrier_hz = RadioModel{}.carrier_hz;
  std::string diffraction = DiffractionName(RadioModel{}.diffraction);
  double earth_k = RadioModel{}.earth_k;
  double forest_loss_db = RadioModel{}.forest_loss_db;
  double canopy_height_m = RadioModel{}.canopy_height_m;
};

struct UsersConfig {
  int count = 15;               // Table 2
  double height_m = 1.5;        // Table 2
  double max_spread_m = 10000;  // Table 2: max distance between users
  // Scenario distribution (docs/env.md): the drawn user count is uniform in
  // [min_count, count] (unset: count) and the spread uniform in
  // [min_spread_m, max_spread_m] (unset: max_spread_m).
  std::optional<int> min_count;
  std::optional<double> min_spread_m;
  // "uniform": uniform in the disc of the spread; "clustered": `clusters`
  // centres uniform in that disc, each user Gaussian (cluster_radius_m
  // standard deviation) around one of them, clipped to the area.
  std::string layout = "uniform";
  int clusters = 3;
  double cluster_radius_m = 1000.0;
  // "static", "random_walk" (a step of speed_m_per_step in a uniform
  // direction), "random_waypoint" (straight legs at a speed uniform in
  // [min_speed_m_s, max_speed_m_s] to waypoints uniform over the area, then
  // pause_s) or "gauss_markov" (speed and direction as first-order
  // Gauss-Markov processes of memory gauss_markov_alpha around a per-user
  // mean speed uniform in [min_speed_m_s, max_speed_m_s]); docs/env.md.
  std::string mobility = "static";
  double speed_m_per_step = 0.0;  // random walk step length
  double min_speed_m_s = 1.0;     // walking 1-2 m/s, vehicles 10-20 m/s
  double max_speed_m_s = 2.0;
  double pause_s = 0.0;                         // random waypoint
  double gauss_markov_alpha = 0.95;             // per second; memory time -1 / ln(alpha), 20 s
  double gauss_markov_speed_std_m_s = 0.5;      // stationary speed deviation
  double gauss_markov_direction_std_rad = 0.5;  // stationary direction deviation
};

struct BaseStationConfig {
  double height_m = 10.0;    // Table 2
  double power_dbm = 36.98;  // Table 2
  // "anywhere": uniform over the area; "edge": uniform over the border band
  // of width edge_margin_m.
  std::string placement = "anywhere";
  double edge_margin_m = 2000.0;
};

struct UavsConfig {
  int count = 1;               // Table 2 (the action space allows n)
  double power_dbm = 36.98;    // Table 2
  double min_height_m = 10.0;  // Table 2: relay height 10-300 m
  double max_height_m = 300.0;
  std::string start = "above_bs";  // "above_bs" or "random"
  double start_height_m = 100.0;
  // Minimum distance between two UAVs (3-D, heights above sea level; 0:
  // off). A move that would end closer is held (the UAV stays where it
  // was) and the step pays reward.separation_penalty.
  double min_separation_m = 0.0;
};

struct MovementConfig {
  double max_horizontal_m = 500.0;  // per step and axis, at |action| = 1
  double max_vertical_m = 30.0;
};

// What the action is added to. "none": the action is the move (per axis,
// times env.movement's maximum). "oracle_hint": the action corrects the move
// toward env.observation.oracle_hint's position at full speed per axis (the
// tracking baseline's move, clipped to [-1, 1] per axis); the sum is clipped
// to [-1, 1]. A residual policy (Johannink et al. 2019; Silver et al. 2018):
// a zero action tracks the present-moment oracle, and what is learned is the
// correction, e.g. leading moving users. Needs env.observation.oracle_hint.
struct ActionConfig {
  std::string base = "none";
  // With base "oracle_hint": the correction is the action (clipped to
  // [-1, 1] per axis) times this before it is added to the base move, so a
  // correction reaches at most this fraction of a full move per axis. 1
  // lets the policy fly anywhere in one step's reach; a smaller one keeps it
  // near the base's move (a bounded residual).
  double residual_scale = 1.0;
};

struct EpisodeConfig {
  int steps = 100;
  // The time one step stands for: the users' speeds in m/s become metres
  // per step through it (the UAVs' moves are env.movement's per step).
  double step_duration_s = 10.0;
};

struct ScenarioConfig {
  // "per_episode": users and BS redrawn at every reset; "per_run": drawn
  // once from the run's seed (the paper's Fig. 4 uses fixed users).
  std::string redraw = "per_run";
  // "none", "train" or "heldout": the layouts (BS, users, their count and
  // spread) come from a stream of that split only (docs/env.md).
  std::string split = "none";
};

// The defaults are the formulation that learns (docs/learning.md): r2 off,
// r1 as the overshoot penalty, r3 the weakest user's power;
// configs/paper.yaml and configs/paper-printed.yaml keep the paper's
// readings (c2 = 1, r1 step, r3 printed or normalised_min).
struct RewardConfig {
  double c1 = 1.0;  // r1, eq. 10-11
  double c2 = 0.0;  // r2, eq. 12
  double c3 = 1.0;  // r3, eq. 13
  // "step": r1 = 0 on a step where a UAV tried to leave (eqs. 10-11);
  // "graded": r1 = 1 - the largest attempted overshoot past a bound, as a
  // fraction of that axis's maximum step (0 when pushing into a bound at
  // full speed from it, 1 inside), so the penalty grows with the push;
  // "overshoot": minus that fraction (0 inside, -1 for a full push), the
  // graded reading without its constant 1 per step.
  std::string r1 = "overshoot";
  std::string r2 = "signed";  // "signed" or "printed"
  // "printed": r3 = min P / mean |P| in dBm (eq. 13); "normalised_min":
  // (min P - observation.min_dbm) / (observation.max_dbm - min_dbm), which
  // grows with the weakest user's power (docs/env.md explains why);
  // "normalised_cell_min": that of each UAV's weakest served user, averaged
  // over the UAVs that serve one (a credit per relay); "within_oracle": 1
  // when the weakest user's power after the step is within
  // oracle_margin_db of the per-step oracle's (BestPosition for the true
  // users, default options, one thread: 1.6-3 ms per step), else 0, the
  // benchmark's share of steps within 3 dB as a reward (info's power r3 is
  // then normalised_min's).
  std::string r3 = "normalised_min";
  double oracle_margin_db = 3.0;
  std::optional<double> backhaul_min_dbm;  // constraint on the BS-UAV link
  double backhaul_penalty = 1.0;           // subtracted when it is violated
  // Subtracted on a step where env.uavs.min_separation_m held a move.
  double separation_penalty = 1.0;
};

struct ObservationConfig {
  std::string mode = "pca_stack";  // one of ObservationModes()
  double min_dbm = -150.0;         // map normalisation range
  double max_dbm = -40.0;
  // Sensitivity for info's covered fraction of the map.
  double coverage_threshold_dbm = -100.0;
  // Map channels stacked along rows (ObservationChannels(); raw mode only,
  // the PCA basis being fitted to coverage maps), and whether every channel
  // is re-centred on UAV 0 ((2g - 1) x (2g - 1) per channel).
  std::vector<std::string> channels = {"coverage"};
  bool centered = false;
  // The vector part: "absolute" (BS, UAVs and user slots as x / area,
  // y / area, z / max UAV height, in [0, 1]) or "relative" (UAV 0's own
  // position, then everything else as offsets from it over the area, the
  // users ordered by their current power, weakest first, with that power on
  // the observation scale; env.md gives the layout), or "relative_per_uav"
  // (that frame once from each UAV, UAV 0's first).
  std::string vector = "absolute";
  // Previous steps' vectors appended after the current one, newest first
  // (a frame stack of the vector, as E-TD3 stacks maps): the change from
  // one step to the next (did the last move raise the weakest user's
  // power?) becomes observable. At a reset every slot holds the first
  // vector.
  int vector_history = 0;
  // Users known only roughly: Gaussian error of this standard deviation
  // (metres, per horizontal axis) on the users' positions in the
  // observation (vector and map channels) only; reward, info powers and
  // the oracle use the true positions. "per_episode": one error per user
  // and episode (a bias that moves with the user); "per_step": redrawn
  // every step.
  double user_noise_m = 0.0;
  std::string user_noise_redraw = "per_episode";
  // The per-step oracle's answer as an input (one UAV only): one more slot
  // at the end of every frame holding BestPosition's position (default
  // options, one thread) for the users the observation shows, in the
  // frame's coordinates (absolute: x / area, y / area, z / max UAV height;
  // relative: dx / area, dy / area, dz / max UAV height, all clipped to
  // [-1, 1]). About 1.6 ms per step; the policy then learns what the
  // present-moment search cannot: where to be when the users have moved.
  bool oracle_hint = false;
  // The hint's users extrapolated this many steps ahead at constant
  // velocity: each observed user plus oracle_hint_lead times its last
  // step's observed displacement (none at a reset), clipped to the area.
  // 0 searches for the present positions; 1 leads moving users by one
  // step, what tracking lags by. Needs oracle_hint.
  double oracle_hint_lead = 0.0;
  // Where the hint searches (env_hint.cpp): "global", BestPosition for
  // those users (the per-step oracle), or "reachable", the one-step move
  // (oracle_hint_moves points per horizontal axis, 3 heights) that keeps
  // the weakest user within oracle_hint_margin_db of the global answer's
  // power in the most of oracle_hint_samples futures sampled with a
  // Gaussian error of oracle_hint_spread_m per horizontal axis around the
  // led users (a one-step lookahead robust to the prediction's error).
  std::string oracle_hint_search = "global";
  int oracle_hint_moves = 5;
  int oracle_hint_samples = 16;
  double oracle_hint_spread_m = 60.0;
  double oracle_hint_margin_db = 3.0;
  // How "reachable" chooses among the moves within oracle_hint_tie_hits
  // futures of the most: "power", the highest mean weakest-user power over
  // the futures, or "nearest", the move nearest (3-D) the global answer
  // for the led users, which keeps the relay toward where the optimum goes
  // next (a one-step proxy for the steps after; docs/generalisation.md).
  std::string oracle_hint_ties = "power";
  int oracle_hint_tie_hits = 0;
};

struct PcaConfig {
  std::string mode = "rows";  // "rows" or "maps"
  std::optional<int> n_components;
  std::optional<double> fraction;
  std::optional<double> variance = 0.995;  // the paper's 99.5%
  int stack_depth = 4;
  int fit_batch_maps = 100;
  int warmup_maps = 100;  // maps from random positions before training
  // Algorithm 1 keeps partial-fitting while acting; off by default, so the
  // basis is the warm-up's: a drifting basis (sign flips included) leaves
  // the replay's frames in older bases (docs/learning.md, round 4).
  bool fit_while_acting = false;
};

struct EnvConfig {
  double area_m = 28000.0;  // Table 2: 28 km x 28 km
  int cells = 64;           // env.grid.cells (the paper gives no grid size)
  TerrainConfig terrain;
  RadioConfig radio;
  UsersConfig users;
  BaseStationConfig bs;
  UavsConfig uavs;
  MovementConfig movement;
  ActionConfig action;
  EpisodeConfig episode;
  ScenarioConfig scenario;
  RewardConfig reward;
  ObservationConfig observation;
  PcaConfig pca;
};

struct Config {
  std::int64_t seed = 0;
  EnvConfig env;
  // The agents' and the training loop's sections (agent_options.hpp,
  // train_options.hpp), kept as YAML text so one file configures a whole
  // run; read by the same rules as env.* and validated by Validate for
  // every algorithm.
  // The text is canonical (docs/config.md: block mappings, aliases
  // resolved, one spelling per number), so equal content compares equal.
  std::map<std::string, std::string> extra_sections;

  // Throws std::invalid_argument naming the full key path.
  void Validate() const;
};

// Field by field (extra sections by their text).
bool operator==(const Config& a, const Config& b);
inline bool operator!=(const Config& a, const Config& b) { return !(a == b); }

// One override given as a value (Python's dict overrides): a dotted key
// path and what to set there, read as the same value written in a YAML file
// would be (config_value.hpp).
struct ConfigOverride {
  std::string key;
  ConfigValue value;
};

// The override layer of a configuration, in either of two forms:
// "dotted.key=value" strings, the value parsed as a YAML scalar or flow
// sequence ("[1, 2]"; a flow mapping for a whole section; empty is null),
// as the command line's --set gives them; or ConfigOverride values, as
// Python's dicts give them. Both follow the same rules and messages; a key
// may also point into an extra section ("agent.td3.actor_lr=5e-4"). A
// string without '=' is an error ("override 'abc': expected KEY=VALUE").
// Converts implicitly from a list of strings, so call sites read as plain
// lists: DefaultConfig({"seed=3", "env.grid.cells=32"}).
class ConfigOverrides {
 public:
  ConfigOverrides() = default;
  ConfigOverrides(std::initializer_list<std::string> text) : text_(text) {}
  ConfigOverrides(std::vector<std::string> text) : text_(std::move(text)) {}
  ConfigOverrides(std::vector<ConfigOverride> values) : values_(std::move(values)) {}

  const std::vector<std::string>& text() const { return text_; }
  const std::vector<ConfigOverride>& values() const { return values_; }

 private:
  std::vector<std::string> text_;
  std::vector<ConfigOverride> values_;
};

// Parses YAML text; `source` names the file in messages. Overrides apply
// after the text.
Config ConfigFromYaml(const std::string& yaml, const std::string& source = "",
                      const ConfigOverrides& overrides = {});
// Reads and parses a file; uavrelay::Error when it cannot be read.
Config LoadConfig(const std::string& path, const ConfigOverrides& overrides = {});
Config DefaultConfig(const ConfigOverrides& overrides = {});
// A copy of `config` with overrides applied (as one layer, see below), then
// validated.
Config WithOverrides(const Config& config, const ConfigOverrides& overrides);
// A configuration from a value (a mapping, or null for the defaults), read
// by the YAML reader's rules as the same data in a YAML file: nested and
// dotted keys, unknown keys and wrong types fail with the same messages,
// without the file's line and column.
Config ConfigFromValue(const ConfigValue& value, const ConfigOverrides& overrides = {});

// PCA selection: n_components, fraction and variance are exclusive. Within
// one layer (a YAML document, or one call's list of overrides), setting one
// of them to a value clears those the layer does not name; so
// `env.pca.n_components=8` replaces the default variance 0.995, while
// naming two with values in one layer is an error.

// The resolved configuration as YAML: every key with its value (null for
// unset optionals), then the extra sections; ConfigFromYaml of it gives
// back an equal Config.
std::string ConfigToYaml(const Config& config);
// The same as a value: a mapping of every key, nested as the YAML is, in
// the order of docs/config.md, then the extra sections parsed into values;
// what a YAML 1.1 reader (PyYAML) reads from ConfigToYaml, and
// ConfigFromValue of it gives back an equal Config.
ConfigValue ConfigToValue(const Config& config);

// The names of the sections that may appear in extra_sections:
// "agent" (agent_options.hpp) and "train" (train_options.hpp).
const std::vector<std::string>& ExtraConfigSections();

// What the agents observe (env.observation.mode, agent.observation): "raw"
// (the coverage map), "pca" (its PCA coefficients), "pca_stack" (those of
// the last env.pca.stack_depth maps).
const std::vector<std::string>& ObservationModes();

// The map channels of env.observation.channels: "coverage", "users", "bs",
// "uavs", "terrain", "user_power" (docs/env.md gives their values).
const std::vector<std::string>& ObservationChannels();

// Throws std::invalid_argument "env.scenario.split: heldout cannot be
// trained on" (or env.terrain.split) when either split is "heldout": the
// trainer calls it, so held-out scenarios and terrain never reach training.
void RequireTrainable(const Config& config);

// Whether the terrain split fixes the synthetic terrain seeds (a split other
// than none on synthetic terrain: env.terrain.seed must then be null).
inline bool SplitFixesTerrainSeeds(const TerrainConfig& t) {
  return t.split != "none" && t.source == "synthetic";
}

// Every key path of the typed configuration ("seed", "env.area_m",
// "env.grid.cells", ...), in the order of docs/config.md.
const std::vector<std::string>& ConfigKeyPaths();

// Conversions used by the environment.
RadioModel ToRadioModel(const RadioConfig& radio);
MapCompressorOptions ToCompressorOptions(const PcaConfig& pca);

}  // namespace uavrelay
