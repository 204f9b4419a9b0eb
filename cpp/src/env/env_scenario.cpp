// Environment (env.hpp): terrain, scenario draws, UAV start, user mobility
// and the PCA warm-up, all from the seeded streams of DeriveSeed.
//
// Uniform numbers come from the raw 64-bit output of std::mt19937_64 (the
// top 53 bits), not from std::uniform_real_distribution, whose algorithm is
// left to the standard library: the same seed gives the same scenario with
// every compiler.
#include <omp.h>

#include <algorithm>
#include <cmath>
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

void Environment::BuildTerrain() {
  const EnvConfig& env = config_.env;
  const TerrainConfig& t = env.terrain;
  if (t.source == "synthetic") {
    const std::int64_t seed = t.seed ? *t.seed : config_.seed;
    terrain_ = std::make_unique<Terrain>(Terrain::Synthetic(
        env.area_m, env.cells, static_cast<std::uint64_t>(seed), t.relief_m, t.forest_fraction));
  } else if (t.source == "file") {
    TerrainFileOptions options;
    options.forest_path = t.forest_path;
    options.forest_classes = t.forest_classes;
    options.forest_resampling = t.forest_resampling;
    options.size_m = env.area_m;
    options.cells = env.cells;
    options.center = t.center;
    options.center_is_lonlat = t.center_is_lonlat;
    terrain_ = std::make_unique<Terrain>(Terrain::FromFile(t.dem_path, options));
  } else {
    throw std::invalid_argument("env.terrain.source: must be synthetic or file, got \"" + t.source +
                                "\"");
  }
}

void Environment::DrawScenario(std::mt19937_64& rng) {
  const EnvConfig& env = config_.env;
  const double a = area_m_;
  scenario_.bs = {Uniform(rng, 0.0, a), Uniform(rng, 0.0, a), env.bs.height_m};
  // A cluster centre, then every user uniform in the disc of diameter
  // max_spread_m around it, so no two users are farther apart than that.
  const double cx = Uniform(rng, 0.0, a), cy = Uniform(rng, 0.0, a);
  const double radius = 0.5 * env.users.max_spread_m;
  scenario_.users.resize(env.users.count);
  for (Point3& user : scenario_.users) {
    const double r = radius * std::sqrt(Uniform01(rng));
    const double theta = kTwoPi * Uniform01(rng);
    user = {Clamp(cx + r * std::cos(theta), 0.0, a), Clamp(cy + r * std::sin(theta), 0.0, a),
            env.users.height_m};
  }
}

void Environment::PlaceUavs(std::mt19937_64& rng) {
  const UavsConfig& uavs = config_.env.uavs;
  const double a = area_m_;
  scenario_.uavs.resize(num_uavs_);
  if (uavs.start == "above_bs") {
    const double z = Clamp(uavs.start_height_m, uavs.min_height_m, uavs.max_height_m);
    for (int u = 0; u < num_uavs_; ++u) {
      double x = scenario_.bs.x, y = scenario_.bs.y;
      if (num_uavs_ > 1) {
        const double theta = kTwoPi * u / num_uavs_;
        x += kStartCircleM * std::cos(theta);
        y += kStartCircleM * std::sin(theta);
      }
      scenario_.uavs[u] = {Clamp(x, 0.0, a), Clamp(y, 0.0, a), z};
    }
  } else if (uavs.start == "random") {
    for (Point3& p : scenario_.uavs) {
      p.x = Uniform(rng, 0.0, a);
      p.y = Uniform(rng, 0.0, a);
      p.z = Uniform(rng, uavs.min_height_m, uavs.max_height_m);
    }
  } else {
    throw std::invalid_argument("env.uavs.start: must be above_bs or random, got \"" + uavs.start +
                                "\"");
  }
}

void Environment::MoveUsers() {
  const UsersConfig& users = config_.env.users;
  if (users.mobility != "random_walk") return;
  const double a = area_m_, step = users.speed_m_per_step;
  for (Point3& user : scenario_.users) {
    const double theta = kTwoPi * Uniform01(episode_rng_);
    user.x = Clamp(user.x + step * std::cos(theta), 0.0, a);
    user.y = Clamp(user.y + step * std::sin(theta), 0.0, a);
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
      const std::vector<float> map = CoverageMap(*terrain_, radio_, positions, options);
      maps[m] = Eigen::Map<const RowMatrixXf>(map.data(), g, g);
    }
    compressor_->FitBatch(maps);
    done += count;
  }
  compressor_->Freeze();
}

}  // namespace uavrelay
