// BestPosition (oracle.hpp): coarse-to-fine grid search of relay positions,
// coordinate ascent over several UAVs or the joint pair search for two
// (oracle_joint.cpp), candidates evaluated on OpenMP threads. The incumbent is kept unless a
// candidate is strictly better, so no refinement or sweep can worsen the objective, and the choice
// (ties go to the incumbent, then to the lowest candidate index) does not depend on the thread
// count.
#include "uavrelay/env/oracle.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "env/oracle_search.hpp"
#include "uavrelay/error.hpp"
#include "uavrelay/thread_limits.hpp"

namespace uavrelay {

namespace {

using oracle_internal::Better;
using oracle_internal::Objective;
using oracle_internal::ParseObjective;
using oracle_internal::Score;
using oracle_internal::ScoreOf;
using oracle_internal::Separated;

void RequireAtLeast(const char* name, int value, int minimum) {
  if (value < minimum) {
    throw std::invalid_argument(std::string(name) + ": must be >= " + std::to_string(minimum) +
                                ", got " + std::to_string(value));
  }
}

void RequireAtMost(const char* name, int value, int maximum) {
  if (value > maximum) {
    throw std::invalid_argument(std::string(name) + ": must be <= " + std::to_string(maximum) +
                                ", got " + std::to_string(value));
  }
}

// n points spanning [lo, hi] (n >= 2), the window first shifted to lie
// inside [min, max] when it is narrower.
std::vector<double> AxisPoints(double lo, double hi, int n, double min, double max) {
  if (hi - lo < max - min) {
    if (lo < min) {
      hi += min - lo;
      lo = min;
    }
    if (hi > max) {
      lo -= hi - max;
      hi = max;
    }
  }
  lo = std::max(lo, min);
  hi = std::min(hi, max);
  std::vector<double> points(n);
  for (int k = 0; k < n; ++k) {
    points[k] = k + 1 == n ? hi : lo + (hi - lo) * k / (n - 1);
  }
  return points;
}

void ValidateOptions(const OracleOptions& options) {
  RequireAtLeast("grid_xy", options.grid_xy, 2);
  RequireAtLeast("grid_z", options.grid_z, 1);
  RequireAtLeast("refinements", options.refinements, 0);
  RequireAtLeast("sweeps", options.sweeps, 1);
  // Upper bounds: the candidate lists are grid_xy^2 * grid_z points (2^31
  // per axis was std::bad_alloc), and 2^31 refinements or sweeps never end.
  RequireAtMost("grid_xy", options.grid_xy, 1000);
  RequireAtMost("grid_z", options.grid_z, 1000);
  RequireAtMost("refinements", options.refinements, 64);
  RequireAtMost("sweeps", options.sweeps, 1000);
  const std::int64_t points = std::int64_t{options.grid_xy} * options.grid_xy * options.grid_z;
  if (points > 10000000) {
    throw std::invalid_argument(
        "grid_xy, grid_z: grid_xy^2 * grid_z must be <= 10000000 "
        "candidate points, got " +
        std::to_string(options.grid_xy) + "^2 * " + std::to_string(options.grid_z) + " = " +
        std::to_string(points));
  }
  RequireThreadCount("num_threads", options.num_threads);
  if (options.method != "sweep" && options.method != "joint") {
    throw std::invalid_argument("method: must be sweep or joint, got \"" + options.method + "\"");
  }
}

// What one search reads: the env, the options, and the box searched.
struct Search {
  const Environment& env;
  const OracleOptions& options;
  Objective objective;
  int threads;
  const std::optional<double>& backhaul_min;
  double area, zmin, zmax;
  const std::vector<Point3>& users;  // the scenario's, or options.users
};

// A window of the search: the centre and the half-widths of the box.
struct Window {
  Point3 centre;
  double half_x, half_z;
};

// The grid of candidate positions of one window, x fastest, then y, then z;
// with grid_z 1 every candidate keeps the height `kept_z`.
void GridCandidates(const Search& search, const Window& w, double kept_z,
                    std::vector<Point3>* candidates) {
  const OracleOptions& o = search.options;
  const std::vector<double> xs =
      AxisPoints(w.centre.x - w.half_x, w.centre.x + w.half_x, o.grid_xy, 0.0, search.area);
  const std::vector<double> ys =
      AxisPoints(w.centre.y - w.half_x, w.centre.y + w.half_x, o.grid_xy, 0.0, search.area);
  std::vector<double> zs;
  if (o.grid_z == 1) {
    zs = {kept_z};  // the height is not searched
  } else {
    zs = AxisPoints(w.centre.z - w.half_z, w.centre.z + w.half_z, o.grid_z, search.zmin,
                    search.zmax);
  }
  candidates->clear();
  for (double z : zs) {
    for (double y : ys) {
      for (double x : xs) candidates->push_back({x, y, z});
    }
  }
}

// The powers of `incumbent` with UAV u moved to each candidate, on the
// search's threads; the first candidate's error (in candidate order) is
// rethrown. A candidate closer than the minimum separation to another UAV
// is not evaluated (*allowed false).
void EvaluateCandidates(const Search& search, const std::vector<Point3>& incumbent, int u,
                        const std::vector<Point3>& candidates, std::vector<PowerEvaluation>* powers,
                        std::vector<char>* allowed) {
  const int n = static_cast<int>(candidates.size());
  powers->assign(n, PowerEvaluation{});
  allowed->assign(n, 1);
  std::vector<std::exception_ptr> errors(n, nullptr);
#pragma omp parallel num_threads(search.threads)
  {
    std::vector<Point3> trial = incumbent;
#pragma omp for schedule(dynamic, 8)
    for (int k = 0; k < n; ++k) {
      try {
        trial[u] = candidates[k];
        for (std::size_t v = 0; v < trial.size(); ++v) {
          if (static_cast<int>(v) != u && !Separated(search.env, trial[u], trial[v])) {
            (*allowed)[k] = 0;
          }
        }
        if (!(*allowed)[k]) continue;
        (*powers)[k] = search.env.EvaluatePower(trial, search.users);
      } catch (...) {
        errors[k] = std::current_exception();
      }
    }
  }
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

// The coarse grid's window: the whole box.
Window CoarseWindow(const Search& search) {
  return {{0.5 * search.area, 0.5 * search.area, 0.5 * (search.zmin + search.zmax)},
          0.5 * search.area,
          0.5 * (search.zmax - search.zmin)};
}

// The window of refinement `level` (>= 1) around `centre`: each level spans
// twice the previous grid's spacing per axis.
Window RefinedWindow(const Search& search, int level, const Point3& centre) {
  const OracleOptions& o = search.options;
  Window w = CoarseWindow(search);
  for (int l = 0; l < level; ++l) {
    w.half_x = 2.0 * w.half_x / (o.grid_xy - 1);
    if (o.grid_z > 1) w.half_z = 2.0 * w.half_z / (o.grid_z - 1);
  }
  w.centre = centre;
  return w;
}

// Coarse-to-fine search of UAV u with the others fixed, from level
// `first_level`: 0 is the coarse grid over the whole box, then
// `refinements` finer windows around the best. Updates *result and *best
// when a candidate is strictly better.
void SearchUav(const Search& search, int u, int first_level, OracleResult* result, Score* best) {
  const OracleOptions& o = search.options;
  Window w =
      first_level == 0 ? CoarseWindow(search) : RefinedWindow(search, first_level, result->uavs[u]);
  std::vector<Point3> candidates;
  std::vector<PowerEvaluation> powers;
  std::vector<char> allowed;
  for (int level = first_level; level <= o.refinements; ++level) {
    GridCandidates(search, w, result->uavs[u].z, &candidates);
    const int n = static_cast<int>(candidates.size());
    EvaluateCandidates(search, result->uavs, u, candidates, &powers, &allowed);
    result->evaluations += n;
    for (int k = 0; k < n; ++k) {
      if (!allowed[k]) continue;
      const Score s = ScoreOf(powers[k], search.objective, search.backhaul_min);
      if (Better(s, *best)) {
        *best = s;
        result->uavs[u] = candidates[k];
        result->power = std::move(powers[k]);
      }
    }
    // The next window spans twice this grid's spacing per axis, centred on
    // the best point so far.
    w.half_x = 2.0 * w.half_x / (o.grid_xy - 1);
    if (o.grid_z > 1) w.half_z = 2.0 * w.half_z / (o.grid_z - 1);
    w.centre = result->uavs[u];
  }
}

// The joint search of two UAVs over pairs of coarse-grid positions, each
// UAV's list with its current position added (so the answer is never worse
// than a sweep's on the same grid, which may keep a UAV there); takes the
// pair when it is strictly better than *best.
void SearchPair(const Search& search, OracleResult* result, Score* best) {
  std::vector<Point3> grid0, grid1;
  GridCandidates(search, CoarseWindow(search), result->uavs[0].z, &grid0);
  GridCandidates(search, CoarseWindow(search), result->uavs[1].z, &grid1);
  grid0.push_back(result->uavs[0]);
  grid1.push_back(result->uavs[1]);
  const oracle_internal::PairChoice pair =
      oracle_internal::BestPair(search.env, search.users, grid0, grid1, search.objective,
                                search.backhaul_min, search.threads);
  result->evaluations += static_cast<int>(grid0.size() + grid1.size());
  if (pair.second < 0 || !Better(pair.score, *best)) return;
  *best = pair.score;
  result->uavs[0] = grid0[pair.first];
  result->uavs[1] = grid1[pair.second];
  result->power = search.env.EvaluatePower(result->uavs, search.users);
}

}  // namespace

OracleResult BestPosition(const Environment& env, const OracleOptions& options) {
  ValidateOptions(options);
  const EnvConfig& cfg = env.config().env;
  const int n_uavs = env.num_uavs();
  if (options.method == "joint" && n_uavs > 2) {
    throw std::invalid_argument(
        "method: joint searches pairs of positions, for at most 2 UAVs; this environment has " +
        std::to_string(n_uavs) + " (use sweep)");
  }
  const std::vector<Point3>& users = options.users ? *options.users : env.scenario().users;
  const Search search{env,
                      options,
                      ParseObjective(options.objective),
                      options.num_threads > 0 ? options.num_threads : omp_get_max_threads(),
                      cfg.reward.backhaul_min_dbm,
                      env.terrain().size_m(),
                      cfg.uavs.min_height_m,
                      cfg.uavs.max_height_m,
                      users};

  OracleResult result;
  result.uavs = env.scenario().uavs;
  result.power = env.EvaluatePower(result.uavs, users);
  Score best = ScoreOf(result.power, search.objective, search.backhaul_min);
  result.evaluations = 1;
  if (options.method == "joint" && n_uavs == 2) {
    // Exact over pairs of the coarse grid, then each UAV's refinements.
    SearchPair(search, &result, &best);
    for (int sweep = 0; sweep < options.sweeps; ++sweep) {
      for (int u = 0; u < n_uavs; ++u) SearchUav(search, u, 1, &result, &best);
    }
  } else {
    const int sweeps = n_uavs > 1 ? options.sweeps : 1;
    for (int sweep = 0; sweep < sweeps; ++sweep) {
      for (int u = 0; u < n_uavs; ++u) SearchUav(search, u, 0, &result, &best);
    }
  }

  result.objective = best.objective;
  result.feasible = best.feasible;
  const RewardConfig& reward = cfg.reward;
  // At the oracle's own position "within_oracle" is always within its margin.
  const double r3 = reward.r3 == "within_oracle" ? 1.0 : result.power.r3;
  result.hover_reward = reward.c1 * InBoundsR1(reward) + reward.c3 * r3;
  if (!best.feasible) result.hover_reward -= reward.backhaul_penalty;
  return result;
}

}  // namespace uavrelay
