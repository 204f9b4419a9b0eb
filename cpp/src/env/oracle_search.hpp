// Internal to the oracle (oracle.cpp, oracle_joint.cpp): the objective,
// how a candidate scores, and the exhaustive search over pairs of grid
// positions for two UAVs.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "uavrelay/env/env.hpp"

namespace uavrelay::oracle_internal {

enum class Objective { kR3, kMinPower, kMeanPower };
Objective ParseObjective(const std::string& name);

// What a candidate scores: eligibility first, then the objective; among
// ineligible candidates, the smallest backhaul shortfall.
struct Score {
  bool feasible = true;
  double objective = -std::numeric_limits<double>::infinity();
  double margin = 0.0;  // min over UAVs of backhaul - backhaul_min_dbm
};
bool Better(const Score& a, const Score& b);
Score ScoreOf(const PowerEvaluation& p, Objective objective,
              const std::optional<double>& backhaul_min_dbm);

// Whether two UAV positions keep env.uavs.min_separation_m (3-D, heights
// above sea level, as the environment's hold); always true when it is 0.
bool Separated(const Environment& env, const Point3& p, const Point3& q);

struct PairChoice {
  int first = -1, second = -1;  // candidate indices; -1: no eligible pair
  Score score;
};

// The best pair (first from candidates0, second from candidates1) for
// `users`, exhaustively: each candidate is evaluated alone once, and a
// pair's user powers are the per-user maxima (best server), as
// Environment::EvaluatePower computes them. Pairs closer than the minimum
// separation are skipped; ties go to the lowest (first, second) in
// row-major order, whatever the thread count.
PairChoice BestPair(const Environment& env, const std::vector<Point3>& users,
                    const std::vector<Point3>& candidates0, const std::vector<Point3>& candidates1,
                    Objective objective, const std::optional<double>& backhaul_min_dbm,
                    int threads);

}  // namespace uavrelay::oracle_internal
