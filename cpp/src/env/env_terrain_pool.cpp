// Environment (env.hpp): the terrain and its pool (env.terrain.pool_size,
// env.terrain.split; docs/env.md).
//
// Without a pool (pool_size 0, split none) the environment has one terrain,
// synthetic from env.terrain.seed (or the run's seed), or cut from the DEM
// at env.terrain.center (or the raster's centre). A pool of K members (K =
// pool_size, or 1 when pool_size is 0 and a split is set) is built at
// construction:
//   synthetic  member k has seed base + k, base = 0 for split "train",
//              kHeldoutTerrainSeedBase for "heldout", env.terrain.seed (or
//              the run's seed) for "none";
//   file       member k is a tile of env.area_m side whose centre is drawn
//              uniformly so that the whole tile lies in the split's region
//              of the DEM's data box (Terrain::FileBounds): x <= the split
//              line for "train", x >= it for "heldout", the whole box for
//              "none"; the line is at min_x + (1 - heldout_fraction) *
//              width. The centres come from a stream of env.terrain.seed
//              (or the run's seed).
// One member is chosen per scenario draw (PickTerrain), uniformly, only when
// the pool has more than one.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "random_bits.hpp"
#include "uavrelay/env/env.hpp"
#include "uavrelay/error.hpp"

namespace uavrelay {
namespace {

// Stream of DeriveSeed for the tile centres of a DEM pool.
constexpr std::uint64_t kTileStream = 4;

struct Region {
  double x0, x1, y0, y1;
};

// The split's part of the DEM's data box, in the grid CRS's units.
Region SplitRegion(const RasterBounds& b, const TerrainConfig& t) {
  const double line = b.min_x + (1.0 - t.heldout_fraction) * (b.max_x - b.min_x);
  if (t.split == "train") return {b.min_x, line, b.min_y, b.max_y};
  if (t.split == "heldout") return {line, b.max_x, b.min_y, b.max_y};
  return {b.min_x, b.max_x, b.min_y, b.max_y};
}

std::string RegionName(const TerrainConfig& t) {
  return t.split == "none" ? "data box" : t.split + " region";
}

}  // namespace

void Environment::BuildTerrain() {
  const EnvConfig& env = config_.env;
  const TerrainConfig& t = env.terrain;
  const bool pooled = t.pool_size > 0 || t.split != "none";
  const int members = std::max(1, t.pool_size);
  terrains_.clear();
  if (t.source == "synthetic") {
    std::uint64_t base = static_cast<std::uint64_t>(t.seed ? *t.seed : config_.seed);
    if (t.split == "train") base = 0;
    if (t.split == "heldout") base = static_cast<std::uint64_t>(kHeldoutTerrainSeedBase);
    terrains_.reserve(members);
    for (int k = 0; k < members; ++k) {
      terrains_.push_back(
          Terrain::Synthetic(env.area_m, env.cells, base + k, t.relief_m, t.forest_fraction));
    }
  } else if (t.source == "file") {
    if (pooled && t.center && t.pool_size > 0) {
      throw std::invalid_argument("env.terrain.center: must be null with env.terrain.pool_size " +
                                  std::to_string(t.pool_size) + " (the tiles are drawn), got [" +
                                  FormatValue((*t.center)[0]) + ", " + FormatValue((*t.center)[1]) +
                                  "]");
    }
    if (pooled && t.center && t.center_is_lonlat) {
      throw std::invalid_argument(
          "env.terrain.center_is_lonlat: must be false with env.terrain.split '" + t.split +
          "' and env.terrain.center set (the tile is checked against the split's region in "
          "the grid's CRS)");
    }
    if (pooled && !(t.pool_size == 0 && t.center)) {
      BuildTilePool(members);
    } else {
      TerrainFileOptions options;
      options.forest_path = t.forest_path;
      options.forest_classes = t.forest_classes;
      options.forest_resampling = t.forest_resampling;
      options.size_m = env.area_m;
      options.cells = env.cells;
      options.center = t.center;
      options.center_is_lonlat = t.center_is_lonlat;
      if (pooled) {  // one explicit tile under a split: it must lie in the region
        const RasterBounds b = Terrain::FileBounds(t.dem_path);
        const Region r = SplitRegion(b, t);
        const double half = 0.5 * env.area_m / b.metres_per_unit;
        const double x = (*t.center)[0], y = (*t.center)[1];
        if (x - half < r.x0 || x + half > r.x1 || y - half < r.y0 || y + half > r.y1) {
          throw std::invalid_argument(
              "env.terrain.center: the tile [" + FormatValue(x - half) + ", " +
              FormatValue(x + half) + "] x [" + FormatValue(y - half) + ", " +
              FormatValue(y + half) + "] does not lie in the " + RegionName(t) + " [" +
              FormatValue(r.x0) + ", " + FormatValue(r.x1) + "] x [" + FormatValue(r.y0) + ", " +
              FormatValue(r.y1) + "] of '" + t.dem_path + "'");
        }
      }
      terrains_.push_back(Terrain::FromFile(t.dem_path, options));
    }
  } else {
    throw std::invalid_argument("env.terrain.source: must be synthetic or file, got \"" + t.source +
                                "\"");
  }
  terrain_index_ = 0;
  terrain_ = &terrains_[0];
}

void Environment::BuildTilePool(int members) {
  const EnvConfig& env = config_.env;
  const TerrainConfig& t = env.terrain;
  const RasterBounds b = Terrain::FileBounds(t.dem_path);
  const Region r = SplitRegion(b, t);
  const double tile = env.area_m / b.metres_per_unit;  // CRS units
  const double width = r.x1 - r.x0, height = r.y1 - r.y0;
  if (width < tile || height < tile) {
    throw std::invalid_argument(
        "env.terrain.split: the " + RegionName(t) + " of '" + t.dem_path + "' is " +
        FormatValue(width * b.metres_per_unit) + " m x " + FormatValue(height * b.metres_per_unit) +
        " m (x in [" + FormatValue(r.x0) + ", " + FormatValue(r.x1) +
        "]), too small for one tile of env.area_m " + FormatValue(env.area_m) + " m");
  }
  const std::int64_t seed = t.seed ? *t.seed : config_.seed;
  std::mt19937_64 rng(DeriveSeed(static_cast<std::uint64_t>(seed), kTileStream));
  TerrainFileOptions options;
  options.forest_path = t.forest_path;
  options.forest_classes = t.forest_classes;
  options.forest_resampling = t.forest_resampling;
  options.size_m = env.area_m;
  options.cells = env.cells;
  options.center_is_lonlat = false;
  terrains_.reserve(members);
  for (int k = 0; k < members; ++k) {
    const double cx = r.x0 + 0.5 * tile + (width - tile) * internal::Uniform01(rng);
    const double cy = r.y0 + 0.5 * tile + (height - tile) * internal::Uniform01(rng);
    options.center = std::array<double, 2>{cx, cy};
    terrains_.push_back(Terrain::FromFile(t.dem_path, options));
  }
}

void Environment::PickTerrain(std::mt19937_64& rng) {
  if (terrains_.size() < 2) return;
  terrain_index_ = static_cast<int>(internal::UniformIndex(rng, terrains_.size()));
  terrain_ = &terrains_[terrain_index_];
}

}  // namespace uavrelay
