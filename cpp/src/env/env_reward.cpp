// Environment (env.hpp): the users' and the backhaul's received powers
// (eqs. 1-4) and the reward terms r1, r2, r3 (eqs. 10-14, as read in
// docs/model.md).
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "uavrelay/env/env.hpp"
#include "uavrelay/env/oracle.hpp"
#include "uavrelay/error.hpp"

namespace uavrelay {

double CellMinR3(const std::vector<double>& user_dbm, const std::vector<int>& server,
                 std::size_t n_uavs, double min_dbm, double inv_span) {
  double sum = 0.0;
  int cells = 0;
  for (std::size_t u = 0; u < n_uavs; ++u) {
    double lo = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < user_dbm.size(); ++j) {
      if (server[j] == static_cast<int>(u)) lo = std::fmin(lo, user_dbm[j]);
    }
    if (lo == std::numeric_limits<double>::infinity()) continue;  // serves no one
    sum += (lo - min_dbm) * inv_span;
    ++cells;
  }
  return cells > 0 ? sum / cells : 0.0;
}

PowerEvaluation Environment::EvaluatePower(const std::vector<Point3>& uavs) const {
  return EvaluatePower(uavs, scenario_.users);
}

PowerEvaluation Environment::EvaluatePower(const std::vector<Point3>& uavs,
                                           const std::vector<Point3>& users) const {
  if (uavs.empty()) {
    throw std::invalid_argument("uavs: needs at least one UAV, got none");
  }
  for (std::size_t u = 0; u < uavs.size(); ++u) {
    ValidateTerminal(*terrain_, "uavs[" + std::to_string(u) + "]", uavs[u]);
  }
  // The scenario's own users were validated when they were drawn or moved;
  // any other list (a what-if, e.g. the observed or predicted positions) is
  // told apart by its address and checked here.
  if (&users != &scenario_.users) {
    if (users.empty()) throw std::invalid_argument("users: needs at least one user, got none");
    for (std::size_t j = 0; j < users.size(); ++j) {
      ValidateTerminal(*terrain_, "users[" + std::to_string(j) + "]", users[j]);
    }
  }
  PathProfile scratch;
  PowerEvaluation out;
  EvaluatePowerInto(uavs, users, &scratch, &out);
  return out;
}

void Environment::EvaluatePowerInto(const std::vector<Point3>& uavs, PathProfile* scratch,
                                    PowerEvaluation* out) const {
  EvaluatePowerInto(uavs, scenario_.users, scratch, out);
}

void Environment::EvaluatePowerInto(const std::vector<Point3>& uavs,
                                    const std::vector<Point3>& users, PathProfile* scratch,
                                    PowerEvaluation* out) const {
  const EnvConfig& env = config_.env;
  const Terrain& terrain = *terrain_;
  const std::size_t n_users = users.size();
  const std::size_t n_uavs = uavs.size();
  out->user_power_dbm.resize(n_users);
  out->user_server.resize(n_users);
  out->backhaul_power_dbm.resize(n_uavs);

  // UAV -> user (eq. 2, path loss eq. 4), best server per user.
  double min_p = std::numeric_limits<double>::infinity();
  double sum_p = 0.0, sum_abs = 0.0;
  for (std::size_t j = 0; j < n_users; ++j) {
    const Point3& user = users[j];
    double best = -std::numeric_limits<double>::infinity();
    int server = 0;
    for (std::size_t u = 0; u < n_uavs; ++u) {
      const double tx_abs = terrain.GroundAt(uavs[u].x, uavs[u].y) + uavs[u].z;
      const double p = env.uavs.power_dbm + ChannelGainUnchecked(terrain, radio_, uavs[u], tx_abs,
                                                                 user, Link::kUav, log10_carrier_,
                                                                 wavelength_m_, scratch)
                                                .total_db();
      if (p > best) {
        best = p;
        server = static_cast<int>(u);
      }
    }
    out->user_power_dbm[j] = best;
    out->user_server[j] = server;
    min_p = std::fmin(min_p, best);
    sum_p += best;
    sum_abs += std::fabs(best);
  }
  const double n = static_cast<double>(n_users);
  out->min_user_power_dbm = n_users > 0 ? min_p : 0.0;
  out->mean_user_power_dbm = n_users > 0 ? sum_p / n : 0.0;
  // r3 = min P / mean |P| (eq. 13); 0 when every power is exactly 0 dBm.
  // "normalised_min": the weakest user's power on the observation scale.
  const double mean_abs = n_users > 0 ? sum_abs / n : 0.0;
  const ObservationConfig& scale = config_.env.observation;
  const std::string& r3 = config_.env.reward.r3;
  const double inv_span = 1.0 / (scale.max_dbm - scale.min_dbm);
  if (r3 == "normalised_min" || r3 == "within_oracle") {
    out->r3 = (out->min_user_power_dbm - scale.min_dbm) * inv_span;
  } else if (r3 == "normalised_cell_min") {
    out->r3 = CellMinR3(out->user_power_dbm, out->user_server, n_uavs, scale.min_dbm, inv_span);
  } else {
    out->r3 = mean_abs > 0.0 ? out->min_user_power_dbm / mean_abs : 0.0;
  }

  // BS -> UAV backhaul (eq. 1, path loss eq. 3).
  const Point3& bs = scenario_.bs;
  const double bs_abs = terrain.GroundAt(bs.x, bs.y) + bs.z;
  for (std::size_t u = 0; u < n_uavs; ++u) {
    out->backhaul_power_dbm[u] =
        env.bs.power_dbm + ChannelGainUnchecked(terrain, radio_, bs, bs_abs, uavs[u], Link::kBs,
                                                log10_carrier_, wavelength_m_, scratch)
                               .total_db();
  }
}

double Environment::MeanUserDistance(const Point3& uav) const {
  const Terrain& terrain = *terrain_;
  const double uav_abs = terrain.GroundAt(uav.x, uav.y) + uav.z;
  double sum = 0.0;
  for (const Point3& user : scenario_.users) {
    const double dx = user.x - uav.x, dy = user.y - uav.y;
    const double dz = terrain.GroundAt(user.x, user.y) + user.z - uav_abs;
    sum += std::sqrt(dx * dx + dy * dy + dz * dz);
  }
  return scenario_.users.empty() ? 0.0 : sum / scenario_.users.size();
}

double InBoundsR1(const RewardConfig& reward) { return reward.r1 == "overshoot" ? 0.0 : 1.0; }

RewardTerms Environment::ScoreStep(bool out_of_bounds, double overshoot) const {
  const RewardConfig& reward = config_.env.reward;
  const Terrain& terrain = *terrain_;
  RewardTerms terms;
  if (reward.r1 == "graded") {
    terms.r1 = 1.0 - std::fmin(1.0, overshoot);
  } else if (reward.r1 == "overshoot") {
    terms.r1 = -std::fmin(1.0, overshoot);
  } else {
    terms.r1 = out_of_bounds ? 0.0 : 1.0;  // eqs. 10-11
  }

  // Eq. 12 per UAV, averaged; heights above sea level throughout.
  const bool is_signed = reward.r2 == "signed";
  double r2 = 0.0;
  for (int u = 0; u < num_uavs_; ++u) {
    const Point3& before = previous_uavs_[u];
    const Point3& after = scenario_.uavs[u];
    const double dx = after.x - before.x, dy = after.y - before.y;
    const double dz = (terrain.GroundAt(after.x, after.y) + after.z) -
                      (terrain.GroundAt(before.x, before.y) + before.z);
    const double displacement = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double mean_after = MeanUserDistance(after);
    double ratio = displacement / std::fmax(mean_after, kMinLinkDistanceM);
    if (is_signed) {
      const double decrease = distance_before_[u] - mean_after;
      ratio *= decrease > 0.0 ? 1.0 : (decrease < 0.0 ? -1.0 : 0.0);
    }
    r2 += ratio;
  }
  terms.r2 = r2 / num_uavs_;
  terms.r3 = info_.power.r3;           // eq. 13
  if (reward.r3 == "within_oracle") {  // the per-step oracle for the true users
    OracleOptions options;
    options.num_threads = 1;  // vector envs already step in parallel
    const double best = BestPosition(*this, options).power.min_user_power_dbm;
    terms.r3 = info_.power.min_user_power_dbm >= best - reward.oracle_margin_db ? 1.0 : 0.0;
  }

  if (reward.backhaul_min_dbm) {
    for (double p : info_.power.backhaul_power_dbm) {
      if (p < *reward.backhaul_min_dbm) {
        terms.penalty = reward.backhaul_penalty;
        break;
      }
    }
  }
  terms.total =
      reward.c1 * terms.r1 + reward.c2 * terms.r2 + reward.c3 * terms.r3 - terms.penalty;  // eq. 14
  return terms;
}

}  // namespace uavrelay
