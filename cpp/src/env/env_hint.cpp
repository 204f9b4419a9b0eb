// Environment (env.hpp): the oracle hint (env.observation.oracle_hint), the
// position a residual policy's move is based on (env.action.base).
//
// Its users are the observed ones, led by env.observation.oracle_hint_lead
// steps at constant velocity (each user plus lead times its last step's
// observed displacement, clipped to the area). Two searches
// (env.observation.oracle_hint_search):
//   global     BestPosition (default options, one thread) for those users:
//              the per-step oracle, wherever it is;
//   reachable  a one-step lookahead under the users' uncertainty: among
//              the moves of one step (oracle_hint_moves points per
//              horizontal axis from -1 to 1 of the maximum, and -1, 0, 1
//              of the vertical one; positions clipped to the bounds), the
//              one that keeps the weakest user within oracle_hint_margin_db
//              of the global answer's power in the most of
//              oracle_hint_samples sampled futures (the led users plus a
//              Gaussian error of oracle_hint_spread_m per horizontal axis),
//              ties (moves within oracle_hint_tie_hits futures of the
//              most) by oracle_hint_ties: the highest mean weakest-user
//              power, or the move nearest the global answer for the led
//              users, then the first in order. A position near the peak that a small error in the
//              prediction ruins loses to one that stays good, which is what
//              the share of steps within 3 dB rewards. The errors are drawn
//              once per environment (DeriveSeed stream 10): the same
//              quadrature every step, and no state to save.
#include <algorithm>
#include <chrono>
#include <cstdint>

#include "random_bits.hpp"
#include "uavrelay/env/env.hpp"
#include "uavrelay/env/oracle.hpp"

namespace uavrelay {
namespace {

constexpr std::uint64_t kHintSampleStream = 10;

double Clamp(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }

double Weakest(const PowerEvaluation& p) {
  return *std::min_element(p.user_power_dbm.begin(), p.user_power_dbm.end());
}

}  // namespace

void Environment::DrawHintSamples() {
  const ObservationConfig& o = config_.env.observation;
  hint_offsets_.clear();
  if (!o.oracle_hint || o.oracle_hint_search != "reachable") return;
  std::mt19937_64 rng(DeriveSeed(static_cast<std::uint64_t>(config_.seed), kHintSampleStream));
  const std::size_t n = static_cast<std::size_t>(o.oracle_hint_samples) * config_.env.users.count;
  hint_offsets_.resize(n);
  for (Point3& e : hint_offsets_) {
    e.x = o.oracle_hint_spread_m * internal::StandardNormal(rng);
    e.y = o.oracle_hint_spread_m * internal::StandardNormal(rng);
  }
}

const Point3& Environment::OracleHint() {
  const auto start = std::chrono::steady_clock::now();
  OracleOptions options;
  options.num_threads = 1;  // vector envs already step in parallel
  const ObservationConfig& o = config_.env.observation;
  const std::vector<Point3>& now = scenario_.observed_users;
  hint_users_ = now;
  if (o.oracle_hint_lead > 0.0 && previous_observed_.size() == now.size()) {
    for (std::size_t j = 0; j < now.size(); ++j) {
      const double lead = o.oracle_hint_lead;
      hint_users_[j].x =
          Clamp(now[j].x + lead * (now[j].x - previous_observed_[j].x), 0.0, area_m_);
      hint_users_[j].y =
          Clamp(now[j].y + lead * (now[j].y - previous_observed_[j].y), 0.0, area_m_);
    }
  }
  options.users = hint_users_;
  const OracleResult global = BestPosition(*this, options);
  hint_ = o.oracle_hint_search == "reachable"
              ? ReachableHint(Weakest(global.power) - o.oracle_hint_margin_db, global.uavs[0])
              : global.uavs[0];
  info_.hint_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return hint_;
}

Point3 Environment::ReachableHint(double reference_dbm, const Point3& global_answer) {
  const ObservationConfig& o = config_.env.observation;
  const EnvConfig& env = config_.env;
  const Point3& me = scenario_.uavs[0];
  const int n = o.oracle_hint_moves;
  hint_candidates_.clear();
  for (int ix = 0; ix < n; ++ix) {
    for (int iy = 0; iy < n; ++iy) {
      for (int iz = -1; iz <= 1; ++iz) {
        const double fx = -1.0 + 2.0 * ix / (n - 1), fy = -1.0 + 2.0 * iy / (n - 1);
        hint_candidates_.push_back({Clamp(me.x + fx * env.movement.max_horizontal_m, 0.0, area_m_),
                                    Clamp(me.y + fy * env.movement.max_horizontal_m, 0.0, area_m_),
                                    Clamp(me.z + iz * env.movement.max_vertical_m,
                                          env.uavs.min_height_m, env.uavs.max_height_m)});
      }
    }
  }
  const std::size_t c = hint_candidates_.size(), users = hint_users_.size();
  hint_hits_.assign(c, 0);
  hint_sum_dbm_.assign(c, 0.0);
  std::vector<Point3> one(1);
  for (int k = 0; k < o.oracle_hint_samples; ++k) {
    hint_sample_ = hint_users_;
    for (std::size_t j = 0; j < users; ++j) {
      const Point3& e = hint_offsets_[k * static_cast<std::size_t>(env.users.count) + j];
      hint_sample_[j].x = Clamp(hint_sample_[j].x + e.x, 0.0, area_m_);
      hint_sample_[j].y = Clamp(hint_sample_[j].y + e.y, 0.0, area_m_);
    }
    for (std::size_t i = 0; i < c; ++i) {
      one[0] = hint_candidates_[i];
      EvaluatePowerInto(one, hint_sample_, &scratch_, &hint_eval_);
      const double weakest = Weakest(hint_eval_);
      hint_hits_[i] += weakest >= reference_dbm ? 1 : 0;
      hint_sum_dbm_[i] += weakest;
    }
  }
  const int most = *std::max_element(hint_hits_.begin(), hint_hits_.end());
  const bool nearest = o.oracle_hint_ties == "nearest";
  std::size_t best = c;
  double best_key = 0.0;
  for (std::size_t i = 0; i < c; ++i) {
    if (hint_hits_[i] < most - o.oracle_hint_tie_hits) continue;
    const Point3& p = hint_candidates_[i];
    // Larger is better: minus the squared distance, or the summed power.
    const double key = nearest ? -((p.x - global_answer.x) * (p.x - global_answer.x) +
                                   (p.y - global_answer.y) * (p.y - global_answer.y) +
                                   (p.z - global_answer.z) * (p.z - global_answer.z))
                               : hint_sum_dbm_[i];
    if (best == c || key > best_key) best = i, best_key = key;
  }
  return hint_candidates_[best];
}

}  // namespace uavrelay
