// The scenario oracle: the best relay position for the current scenario,
// the upper bound that trained agents are compared against.
//
// A grid search over 3-D relay positions (x, y over the area, z over
// [min_height_m, max_height_m] above ground): a coarse grid, then
// `refinements` finer grids of the same size centred on the best point so
// far, each spanning twice the previous grid's spacing per axis. The
// objective is one of
//   "min_power"   the weakest user's received power (dBm; default: P1 of
//                 the paper maximises the users' received power),
//   "r3"          the reward's power term r3 (env.reward.r3; as printed it
//                 favours equal powers over strong ones, docs/env.md),
//   "mean_power"  the users' mean received power (dBm),
// and a backhaul constraint (reward.backhaul_min_dbm) when configured makes
// positions that violate it ineligible. The search starts from the env's
// current UAV positions and keeps them unless a candidate is strictly
// better, so the result is never worse than the start, and a refinement
// never worsens it. With several UAVs, method "sweep" searches each UAV in
// turn with the others fixed (coordinate ascent, `sweeps` rounds: fast,
// but it can stop short of the joint optimum); method "joint" (two UAVs)
// searches every pair of coarse-grid positions exhaustively, which is
// exact on that grid (each position is evaluated alone once and a pair's
// user powers are the per-user maxima, the best server; each UAV's current
// position joins its candidates, so no sweep on the same grid does better),
// then refines each UAV as the sweep does. Positions closer than env.uavs.min_separation_m
// to another UAV are never chosen. `users` replaces the scenario's users
// for a what-if search (e.g. the positions the observation shows); the
// result's powers are then for those users.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "uavrelay/env/env.hpp"

namespace uavrelay {

struct OracleOptions {
  int grid_xy = 9;      // points per horizontal axis (in [2, 1000])
  int grid_z = 5;       // points on the height axis (in [1, 1000]; 1: the
                        // heights are kept, not searched); at most 10^7
                        // points grid_xy^2 * grid_z
  int refinements = 3;  // finer grids after the coarse one (in [0, 64])
  int sweeps = 2;       // coordinate-ascent rounds for several UAVs (in [1, 1000])
  std::string objective = "min_power";
  int num_threads = 0;           // 0 = OpenMP's default
  std::string method = "sweep";  // "sweep" or "joint" (at most 2 UAVs)
  std::optional<std::vector<Point3>> users;
};

struct OracleResult {
  std::vector<Point3> uavs;  // best positions
  double objective = 0.0;
  // Whether the positions meet the backhaul constraint (always true without
  // one). When no searched position does, the result is the one closest to
  // meeting it (largest worst-UAV backhaul power).
  bool feasible = true;
  PowerEvaluation power;
  // What a policy hovering there earns per step: c1 * InBoundsR1 + c3 * r3
  // (r2 = 0 without motion), minus the backhaul penalty if it applies.
  double hover_reward = 0.0;
  int evaluations = 0;  // single-position evaluations (the joint search's pairs are not counted)
};

// Searches over env's current scenario (its users and BS). Throws
// std::invalid_argument for bad options.
OracleResult BestPosition(const Environment& env, const OracleOptions& options = {});

}  // namespace uavrelay
