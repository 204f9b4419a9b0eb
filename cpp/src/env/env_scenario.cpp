// Environment (env.hpp): scenario draws, UAV start and the PCA warm-up, all from the seeded streams
// of DeriveSeed.
//
// Uniform numbers come from the raw 64-bit output of std::mt19937_64 (the
// top 53 bits), not from std::uniform_real_distribution, whose algorithm is
// left to the standard library: the same seed gives the same scenario with
// every compiler.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "random_bits.hpp"
#include "uavrelay/env/env.hpp"
#include "uavrelay/error.hpp"

namespace uavrelay {
namespace {

constexpr std::uint64_t kWarmupStream = 3;
constexpr double kTwoPi = 6.283185307179586476925286766559;
// UAVs starting above the BS sit on a circle of this radius around it.
constexpr double kStartCircleM = 100.0;
// With env.uavs.min_separation_m: the start circle's chord is this much
// longer than the separation, and random starts are redrawn at most this
// often per UAV.
constexpr double kSeparationMargin = 1.01;
constexpr int kMaxStartAttempts = 10000;

std::uint64_t SplitMix64(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

using internal::Uniform01;

double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * Uniform01(rng);
}

double Clamp(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }

}  // namespace

std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t stream) {
  return SplitMix64(SplitMix64(seed) + stream);
}

void Environment::DrawScenario(std::mt19937_64& rng) {
  const EnvConfig& env = config_.env;
  const double a = area_m_;
  PickTerrain(rng);
  if (env.bs.placement == "edge") {
    // The border band as four strips (north and south a x m, west and east
    // m x (a - 2m)), one chosen with probability proportional to its area.
    const double m = std::fmin(env.bs.edge_margin_m, 0.5 * a);
    const double long_strip = a * m, short_strip = m * (a - 2.0 * m);
    const double pick = Uniform01(rng) * 2.0 * (long_strip + short_strip);
    const double u = Uniform01(rng), v = Uniform01(rng);
    double x = 0.0, y = 0.0;
    if (pick < 2.0 * long_strip) {
      x = a * u;
      y = pick < long_strip ? m * v : a - m * v;
    } else {
      x = pick < 2.0 * long_strip + short_strip ? m * u : a - m * u;
      y = m + (a - 2.0 * m) * v;
    }
    scenario_.bs = {Clamp(x, 0.0, a), Clamp(y, 0.0, a), env.bs.height_m};
  } else {
    scenario_.bs = {Uniform(rng, 0.0, a), Uniform(rng, 0.0, a), env.bs.height_m};
  }
  const UsersConfig& users = env.users;
  int count = users.count;
  if (users.min_count && *users.min_count < users.count) {
    const auto range = static_cast<std::uint64_t>(users.count - *users.min_count + 1);
    count = *users.min_count + static_cast<int>(internal::UniformIndex(rng, range));
  }
  double spread = users.max_spread_m;
  if (users.min_spread_m && *users.min_spread_m < users.max_spread_m) {
    spread = Uniform(rng, *users.min_spread_m, users.max_spread_m);
  }
  DrawUsers(rng, count, spread);
}

void Environment::DrawUsers(std::mt19937_64& rng, int count, double spread) {
  const UsersConfig& users = config_.env.users;
  const double a = area_m_;
  // A cluster centre, then every user uniform in the disc of diameter
  // `spread` around it, so no two users are farther apart than that.
  const double cx = Uniform(rng, 0.0, a), cy = Uniform(rng, 0.0, a);
  const double radius = 0.5 * spread;
  const auto in_disc = [&](double* x, double* y) {
    const double r = radius * std::sqrt(Uniform01(rng));
    const double theta = kTwoPi * Uniform01(rng);
    *x = cx + r * std::cos(theta);
    *y = cy + r * std::sin(theta);
  };
  scenario_.users.resize(count);
  if (users.layout == "clustered") {
    // users.clusters centres uniform in that disc; each user Gaussian
    // (Box-Muller) around a uniformly chosen one.
    centres_.resize(users.clusters);
    for (Point3& c : centres_) in_disc(&c.x, &c.y);
    const double sigma = users.cluster_radius_m;
    for (Point3& user : scenario_.users) {
      const Point3& c = centres_[internal::UniformIndex(rng, centres_.size())];
      const double r = sigma * std::sqrt(-2.0 * std::log(1.0 - Uniform01(rng)));
      const double theta = kTwoPi * Uniform01(rng);
      user = {Clamp(c.x + r * std::cos(theta), 0.0, a), Clamp(c.y + r * std::sin(theta), 0.0, a),
              users.height_m};
    }
    return;
  }
  for (Point3& user : scenario_.users) {
    double x = 0.0, y = 0.0;
    in_disc(&x, &y);
    user = {Clamp(x, 0.0, a), Clamp(y, 0.0, a), users.height_m};
  }
}

void Environment::PlaceUavs(std::mt19937_64& rng) {
  const UavsConfig& uavs = config_.env.uavs;
  const double a = area_m_;
  scenario_.uavs.resize(num_uavs_);
  if (uavs.start == "above_bs") {
    const double z = Clamp(uavs.start_height_m, uavs.min_height_m, uavs.max_height_m);
    // With a minimum separation the circle is wide enough for it (chord
    // 2 r sin(pi / n) > min_separation_m) and its centre moved inside the
    // area so that no point is clipped.
    double radius = kStartCircleM;
    double cx = scenario_.bs.x, cy = scenario_.bs.y;
    if (uavs.min_separation_m > 0.0 && num_uavs_ > 1) {
      radius = std::fmax(radius, kSeparationMargin * uavs.min_separation_m /
                                     (2.0 * std::sin(0.5 * kTwoPi / num_uavs_)));
      if (2.0 * radius < a) {
        cx = Clamp(cx, radius, a - radius);
        cy = Clamp(cy, radius, a - radius);
      }
    }
    for (int u = 0; u < num_uavs_; ++u) {
      double x = cx, y = cy;
      if (num_uavs_ > 1) {
        const double theta = kTwoPi * u / num_uavs_;
        x += radius * std::cos(theta);
        y += radius * std::sin(theta);
      }
      scenario_.uavs[u] = {Clamp(x, 0.0, a), Clamp(y, 0.0, a), z};
    }
  } else if (uavs.start == "random") {
    for (int u = 0; u < num_uavs_; ++u) {
      Point3& p = scenario_.uavs[u];
      // Redrawn while closer than env.uavs.min_separation_m to an earlier
      // UAV (never with the default 0).
      for (int attempt = 0;; ++attempt) {
        p.x = Uniform(rng, 0.0, a);
        p.y = Uniform(rng, 0.0, a);
        p.z = Uniform(rng, uavs.min_height_m, uavs.max_height_m);
        bool apart = true;
        for (int v = 0; v < u && apart; ++v) {
          const double dx = p.x - scenario_.uavs[v].x, dy = p.y - scenario_.uavs[v].y;
          apart = dx * dx + dy * dy >= uavs.min_separation_m * uavs.min_separation_m;
        }
        if (apart) break;
        if (attempt >= kMaxStartAttempts) {
          throw std::invalid_argument(
              "env.uavs.min_separation_m: no start for UAV " + std::to_string(u) + " at least " +
              FormatValue(uavs.min_separation_m) + " m from the others in " +
              std::to_string(kMaxStartAttempts) + " draws over the area");
        }
      }
    }
  } else {
    throw std::invalid_argument("env.uavs.start: must be above_bs or random, got \"" + uavs.start +
                                "\"");
  }
}

void Environment::WarmUpCompressor(std::uint64_t warmup_seed) {
  const PcaConfig& pca = config_.env.pca;
  const UavsConfig& uavs = config_.env.uavs;
  const int g = terrain_->cells();
  std::mt19937_64 rng(DeriveSeed(warmup_seed, kWarmupStream));
  // Chunks of fit_batch_maps maps; a short last chunk joins the previous
  // one (a partial fit needs as many samples as components).
  const int total = pca.warmup_maps;
  const int batch = std::max(1, pca.fit_batch_maps);
  const int chunks = std::max(1, total / batch);
  // Every core when built alone; one thread inside VectorEnvironment's
  // parallel construction. The maps do not depend on the thread count.
  CoverageOptions options = coverage_options_;
  options.num_threads = omp_in_parallel() ? 1 : 0;
  std::vector<Point3> positions(num_uavs_);
  std::vector<RowMatrixXf> maps;
  int done = 0;
  for (int c = 0; c < chunks; ++c) {
    const int count = c + 1 == chunks ? total - done : batch;
    maps.resize(count);
    for (int m = 0; m < count; ++m) {
      for (Point3& p : positions) {
        p.x = Uniform(rng, 0.0, area_m_);
        p.y = Uniform(rng, 0.0, area_m_);
        p.z = Uniform(rng, uavs.min_height_m, uavs.max_height_m);
      }
      // With a pool, map m is taken over member m mod K.
      const Terrain& terrain = terrains_[(done + m) % terrains_.size()];
      const std::vector<float> map = CoverageMap(terrain, radio_, positions, options);
      maps[m] = Eigen::Map<const RowMatrixXf>(map.data(), g, g);
    }
    compressor_->FitBatch(maps);
    done += count;
  }
  compressor_->Freeze();
}

}  // namespace uavrelay
