// The oracle's scoring and its exhaustive pair search (oracle_search.hpp).
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "env/oracle_search.hpp"

namespace uavrelay::oracle_internal {

Objective ParseObjective(const std::string& name) {
  if (name == "r3") return Objective::kR3;
  if (name == "min_power") return Objective::kMinPower;
  if (name == "mean_power") return Objective::kMeanPower;
  throw std::invalid_argument("objective: must be r3, min_power or mean_power, got \"" + name +
                              "\"");
}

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

bool Separated(const Environment& env, const Point3& p, const Point3& q) {
  const double min_sep = env.config().env.uavs.min_separation_m;
  if (!(min_sep > 0.0)) return true;
  const Terrain& terrain = env.terrain();
  const double dx = p.x - q.x, dy = p.y - q.y;
  const double dz = (terrain.GroundAt(p.x, p.y) + p.z) - (terrain.GroundAt(q.x, q.y) + q.z);
  return dx * dx + dy * dy + dz * dz >= min_sep * min_sep;
}

namespace {

// Every candidate alone: its users' powers (row-major, candidate x user)
// and its backhaul power, on `threads` threads; the first error (in
// candidate order) is rethrown.
struct Alone {
  std::vector<double> user_dbm;
  std::vector<double> backhaul_dbm;
};

Alone EvaluateAlone(const Environment& env, const std::vector<Point3>& users,
                    const std::vector<Point3>& candidates, int threads) {
  const int n = static_cast<int>(candidates.size());
  const std::size_t m = users.size();
  Alone out{std::vector<double>(n * m), std::vector<double>(n)};
  std::vector<std::exception_ptr> errors(n, nullptr);
#pragma omp parallel for num_threads(threads) schedule(dynamic, 8)
  for (int k = 0; k < n; ++k) {
    try {
      const PowerEvaluation p = env.EvaluatePower({candidates[k]}, users);
      std::copy(p.user_power_dbm.begin(), p.user_power_dbm.end(), out.user_dbm.begin() + k * m);
      out.backhaul_dbm[k] = p.backhaul_power_dbm[0];
    } catch (...) {
      errors[k] = std::current_exception();
    }
  }
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  return out;
}

// The score of a pair from the candidates' powers alone (the objective's
// formulas of Environment::EvaluatePowerInto).
struct PairScorer {
  Objective objective;
  const std::optional<double>& backhaul_min;
  std::size_t users;
  bool normalised_min, cell_min;
  double min_dbm, inv_span;

  Score operator()(const double* a, const double* b, double backhaul_a, double backhaul_b) const {
    const double inf = std::numeric_limits<double>::infinity();
    double lo = inf, sum = 0.0, sum_abs = 0.0, lo_a = inf, lo_b = inf;
    for (std::size_t j = 0; j < users; ++j) {
      const double p = std::fmax(a[j], b[j]);
      lo = std::fmin(lo, p);
      if (b[j] > a[j]) {  // the best server, ties to the first UAV (EvaluatePowerInto)
        lo_b = std::fmin(lo_b, p);
      } else {
        lo_a = std::fmin(lo_a, p);
      }
      sum += p;
      sum_abs += std::fabs(p);
    }
    const double n = static_cast<double>(users);
    Score s;
    if (objective == Objective::kMinPower) {
      s.objective = lo;
    } else if (objective == Objective::kMeanPower) {
      s.objective = sum / n;
    } else if (normalised_min) {
      s.objective = (lo - min_dbm) * inv_span;
    } else if (cell_min) {
      const int cells = (lo_a < inf) + (lo_b < inf);
      const double total =
          (lo_a < inf ? lo_a - min_dbm : 0.0) + (lo_b < inf ? lo_b - min_dbm : 0.0);
      s.objective = cells > 0 ? total * inv_span / cells : 0.0;
    } else {
      s.objective = sum_abs > 0.0 ? lo / (sum_abs / n) : 0.0;
    }
    if (backhaul_min) {
      s.margin = std::fmin(backhaul_a, backhaul_b) - *backhaul_min;
      s.feasible = s.margin >= 0.0;
    }
    return s;
  }
};

}  // namespace

PairChoice BestPair(const Environment& env, const std::vector<Point3>& users,
                    const std::vector<Point3>& candidates0, const std::vector<Point3>& candidates1,
                    Objective objective, const std::optional<double>& backhaul_min_dbm,
                    int threads) {
  const Alone first = EvaluateAlone(env, users, candidates0, threads);
  const Alone second = EvaluateAlone(env, users, candidates1, threads);
  const ObservationConfig& scale = env.config().env.observation;
  const PairScorer score{objective,
                         backhaul_min_dbm,
                         users.size(),
                         env.config().env.reward.r3 == "normalised_min",
                         env.config().env.reward.r3 == "normalised_cell_min",
                         scale.min_dbm,
                         1.0 / (scale.max_dbm - scale.min_dbm)};
  const int n0 = static_cast<int>(candidates0.size());
  const int n1 = static_cast<int>(candidates1.size());
  const std::size_t m = users.size();
  // Per first candidate, its best partner; then the best row, ties to the
  // lowest index, so the answer does not depend on the thread count.
  std::vector<PairChoice> rows(n0);
#pragma omp parallel for num_threads(threads) schedule(dynamic, 4)
  for (int a = 0; a < n0; ++a) {
    PairChoice best;
    for (int b = 0; b < n1; ++b) {
      if (!Separated(env, candidates0[a], candidates1[b])) continue;
      const Score s = score(&first.user_dbm[a * m], &second.user_dbm[b * m], first.backhaul_dbm[a],
                            second.backhaul_dbm[b]);
      if (best.second < 0 || Better(s, best.score)) best = {a, b, s};
    }
    rows[a] = best;
  }
  PairChoice best;
  for (const PairChoice& row : rows) {
    if (row.second < 0) continue;
    if (best.second < 0 || Better(row.score, best.score)) best = row;
  }
  return best;
}

}  // namespace uavrelay::oracle_internal
