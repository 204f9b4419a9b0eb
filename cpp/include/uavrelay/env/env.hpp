// The UAV relay environment: the learning problem of the paper, sections
// II-III and Table 2, as a Gymnasium-shaped C++ class (no LibTorch).
//
// State (section II-C "State Representation"): the coverage map C of eq. 8
// (raw and normalised, or PCA-compressed, or the E-TD3 stack of the current
// and previous compressed maps) and the positions of the BS, the UAVs and
// the users, normalised to [0, 1] (x / area, y / area, z / max UAV height).
// Action (eq. 9): for each UAV a (dx, dy, dz) in [-1, 1]^3, scaled by
// env.movement (max_horizontal_m, max_vertical_m); positions are clipped to
// the area and to [min_height_m, max_height_m] above ground. Values outside
// [-1, 1] are clipped; NaN, infinities and wrong sizes are errors.
// Reward (eqs. 10-14, as read in docs/model.md and docs/env.md):
//   r1 = 1 while every UAV stays inside the bounds; 0 on a step where one
//        tried to leave (the position is clipped either way); "graded":
//        1 - the largest overshoot as a fraction of the axis's max step;
//        "overshoot": minus that fraction (0 inside the bounds);
//   r2 = ||p_t - p_t-1|| / mean_j ||u_j - p_t||  ("printed"), or the same
//        with the sign of the decrease of the mean user distance
//        ("signed", default); averaged over UAVs. Distances are 3-D with
//        heights above sea level (ground + AGL); both mean distances are
//        to the users' positions after this step's random walk, so the
//        sign reflects the UAV's own motion (0 when it did not change);
//   r3 = min_j P_j / mean_j |P_j| over the users' received powers P_j (dBm,
//        best server, eqs. 2 and 4);
//   r  = c1 r1 + c2 r2 + c3 r3 - (backhaul penalty when the BS-UAV power,
//        eqs. 1 and 3, is below reward.backhaul_min_dbm).
// Episodes end by time limit only: `truncated` after env.episode.steps,
// `terminated` is always false. Randomness: every draw comes from streams
// derived from config.seed (or the seed given to Reset) by DeriveSeed:
//   scenario  the per-run BS and users (drawn once, at construction);
//   episode   UAV start, per-episode BS and users, user random walk
//             (Reset(seed) restarts it from DeriveSeed(seed, episode), and a
//             new environment's stream equals Reset(config.seed)'s);
//   warm-up   the random UAV positions of the PCA warm-up maps (map m over
//             pool member m mod K);
//   layout    with env.scenario.split set, the split's own per-run and
//             per-episode layout streams replace the scenario stream and
//             the episode stream's layout draws (Reset(seed) re-seeds it);
//   tiles     the tile centres of a DEM terrain pool;
//   noise     the observation's error on the users' positions
//             (env.observation.user_noise_m; Reset(seed) re-seeds it).
// Moving users (env_mobility.cpp, docs/env.md): random walk, random
// waypoint or Gauss-Markov with speeds in m/s over
// env.episode.step_duration_s per step, drawn from the episode stream at
// the start of each Step, so a Reset seed's trajectories do not depend on
// the actions. Several UAVs keep env.uavs.min_separation_m: a move that
// would end closer is held and pays reward.separation_penalty.
// Scenario (env_scenario.cpp, docs/env.md): the BS uniform over the area
// (bs.placement "anywhere") or over its border band of width
// bs.edge_margin_m ("edge"), at bs.height_m; a user count uniform in
// [users.min_count, users.count] and a spread uniform in
// [users.min_spread_m, users.max_spread_m] (fixed when unset); a cluster
// centre uniform over the area and each user uniform in the disc of that
// diameter around it ("uniform"), or Gaussian around one of users.clusters
// centres uniform in that disc ("clustered"), clipped to the area, at
// users.height_m. The observation vector keeps users.count user slots,
// filled cyclically by the drawn users; reward, oracle and info see the
// drawn users only. With env.scenario.split "train" or "heldout" the
// layouts come from streams of that split alone.
// Terrain pool (env_terrain_pool.cpp): env.terrain.pool_size members built
// at construction, one chosen at each scenario draw (terrain_index()).
// Map channels (env_channels.cpp): env.observation.channels stacked along
// rows, optionally re-centred on UAV 0.
// UAV start "above_bs": above the BS at start_height_m (several UAVs on a
// 100 m circle around it); "random": uniform over the area and heights.
// Single-threaded (the coverage map runs on one thread); VectorEnvironment
// runs environments in parallel.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <vector>

#include "uavrelay/config/config.hpp"
#include "uavrelay/coverage/coverage.hpp"
#include "uavrelay/pca/map_compressor.hpp"
#include "uavrelay/terrain/geometry.hpp"
#include "uavrelay/terrain/terrain.hpp"

namespace uavrelay {

// Positions in the grid frame, z above ground.
struct Scenario {
  Point3 bs;
  std::vector<Point3> users;
  std::vector<Point3> uavs;
  // The users as the observation shows them: `users` plus the error of
  // env.observation.user_noise_m (equal to `users` without it).
  std::vector<Point3> observed_users;
};

struct RewardTerms {
  double r1 = 0.0, r2 = 0.0, r3 = 0.0;
  double penalty = 0.0;  // backhaul constraint and separation hold
  double total = 0.0;
};

// What the power terms of the reward see for a set of UAV positions.
struct PowerEvaluation {
  std::vector<double> user_power_dbm;      // best server per user
  std::vector<int> user_server;            // index of that UAV
  std::vector<double> backhaul_power_dbm;  // per UAV, BS -> UAV
  double r3 = 0.0;                         // min / mean |P|; 0 when every P is 0 dBm
  double min_user_power_dbm = 0.0;
  double mean_user_power_dbm = 0.0;  // arithmetic mean of the dBm values
};

struct StepInfo {
  int step = 0;  // steps taken in this episode
  RewardTerms reward;
  PowerEvaluation power;
  CoverageSummary coverage;  // of the raw map, observation.coverage_threshold_dbm
  bool out_of_bounds = false;
  // A move was held by env.uavs.min_separation_m on this step.
  bool separation_blocked = false;
  // Wall seconds the observation's oracle hint took to search
  // (env.observation.oracle_hint; 0 without one): what a hinted policy's
  // decision costs besides its network.
  double hint_seconds = 0.0;
  Scenario scenario;  // positions after the step
};

struct Observation {
  // map_shape(): raw: (P - min_dbm) / (max_dbm - min_dbm) clipped to [0, 1];
  // pca / pca_stack: the compressor's image / stack (dB scores) divided by
  // (max_dbm - min_dbm), not clipped.
  RowMatrixXf map;
  // vector_size() values: absolute in [0, 1], relative frames in [-1, 1]
  std::vector<float> vector;
};

class Environment {
 public:
  // Builds the terrain, draws the per-run scenario, and for the PCA
  // observation modes fits the compressor on env.pca.warmup_maps maps from
  // random UAV positions (chunks of env.pca.fit_batch_maps; every core
  // unless called inside an OpenMP parallel region) and freezes its
  // component count. Throws std::invalid_argument for an invalid config.
  explicit Environment(const Config& config);
  // The same, with the PCA warm-up drawn from warmup_seed instead of
  // config.seed: environments built with the same terrain and warm-up seed
  // get the same compressor basis and observation shape
  // (VectorEnvironment relies on it).
  Environment(const Config& config, std::uint64_t warmup_seed);
  ~Environment();
  Environment(Environment&&) noexcept;

  // Starts an episode. A seed re-seeds the episode streams (UAV start,
  // per-episode scenario, user mobility); without one they continue.
  const Observation& Reset(std::optional<std::uint64_t> seed = std::nullopt);
  // The same, with the UAVs at `start` (num_uavs() points, x and y in
  // [0, area], z in [env.uavs.min_height_m, max_height_m]) instead of
  // env.uavs.start's draw; the episode streams advance as Reset's do, so a
  // later Reset continues as it would have. Exploring starts for a trainer.
  // The points are taken as given: env.uavs.min_separation_m is not checked
  // here, and the hold keeps a pair that starts too close from moving
  // closer, not apart.
  // Throws std::invalid_argument naming start[i] for a wrong count or an
  // out-of-bounds point.
  const Observation& Reset(std::optional<std::uint64_t> seed, const std::vector<Point3>& start);

  struct StepResult {
    const Observation& observation;
    double reward;
    bool terminated;
    bool truncated;
    const StepInfo& info;
  };
  // action: action_size() values (UAV-major: dx0, dy0, dz0, dx1, ...).
  // Throws std::logic_error before Reset or after the episode ended,
  // std::invalid_argument for a wrong size or non-finite values.
  StepResult Step(const float* action, int size);

  int action_size() const { return 3 * num_uavs_; }
  std::pair<int, int> map_shape() const;
  int vector_size() const;
  // Channels stacked along the map's rows: map_shape() is (channels * H, W),
  // channel c in rows [c * H, (c + 1) * H). 1 for every mode but raw with
  // env.observation.channels.
  int map_channels() const;
  int num_uavs() const { return num_uavs_; }
  bool needs_reset() const { return needs_reset_; }

  const Config& config() const { return config_; }
  // env.action.base for the following steps: "none" (the action is the
  // move) or "oracle_hint" (needs env.observation.oracle_hint).
  // std::invalid_argument naming env.action.base for another value.
  void set_action_base(const std::string& base);
  // While one lives, env's actions are moves (env.action.base "none"); its
  // destructor gives the env's own base back, which cannot fail. The
  // baselines (baselines.hpp) fly moves, not corrections of a hint.
  class PlainMoves {
   public:
    explicit PlainMoves(Environment& env);
    ~PlainMoves();
    PlainMoves(const PlainMoves&) = delete;
    PlainMoves& operator=(const PlainMoves&) = delete;

   private:
    Environment& env_;
    std::string base_;
  };
  // The terrain of the current scenario: member terrain_index() of the pool
  // (env.terrain.pool_size; 0 when there is one terrain).
  const Terrain& terrain() const { return *terrain_; }
  int terrain_index() const { return terrain_index_; }
  int terrain_pool_size() const { return static_cast<int>(terrains_.size()); }
  const RadioModel& radio() const { return radio_; }
  const Scenario& scenario() const { return scenario_; }
  const Observation& observation() const { return obs_; }
  const StepInfo& info() const { return info_; }
  // The last raw coverage map (dBm, best server over UAVs), row-major.
  const std::vector<float>& coverage_map() const { return map_dbm_; }
  // nullptr in the raw observation mode.
  const MapCompressor* compressor() const { return compressor_.get(); }

  // Checkpoint state, written at an episode boundary (needs_reset()): the
  // episode random stream and the compressor (basis and maps not fitted
  // yet). Terrain, per-run scenario and warm-up follow from the config, so
  // a new Environment of the same config plus LoadState continues exactly
  // where the saved one stood. LoadState throws uavrelay::Error naming
  // `source` for a corrupt state or one written for another config;
  // SaveState throws std::logic_error in the middle of an episode.
  std::string SaveState() const;
  void LoadState(const std::string& bytes, const std::string& source);

  // The power terms for UAVs at the given positions over the current
  // scenario (no state change); the scenario oracle calls this.
  PowerEvaluation EvaluatePower(const std::vector<Point3>& uavs) const;
  // The same for users at `users` instead of the scenario's (a what-if:
  // e.g. the positions the observation shows); std::invalid_argument names
  // users[j] for a point off the terrain.
  PowerEvaluation EvaluatePower(const std::vector<Point3>& uavs,
                                const std::vector<Point3>& users) const;

 private:
  // env_terrain_pool.cpp
  void BuildTerrain();
  void BuildTilePool(int members);
  void PickTerrain(std::mt19937_64& rng);
  // env_scenario.cpp
  void DrawScenario(std::mt19937_64& rng);
  void DrawUsers(std::mt19937_64& rng, int count, double spread);
  void PlaceUavs(std::mt19937_64& rng);
  void WarmUpCompressor(std::uint64_t warmup_seed);
  // env_mobility.cpp: per-user motion state at a reset, the users' moves
  // of a step, the observation's error on their positions, and the hold of
  // moves that break env.uavs.min_separation_m (true when one was held).
  struct UserMotion {
    double speed = 0.0, direction = 0.0;            // m/s, rad
    double mean_speed = 0.0, mean_direction = 0.0;  // Gauss-Markov
    double waypoint_x = 0.0, waypoint_y = 0.0, pause_left = 0.0;
  };
  void StartMotion();
  void MoveUsers();
  void MoveWaypoint(Point3* user, UserMotion* m);
  void MoveGaussMarkov(Point3* user, UserMotion* m);
  void DrawUserNoise();
  void ObserveUsers();
  bool HoldSeparated();
  // env.cpp
  // Both Resets; `start` (validated) replaces the drawn UAV positions.
  const Observation& StartEpisode(std::optional<std::uint64_t> seed,
                                  const std::vector<Point3>* start);
  void RequireAction(const float* action, int size) const;
  void UpdateCoverage();  // map_dbm_, info_.power, info_.coverage
  void Observe();
  // env_channels.cpp: the raw map's channels into obs_.map.
  void RenderChannels();
  void RenderChannel(const std::string& channel, float* out) const;
  bool plain_map() const;  // channels [coverage], not centred
  // env_vector.cpp: the vector part into obs_.vector, absolute or relative,
  // with env.observation.vector_history previous frames; one frame at `out`.
  void ObserveVector();
  void WriteVectorFrame(float* out);
  // env_hint.cpp: the oracle hint's position for the observed users (led,
  // searched globally or among the reachable moves), kept in hint_ for the
  // next Step's env.action.base; the reachable search's sampled errors.
  const Point3& OracleHint();
  Point3 ReachableHint(double reference_dbm, const Point3& global_answer);
  void DrawHintSamples();
  // env_reward.cpp: EvaluatePower without validation or allocation once
  // `out` has its sizes; `scratch` is reused across calls.
  void EvaluatePowerInto(const std::vector<Point3>& uavs, PathProfile* scratch,
                         PowerEvaluation* out) const;
  void EvaluatePowerInto(const std::vector<Point3>& uavs, const std::vector<Point3>& users,
                         PathProfile* scratch, PowerEvaluation* out) const;
  // Mean 3-D distance (heights above sea level) from a UAV to the users.
  double MeanUserDistance(const Point3& uav) const;
  // overshoot: the largest attempted move past a bound over UAVs and axes,
  // as a fraction of that axis's maximum step (0 inside the bounds).
  RewardTerms ScoreStep(bool out_of_bounds, double overshoot) const;

  Config config_;
  int num_uavs_ = 1;
  double area_m_ = 0.0;               // terrain side; bounds and normalisation
  std::vector<Terrain> terrains_;     // the pool (one member without one)
  const Terrain* terrain_ = nullptr;  // &terrains_[terrain_index_]
  int terrain_index_ = 0;
  RadioModel radio_;
  double log10_carrier_ = 0.0, wavelength_m_ = 0.0;
  CoverageOptions coverage_options_;
  std::unique_ptr<MapCompressor> compressor_;
  Scenario scenario_;
  Scenario run_scenario_;  // the per-run draw (BS, users), restored by Reset
  std::mt19937_64 scenario_rng_, episode_rng_;
  // With env.scenario.split set: the per-episode layout stream of the split.
  std::mt19937_64 layout_rng_;
  // The observation error's stream (env.observation.user_noise_m) and the
  // per-user motion state and offsets.
  std::mt19937_64 noise_rng_;
  std::vector<UserMotion> motion_;
  std::vector<Point3> noise_offsets_;
  // Channel work space: C maps of g x g.
  std::vector<float> channel_maps_;
  std::vector<Point3> centres_;  // clustered layout's centres
  std::vector<float> map_dbm_;
  Observation obs_;
  StepInfo info_;
  // Step work space: UAV positions and mean user distances before the move.
  std::vector<Point3> previous_uavs_;
  Point3 hint_{};  // the last observation's oracle hint (env.observation.oracle_hint)
  // The observed users one step earlier (the reset's at a reset), and the
  // hint's users led by env.observation.oracle_hint_lead.
  std::vector<Point3> previous_observed_, hint_users_;
  // The reachable search's errors (samples x users.count), candidates,
  // sampled users and counts.
  std::vector<Point3> hint_offsets_, hint_candidates_, hint_sample_;
  std::vector<int> hint_hits_;
  std::vector<double> hint_sum_dbm_;
  PowerEvaluation hint_eval_;
  std::vector<double> distance_before_;
  std::vector<int> user_order_;  // relative vector: users by power, weakest first
  PathProfile scratch_;
  int step_ = 0;
  bool needs_reset_ = true;
  bool episode_ended_ = false;
};

// r3 "normalised_cell_min": over the UAVs that serve at least one user,
// the mean of the weakest served user's power on the observation scale
// ((P - min_dbm) * inv_span); 0 when no UAV serves anyone. With one UAV it
// is "normalised_min".
double CellMinR3(const std::vector<double>& user_dbm, const std::vector<int>& server,
                 std::size_t n_uavs, double min_dbm, double inv_span);

// r1 on a step that stays inside the bounds: 1 (step, graded) or 0
// (overshoot); what hovering earns from r1.
double InBoundsR1(const RewardConfig& reward);

// A 64-bit seed for stream `stream` of run seed `seed` (SplitMix64), so that
// streams are independent and stable across versions.
std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t stream);

}  // namespace uavrelay
