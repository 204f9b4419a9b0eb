// Environment (env.hpp): the map channels of the raw observation
// (env.observation.channels, env.observation.centered; docs/env.md).
//
// Each channel is a g x g map in the grid's frame (row i, column j is the
// cell whose centre is at x = (j + 0.5) cell, y = (i + 0.5) cell):
//   coverage    (P - min_dbm) / (max_dbm - min_dbm) clipped to [0, 1], the
//               paper's raw map;
//   users       the drawn users in the cell / the drawn user count (sums
//               to 1);
//   bs          1 at the BS's cell, else 0;
//   uavs        1 at each UAV's cell, else 0;
//   terrain     (ground - the tile's lowest cell) / env.uavs.max_height_m,
//               clipped to [0, 1];
//   user_power  in a cell holding users, the weakest of their current
//               powers on the coverage channel's scale; else 0.
// Channel c fills rows [c H, (c + 1) H) of the observation map. Centred,
// every channel is a (2g - 1) x (2g - 1) window with UAV 0's cell at its
// centre (row and column g - 1) and zeros outside the area: the g x g map
// sits at offset (g - 1 - r0, g - 1 - c0) for UAV 0 in cell (r0, c0). The
// work space is sized at construction; a step allocates nothing.
#include <algorithm>
#include <cmath>
#include <string>

#include "uavrelay/env/env.hpp"

namespace uavrelay {
namespace {

// The cell (row, column) holding (x, y), clamped to the grid.
std::pair<int, int> CellOf(const Terrain& terrain, const Point3& p) {
  const int g = terrain.cells();
  const double inv = 1.0 / terrain.cell_size_m();
  const int col = std::clamp(static_cast<int>(std::floor(p.x * inv)), 0, g - 1);
  const int row = std::clamp(static_cast<int>(std::floor(p.y * inv)), 0, g - 1);
  return {row, col};
}

}  // namespace

bool Environment::plain_map() const {
  const ObservationConfig& o = config_.env.observation;
  return !o.centered && o.channels.size() == 1 && o.channels[0] == "coverage";
}

void Environment::RenderChannel(const std::string& channel, float* out) const {
  const ObservationConfig& o = config_.env.observation;
  const Terrain& terrain = *terrain_;
  const int g = terrain.cells();
  const std::size_t n = static_cast<std::size_t>(g) * g;
  const double span = o.max_dbm - o.min_dbm;
  const auto scaled = [&](double dbm) {
    return static_cast<float>(std::clamp((dbm - o.min_dbm) / span, 0.0, 1.0));
  };
  const auto at = [&](const Point3& p) -> float& {
    const auto [row, col] = CellOf(terrain, p);
    return out[static_cast<std::size_t>(row) * g + col];
  };
  if (channel == "coverage") {
    // The expression of the plain raw map, so both give the same floats.
    const float lo = static_cast<float>(o.min_dbm);
    const float scale = static_cast<float>(1.0 / span);
    for (std::size_t k = 0; k < n; ++k) {
      out[k] = std::min(std::max((map_dbm_[k] - lo) * scale, 0.0f), 1.0f);
    }
    return;
  }
  if (channel == "terrain") {
    const std::vector<float>& z = terrain.elevation();
    const float lowest = *std::min_element(z.begin(), z.end());
    const double inv = 1.0 / config_.env.uavs.max_height_m;
    for (std::size_t k = 0; k < n; ++k) {
      out[k] = static_cast<float>(std::clamp((z[k] - lowest) * inv, 0.0, 1.0));
    }
    return;
  }
  std::fill(out, out + n, 0.0f);
  if (channel == "users") {
    const float share = 1.0f / static_cast<float>(scenario_.users.size());
    for (const Point3& user : scenario_.observed_users) at(user) += share;
  } else if (channel == "bs") {
    at(scenario_.bs) = 1.0f;
  } else if (channel == "uavs") {
    for (const Point3& uav : scenario_.uavs) at(uav) = 1.0f;
  } else if (channel == "user_power") {
    // -1 marks a cell without users until the end.
    std::fill(out, out + n, -1.0f);
    const std::vector<double>& power = info_.power.user_power_dbm;
    for (std::size_t j = 0; j < scenario_.users.size(); ++j) {
      float& cell = at(scenario_.observed_users[j]);
      const float v = scaled(power[j]);
      cell = cell < 0.0f ? v : std::min(cell, v);
    }
    for (std::size_t k = 0; k < n; ++k) out[k] = std::max(out[k], 0.0f);
  }
}

void Environment::RenderChannels() {
  const ObservationConfig& o = config_.env.observation;
  const int g = terrain_->cells();
  const std::size_t per_channel = static_cast<std::size_t>(g) * g;
  const int side = o.centered ? 2 * g - 1 : g;
  int top = 0, left = 0;  // where the g x g map sits in its window
  if (o.centered) {
    obs_.map.setZero();
    const auto [r0, c0] = CellOf(*terrain_, scenario_.uavs[0]);
    top = g - 1 - r0;
    left = g - 1 - c0;
  }
  for (std::size_t c = 0; c < o.channels.size(); ++c) {
    float* map = channel_maps_.data() + c * per_channel;
    RenderChannel(o.channels[c], map);
    obs_.map.block(static_cast<int>(c) * side + top, left, g, g) =
        Eigen::Map<const RowMatrixXf>(map, g, g);
  }
}

}  // namespace uavrelay
