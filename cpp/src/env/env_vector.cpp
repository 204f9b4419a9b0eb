// Environment (env.hpp): the observation's vector part, 3 values per slot
// in the order [BS, UAVs, users.count user slots], in one of two frames
// (env.observation.vector):
//   absolute  every slot (x / area, y / area, z / max UAV height), clipped
//             to [0, 1]; user slots filled cyclically by the drawn users;
//   relative  UAV 0's slot as in absolute; every other slot relative to
//             UAV 0, (dx / area, dy / area, value) with dx, dy in [-1, 1]:
//             the BS's value is UAV 0's backhaul power, another UAV's its
//             z / max UAV height, a user's its current power (best server),
//             powers on the observation scale (P - min_dbm) / (max_dbm -
//             min_dbm) clipped to [0, 1]. The user slots hold the drawn
//             users ordered by that power, weakest first (ties by index),
//             filled cyclically, so slot 0 is always the weakest user: the
//             one the objective (r3, problem P1) depends on.
// The user slots show Scenario::observed_users (the positions with
// env.observation.user_noise_m's error) and the users' true powers (what
// the users report).
//   relative_per_uav  one relative frame per UAV, UAV u's first, each
//             written from that UAV as relative writes UAV 0's (the other
//             UAVs in index order, the users in the same weakest-first
//             order): every relay sees the scene from where it is (the
//             per-agent view of parameter-shared multi-agent policies, here
//             concatenated for one joint actor). With one UAV it is relative.
// With env.observation.oracle_hint one more slot ends each frame: the
// per-step oracle's position for the observed users (absolute: as a UAV's
// slot; relative: the offset from UAV 0, dz / max UAV height in [-1, 1]);
// with its lead and search (env_hint.cpp).
// With env.observation.vector_history h the vector holds h + 1 such frames,
// the current one first, then the previous steps' (newest first); a reset
// fills every frame with its own.
// The relative frame is the egocentric one of the map-based anchors
// (uav_data_harvesting, uavSim) written as a vector: what to do next
// depends on where the users are from the relay and which one is weakest,
// not on where the relay is in the area.
#include <algorithm>
#include <cstring>
#include <numeric>

#include "uavrelay/env/env.hpp"
#include "uavrelay/env/oracle.hpp"

namespace uavrelay {
namespace {

double Clamp(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }

}  // namespace

void Environment::ObserveVector() {
  const int count = config_.env.users.count;
  const int views = config_.env.observation.vector == "relative_per_uav" ? num_uavs_ : 1;
  const int hint = config_.env.observation.oracle_hint ? 1 : 0;
  const std::size_t frame = 3 * static_cast<std::size_t>(1 + num_uavs_ + count + hint) * views;
  const int history = config_.env.observation.vector_history;
  if (history > 0 && step_ > 0) {  // every frame one step older; the oldest drops out
    std::memmove(obs_.vector.data() + frame, obs_.vector.data(), history * frame * sizeof(float));
  }
  WriteVectorFrame(obs_.vector.data());
  if (history > 0 && step_ == 0) {
    for (int h = 1; h <= history; ++h) {
      std::memcpy(obs_.vector.data() + h * frame, obs_.vector.data(), frame * sizeof(float));
    }
  }
}

void Environment::WriteVectorFrame(float* out) {
  const double inv_xy = 1.0 / area_m_;
  const double inv_z = 1.0 / config_.env.uavs.max_height_m;
  const ObservationConfig& o = config_.env.observation;
  const double inv_db = 1.0 / (o.max_dbm - o.min_dbm);
  const auto power = [&](double dbm) { return Clamp((dbm - o.min_dbm) * inv_db, 0.0, 1.0); };
  const int count = config_.env.users.count;
  const std::size_t drawn = scenario_.users.size();
  const std::vector<Point3>& users = scenario_.observed_users;
  const auto put = [&](double a, double b, double c) {
    *out++ = static_cast<float>(a);
    *out++ = static_cast<float>(b);
    *out++ = static_cast<float>(c);
  };
  const auto put_absolute = [&](const Point3& p) {
    put(Clamp(p.x * inv_xy, 0.0, 1.0), Clamp(p.y * inv_xy, 0.0, 1.0), Clamp(p.z * inv_z, 0.0, 1.0));
  };
  if (o.vector == "absolute") {
    put_absolute(scenario_.bs);
    for (const Point3& p : scenario_.uavs) put_absolute(p);
    for (int i = 0; i < count; ++i) put_absolute(users[i % drawn]);
    if (o.oracle_hint) put_absolute(OracleHint());
    return;
  }
  const std::vector<double>& user_dbm = info_.power.user_power_dbm;
  user_order_.resize(drawn);
  std::iota(user_order_.begin(), user_order_.end(), 0);
  std::stable_sort(user_order_.begin(), user_order_.end(),
                   [&](int a, int b) { return user_dbm[a] < user_dbm[b]; });
  const int views = o.vector == "relative_per_uav" ? num_uavs_ : 1;
  for (int v = 0; v < views; ++v) {
    const Point3& me = scenario_.uavs[v];
    const auto dx = [&](const Point3& p) { return Clamp((p.x - me.x) * inv_xy, -1.0, 1.0); };
    const auto dy = [&](const Point3& p) { return Clamp((p.y - me.y) * inv_xy, -1.0, 1.0); };
    put(dx(scenario_.bs), dy(scenario_.bs), power(info_.power.backhaul_power_dbm[v]));
    put_absolute(me);
    for (int u = 0; u < num_uavs_; ++u) {
      if (u == v) continue;
      const Point3& p = scenario_.uavs[u];
      put(dx(p), dy(p), Clamp(p.z * inv_z, 0.0, 1.0));
    }
    for (int i = 0; i < count; ++i) {
      const int j = user_order_[i % drawn];
      put(dx(users[j]), dy(users[j]), power(user_dbm[j]));
    }
    if (o.oracle_hint) {  // one UAV (config validation): v is 0
      const Point3& h = OracleHint();
      put(dx(h), dy(h), Clamp((h.z - me.z) * inv_z, -1.0, 1.0));
    }
  }
}

}  // namespace uavrelay
