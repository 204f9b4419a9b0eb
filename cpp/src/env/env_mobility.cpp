// Environment (env.hpp): the users' mobility models, the error on the
// users' positions in the observation, and the UAVs' minimum separation.
//
// Mobility (env.users.mobility), applied at the start of every Step over
// env.episode.step_duration_s seconds, from the episode stream only (the
// users' trajectory of a Reset seed does not depend on the actions):
//   random_walk      one step of speed_m_per_step in a uniform direction;
//   random_waypoint  straight legs to waypoints uniform over the area at a
//                    speed uniform in [min_speed_m_s, max_speed_m_s] drawn
//                    per leg, then a pause of pause_s (Johnson and Maltz
//                    1996; a leg may end and the next begin inside a step);
//   gauss_markov     speed s and direction d updated every second as
//                    s <- a s + (1 - a) s_mean + sqrt(1 - a^2) sigma_s N,
//                    d <- a d + (1 - a) d_mean + sqrt(1 - a^2) sigma_d N
//                    (Liang and Haas 1999; Camp, Boleng and Davies 2002),
//                    a = gauss_markov_alpha, s_mean uniform in [min_speed,
//                    max_speed] per user and episode, s >= 0; a user within
//                    kEdgeBand of the area's border has its mean direction
//                    turned toward the area's centre, as in Camp et al.
// Positions are clipped to the area in every model.
// Observation error (env.observation.user_noise_m): per user a Gaussian
// offset per horizontal axis, drawn at Reset ("per_episode") or every step
// ("per_step") from its own stream (DeriveSeed stream 9), so that the
// scenario, the trajectories and the other streams are the same with and
// without it. Scenario::observed_users holds the result, clipped to the
// area; only the observation reads it.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "random_bits.hpp"
#include "uavrelay/env/env.hpp"

namespace uavrelay {
namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;
// Gauss-Markov: the border band (fraction of the area's side) in which the
// mean direction turns toward the centre.
constexpr double kEdgeBand = 0.05;
// Random waypoint: the most legs one step may finish (a guard for pauses
// of 0 s and waypoints drawn next to the user).
constexpr int kMaxLegsPerStep = 1000;

using internal::StandardNormal;
using internal::Uniform01;

double Clamp(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }
double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * Uniform01(rng);
}

}  // namespace

void Environment::StartMotion() {
  const UsersConfig& users = config_.env.users;
  const double a = area_m_;
  motion_.resize(scenario_.users.size());
  if (users.mobility == "random_waypoint") {
    for (UserMotion& m : motion_) {
      m.waypoint_x = Uniform(episode_rng_, 0.0, a);
      m.waypoint_y = Uniform(episode_rng_, 0.0, a);
      m.speed = Uniform(episode_rng_, users.min_speed_m_s, users.max_speed_m_s);
      m.pause_left = 0.0;
    }
  } else if (users.mobility == "gauss_markov") {
    for (UserMotion& m : motion_) {
      m.mean_speed = Uniform(episode_rng_, users.min_speed_m_s, users.max_speed_m_s);
      m.speed = m.mean_speed;
      m.mean_direction = kTwoPi * Uniform01(episode_rng_);
      m.direction = m.mean_direction;
    }
  }
  if (config_.env.observation.user_noise_m > 0.0) DrawUserNoise();
  ObserveUsers();
  previous_observed_ = scenario_.observed_users;
}

void Environment::MoveUsers() {
  const UsersConfig& users = config_.env.users;
  if (users.mobility == "random_walk") {
    const double a = area_m_, step = users.speed_m_per_step;
    for (Point3& user : scenario_.users) {
      const double theta = kTwoPi * Uniform01(episode_rng_);
      user.x = Clamp(user.x + step * std::cos(theta), 0.0, a);
      user.y = Clamp(user.y + step * std::sin(theta), 0.0, a);
    }
  } else if (users.mobility == "random_waypoint") {
    for (std::size_t j = 0; j < scenario_.users.size(); ++j) {
      MoveWaypoint(&scenario_.users[j], &motion_[j]);
    }
  } else if (users.mobility == "gauss_markov") {
    for (std::size_t j = 0; j < scenario_.users.size(); ++j) {
      MoveGaussMarkov(&scenario_.users[j], &motion_[j]);
    }
  }
  if (config_.env.observation.user_noise_redraw == "per_step" &&
      config_.env.observation.user_noise_m > 0.0) {
    DrawUserNoise();
  }
  previous_observed_.swap(scenario_.observed_users);  // both keep their capacity
  ObserveUsers();
}

void Environment::MoveWaypoint(Point3* user, UserMotion* m) {
  const UsersConfig& users = config_.env.users;
  double left = config_.env.episode.step_duration_s;
  for (int leg = 0; leg < kMaxLegsPerStep && left > 0.0; ++leg) {
    if (m->pause_left > 0.0) {
      const double pause = std::fmin(m->pause_left, left);
      m->pause_left -= pause;
      left -= pause;
      continue;
    }
    const double dx = m->waypoint_x - user->x, dy = m->waypoint_y - user->y;
    const double distance = std::sqrt(dx * dx + dy * dy);
    const double travel = m->speed * left;
    if (travel < distance) {
      user->x += dx * (travel / distance);
      user->y += dy * (travel / distance);
      break;
    }
    user->x = m->waypoint_x;
    user->y = m->waypoint_y;
    left -= distance / m->speed;
    m->pause_left = users.pause_s;
    m->waypoint_x = Uniform(episode_rng_, 0.0, area_m_);
    m->waypoint_y = Uniform(episode_rng_, 0.0, area_m_);
    m->speed = Uniform(episode_rng_, users.min_speed_m_s, users.max_speed_m_s);
  }
  user->x = Clamp(user->x, 0.0, area_m_);
  user->y = Clamp(user->y, 0.0, area_m_);
}

void Environment::MoveGaussMarkov(Point3* user, UserMotion* m) {
  const UsersConfig& users = config_.env.users;
  const double duration = config_.env.episode.step_duration_s;
  // One-second ticks (a shorter last one); the memory per tick is
  // alpha^dt, so a step of any duration is the same process.
  const int ticks = std::max(1, static_cast<int>(std::ceil(duration - 1e-9)));
  const double dt = duration / ticks;
  const double alpha = std::pow(users.gauss_markov_alpha, dt);
  const double noise = std::sqrt(std::fmax(0.0, 1.0 - alpha * alpha));
  const double a = area_m_, band = kEdgeBand * a;
  for (int t = 0; t < ticks; ++t) {
    if (user->x < band || user->x > a - band || user->y < band || user->y > a - band) {
      // Toward the centre, and the current direction unwrapped next to it.
      m->mean_direction = std::atan2(0.5 * a - user->y, 0.5 * a - user->x);
      m->direction = m->mean_direction + std::remainder(m->direction - m->mean_direction, kTwoPi);
    }
    m->speed = alpha * m->speed + (1.0 - alpha) * m->mean_speed +
               noise * users.gauss_markov_speed_std_m_s * StandardNormal(episode_rng_);
    m->speed = std::fmax(0.0, m->speed);
    m->direction = alpha * m->direction + (1.0 - alpha) * m->mean_direction +
                   noise * users.gauss_markov_direction_std_rad * StandardNormal(episode_rng_);
    user->x = Clamp(user->x + m->speed * dt * std::cos(m->direction), 0.0, a);
    user->y = Clamp(user->y + m->speed * dt * std::sin(m->direction), 0.0, a);
  }
}

void Environment::DrawUserNoise() {
  const double sigma = config_.env.observation.user_noise_m;
  noise_offsets_.resize(scenario_.users.size());
  for (Point3& e : noise_offsets_) {
    e.x = sigma * StandardNormal(noise_rng_);
    e.y = sigma * StandardNormal(noise_rng_);
  }
}

void Environment::ObserveUsers() {
  std::vector<Point3>& seen = scenario_.observed_users;
  seen = scenario_.users;  // same size after the first call: no allocation
  if (!(config_.env.observation.user_noise_m > 0.0)) return;
  for (std::size_t j = 0; j < seen.size(); ++j) {
    seen[j].x = Clamp(seen[j].x + noise_offsets_[j].x, 0.0, area_m_);
    seen[j].y = Clamp(seen[j].y + noise_offsets_[j].y, 0.0, area_m_);
  }
}

bool Environment::HoldSeparated() {
  const double min_sep = config_.env.uavs.min_separation_m;
  if (!(min_sep > 0.0) || num_uavs_ < 2) return false;
  const Terrain& terrain = *terrain_;
  const auto too_close = [&](const Point3& p, const Point3& q) {
    const double dx = p.x - q.x, dy = p.y - q.y;
    const double dz = (terrain.GroundAt(p.x, p.y) + p.z) - (terrain.GroundAt(q.x, q.y) + q.z);
    return dx * dx + dy * dy + dz * dz < min_sep * min_sep;
  };
  // Every UAV of a pair that ends too close goes back to where it was;
  // repeated until no pair is, which ends (at worst every UAV is back at
  // its previous, separated, position).
  bool held = false;
  for (int round = 0; round < num_uavs_; ++round) {
    bool changed = false;
    for (int u = 0; u < num_uavs_; ++u) {
      for (int v = u + 1; v < num_uavs_; ++v) {
        if (!too_close(scenario_.uavs[u], scenario_.uavs[v])) continue;
        for (int w : {u, v}) {
          const Point3& p = scenario_.uavs[w];
          const Point3& q = previous_uavs_[w];
          if (p.x == q.x && p.y == q.y && p.z == q.z) continue;
          scenario_.uavs[w] = previous_uavs_[w];
          changed = true;
        }
      }
    }
    held = held || changed;
    if (!changed) break;
  }
  return held;
}

}  // namespace uavrelay
