// Reference policies that every trained agent is measured against: a
// uniform random policy, hovering at the start (the zero action), and the
// scripted oracle flight (fly to the scenario oracle's position at full
// speed per axis, then hover). None of them learns, so a learner that ends
// below hovering has learned nothing useful, and the oracle flight is what
// a policy that knows the best position can earn from the start state.
//
// Episodes use Reset seeds EvaluationResetSeed(run seed, i), the seeds of the
// trainer's greedy evaluations (stream 104 of DeriveSeed), so baseline and
// evaluation returns are for the same episodes. The oracle (oracle.hpp) is
// searched anew after every Reset, for the episode's own scenario, with
// objective "min_power" (the paper's problem P1) unless options say
// otherwise.
//
// The baselines fly moves: an env with env.action.base "oracle_hint" runs
// them with the base off, and gets it back after.
//
// Oracle flight action per UAV and axis: clamp((target - position) /
// max step, -1, 1), with max step env.movement.max_horizontal_m for x, y and
// max_vertical_m for z: full speed until the last partial step, then 0.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "uavrelay/env/env.hpp"
#include "uavrelay/env/oracle.hpp"
#include "uavrelay/terrain/geometry.hpp"

namespace uavrelay {

// "random", "hover", "oracle_flight".
const std::vector<std::string>& BaselinePolicies();

struct BaselineOptions {
  int episodes = 1;               // >= 1
  std::uint64_t seed_offset = 0;  // episode i uses EvaluationResetSeed(seed, offset + i)
  std::uint64_t random_seed = 0;  // the random policy's action stream
  OracleOptions oracle;           // objective "min_power" by default
};

struct BaselineEpisode {
  std::uint64_t seed = 0;  // Reset seed
  int steps = 0;
  double episode_return = 0.0;
  double mean_r1 = 0.0;             // fraction of steps inside the bounds
  double min_user_power_dbm = 0.0;  // at the last step
  std::vector<Point3> final_uavs;
};

struct BaselineResult {
  std::string policy;
  std::vector<BaselineEpisode> episodes;
  double mean_return = 0.0;
  double mean_min_user_power_dbm = 0.0;
};

struct Baselines {
  BaselineResult random, hover, oracle_flight;
  // The oracle's target of the last episode and its weakest user's power.
  std::vector<Point3> oracle_uavs;
  double oracle_min_user_power_dbm = 0.0;
};

// The Reset seed of evaluation episode i of a run (as the trainer's).
std::uint64_t EvaluationResetSeed(std::uint64_t run_seed, std::int64_t episode_index);

// The oracle flight's action towards `targets` (one per UAV) from env's
// current UAV positions; action_size() values.
std::vector<float> OracleFlightAction(const Environment& env, const std::vector<Point3>& targets);

// One policy ("random", "hover" or "oracle_flight") for options.episodes
// episodes of env (which is reset; its PCA state is unchanged except for
// the partial fits of env.pca.fit_while_acting). std::invalid_argument for
// an unknown policy or bad options.
BaselineResult RunBaseline(Environment& env, const std::string& policy,
                           const BaselineOptions& options = {});

// All three.
Baselines RunBaselines(Environment& env, const BaselineOptions& options = {});

}  // namespace uavrelay
