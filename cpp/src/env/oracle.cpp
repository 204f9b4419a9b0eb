// BestPosition (oracle.hpp): coarse-to-fine grid search of relay positions,
// coordinate ascent over several UAVs, candidates evaluated on OpenMP
// threads. The incumbent is kept unless a candidate is strictly better, so
// no refinement or sweep can worsen the objective, and the choice (ties go
// to the incumbent, then to the lowest candidate index) does not depend on
// the thread count.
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

#include "uavrelay/error.hpp"
#include "uavrelay/thread_limits.hpp"

namespace uavrelay {

namespace {

enum class Objective { kR3, kMinPower, kMeanPower };

Objective ParseObjective(const std::string& name) {
  if (name == "r3") return Objective::kR3;
  if (name == "min_power") return Objective::kMinPower;
  if (name == "mean_power") return Objective::kMeanPower;
  throw std::invalid_argument("objective: must be r3, min_power or mean_power, got \"" + name +
                              "\"");
}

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

// What a candidate scores: eligibility first, then the objective; among
// ineligible candidates, the smallest backhaul shortfall.
struct Score {
  bool feasible = true;
  double objective = -std::numeric_limits<double>::infinity();
  double margin = 0.0;  // min over UAVs of backhaul - backhaul_min_dbm
};

bool Better(const Score& a, const Score& b) {
  if (a.feasible != b.feasible) return a.feasible;
  if (!a.feasible && a.margin != b.margin) return a.margin > b.margin;
  return a.objective > b.objective;
}

Score ScoreOf(const PowerEvaluation& p, Objective objective,
              const std::optional<double>& backhaul_min_dbm) {
  Score s;
  switch (objective) {
    case Objective::kR3:
      s.objective = p.r3;
      break;
    case Objective::kMinPower:
      s.objective = p.min_user_power_dbm;
      break;
    case Objective::kMeanPower:
      s.objective = p.mean_user_power_dbm;
      break;
  }
  if (backhaul_min_dbm) {
    double worst = std::numeric_limits<double>::infinity();
    for (double b : p.backhaul_power_dbm) worst = std::min(worst, b);
    s.margin = worst - *backhaul_min_dbm;
    s.feasible = s.margin >= 0.0;
  }
  return s;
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
}

// What one search reads: the env, the options, and the box searched.
struct Search {
  const Environment& env;
  const OracleOptions& options;
  Objective objective;
  int threads;
  const std::optional<double>& backhaul_min;
  double area, zmin, zmax;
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
// rethrown.
void EvaluateCandidates(const Search& search, const std::vector<Point3>& incumbent, int u,
                        const std::vector<Point3>& candidates,
                        std::vector<PowerEvaluation>* powers) {
  const int n = static_cast<int>(candidates.size());
  powers->assign(n, PowerEvaluation{});
  std::vector<std::exception_ptr> errors(n, nullptr);
#pragma omp parallel num_threads(search.threads)
  {
    std::vector<Point3> trial = incumbent;
#pragma omp for schedule(dynamic, 8)
    for (int k = 0; k < n; ++k) {
      try {
        trial[u] = candidates[k];
        (*powers)[k] = search.env.EvaluatePower(trial);
      } catch (...) {
        errors[k] = std::current_exception();
      }
    }
  }
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

// Coarse-to-fine search of UAV u with the others fixed: the coarse grid
// over the whole box, then `refinements` finer windows around the best.
// Updates *result and *best when a candidate is strictly better.
void SearchUav(const Search& search, int u, OracleResult* result, Score* best) {
  const OracleOptions& o = search.options;
  Window w{{0.5 * search.area, 0.5 * search.area, 0.5 * (search.zmin + search.zmax)},
           0.5 * search.area,
           0.5 * (search.zmax - search.zmin)};
  std::vector<Point3> candidates;
  std::vector<PowerEvaluation> powers;
  for (int level = 0; level <= o.refinements; ++level) {
    GridCandidates(search, w, result->uavs[u].z, &candidates);
    const int n = static_cast<int>(candidates.size());
    EvaluateCandidates(search, result->uavs, u, candidates, &powers);
    result->evaluations += n;
    for (int k = 0; k < n; ++k) {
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

}  // namespace

OracleResult BestPosition(const Environment& env, const OracleOptions& options) {
  ValidateOptions(options);
  const EnvConfig& cfg = env.config().env;
  const Search search{env,
                      options,
                      ParseObjective(options.objective),
                      options.num_threads > 0 ? options.num_threads : omp_get_max_threads(),
                      cfg.reward.backhaul_min_dbm,
                      env.terrain().size_m(),
                      cfg.uavs.min_height_m,
                      cfg.uavs.max_height_m};
  const int n_uavs = env.num_uavs();

  OracleResult result;
  result.uavs = env.scenario().uavs;
  result.power = env.EvaluatePower(result.uavs);
  Score best = ScoreOf(result.power, search.objective, search.backhaul_min);
  result.evaluations = 1;
  const int sweeps = n_uavs > 1 ? options.sweeps : 1;
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    for (int u = 0; u < n_uavs; ++u) SearchUav(search, u, &result, &best);
  }

  result.objective = best.objective;
  result.feasible = best.feasible;
  const RewardConfig& reward = cfg.reward;
  result.hover_reward = reward.c1 * InBoundsR1(reward) + reward.c3 * result.power.r3;
  if (!best.feasible) result.hover_reward -= reward.backhaul_penalty;
  return result;
}

}  // namespace uavrelay
