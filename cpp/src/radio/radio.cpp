#include "uavrelay/radio/radio.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "radio/profile_walk.hpp"
#include "uavrelay/error.hpp"
#include "uavrelay/radio/knife_edge.hpp"

namespace uavrelay {

namespace {
constexpr double kSpeedOfLight = 299792458.0;
}  // namespace

void RadioModel::Validate() const {
  RequirePositive("carrier_hz", carrier_hz);
  RequirePositive("earth_k", earth_k);
  RequireFinite("forest_loss_db", forest_loss_db);
  if (forest_loss_db < 0.0) {
    throw std::invalid_argument("forest_loss_db: must be >= 0, got " + FormatValue(forest_loss_db));
  }
  RequireFinite("canopy_height_m", canopy_height_m);
  if (canopy_height_m < 0.0) {
    throw std::invalid_argument("canopy_height_m: must be >= 0, got " +
                                FormatValue(canopy_height_m));
  }
}

double RadioModel::wavelength_m() const { return kSpeedOfLight / carrier_hz; }

void ValidateTerminal(const Terrain& terrain, const std::string& name, const Point3& p) {
  terrain.RequireInside(name, p.x, p.y);
  RequireFinite(name + ".z", p.z);
  if (p.z < 0.0) {
    throw std::invalid_argument(name +
                                ".z: height above ground must be >= 0 m"
                                ", got " +
                                FormatValue(p.z) + " (below ground)");
  }
}

void SampleProfileInto(const Terrain& terrain, const RadioModel& radio, const Point3& tx,
                       double tx_abs, const Point3& rx, double rx_abs, PathProfile* profile) {
  const double dx = rx.x - tx.x, dy = rx.y - tx.y;
  const double d = std::sqrt(dx * dx + dy * dy);
  profile->distance_m = d;
  profile->tx_height_m = tx_abs;
  profile->rx_height_m = rx_abs;
  profile->distances_m.clear();
  profile->heights_m.clear();
  const int segments = std::max(1, static_cast<int>(std::ceil(d / terrain.cell_size_m() - 1e-9)));
  if (segments < 2) return;
  const double inv_2ka = 1.0 / (2.0 * radio.earth_k * kEarthRadiusM);
  const double step = 1.0 / segments;
  for (int k = 1; k < segments; ++k) {
    const double t = k * step;
    const double dk = t * d;
    profile->distances_m.push_back(dk);
    profile->heights_m.push_back(terrain.GroundAt(tx.x + t * dx, tx.y + t * dy) +
                                 dk * (d - dk) * inv_2ka);
  }
}

namespace {

// Single or Bullington loss from the maxima of a profile walk.
double LossFromMaxima(Diffraction method, const internal::ProfileMaxima& m, double d, double hts,
                      double hrs, double wavelength_m) {
  const double v_max = FresnelFromOrderKey(m.key, d, wavelength_m);
  if (method == Diffraction::kSingle) return KnifeEdgeLossDb(v_max);
  return BullingtonFromMaxima(d, hts, hrs, m.s_tim, m.s_rim, v_max, wavelength_m);
}

bool InsideCentreHull(const Terrain& t, double x, double y) {
  const double lo = 0.5 * t.cell_size_m(), hi = t.size_m() - lo;
  return x >= lo && x <= hi && y >= lo && y <= hi;
}

}  // namespace

ChannelGain ChannelGainUnchecked(const Terrain& terrain, const RadioModel& radio, const Point3& tx,
                                 double tx_abs, const Point3& rx, Link link, double log10_carrier,
                                 double wavelength_m, PathProfile* scratch) {
  const double rx_abs = terrain.GroundAt(rx.x, rx.y) + rx.z;
  double horizontal_m;
  double diffraction_loss_db = 0.0;
  if (radio.diffraction == Diffraction::kNone) {
    horizontal_m = std::hypot(rx.x - tx.x, rx.y - tx.y);  // no profile needed
  } else if (radio.diffraction != Diffraction::kDeygout) {
    const double dx = rx.x - tx.x, dy = rx.y - tx.y;
    horizontal_m = std::sqrt(dx * dx + dy * dy);
    const int segments =
        std::max(1, static_cast<int>(std::ceil(horizontal_m / terrain.cell_size_m() - 1e-9)));
    if (segments >= 2) {
      internal::ProfileWalk w;
      w.elevation = terrain.elevation().data();
      w.cells = terrain.cells();
      w.inv_cell = 1.0 / terrain.cell_size_m();
      w.x0 = tx.x;
      w.y0 = tx.y;
      w.dx = dx;
      w.dy = dy;
      w.d = horizontal_m;
      w.segments = segments;
      w.hts = tx_abs;
      w.hrs = rx_abs;
      w.inv_2ka = 1.0 / (2.0 * radio.earth_k * kEarthRadiusM);
      w.inv = internal::Reciprocals(segments);
      w.bullington = radio.diffraction == Diffraction::kBullington;
      internal::PrepareWalk(&w);
      const internal::ProfileMaxima m =
          InsideCentreHull(terrain, tx.x, tx.y) && InsideCentreHull(terrain, rx.x, rx.y)
              ? internal::WalkInteriorProfile(w)
              : internal::WalkClampedProfile(w);
      diffraction_loss_db =
          LossFromMaxima(radio.diffraction, m, horizontal_m, tx_abs, rx_abs, wavelength_m);
    }
  } else {
    SampleProfileInto(terrain, radio, tx, tx_abs, rx, rx_abs, scratch);
    horizontal_m = scratch->distance_m;
    diffraction_loss_db = DiffractionLossDb(radio.diffraction, *scratch, wavelength_m);
  }
  const double dz = rx_abs - tx_abs;
  const double d3 = std::fmax(std::sqrt(horizontal_m * horizontal_m + dz * dz), kMinLinkDistanceM);
  ChannelGain gain;
  gain.distance_m = d3;
  gain.path_loss_db = PathLossDbUnchecked(std::log10(d3), log10_carrier, link);
  gain.diffraction_db = -diffraction_loss_db;
  if (rx.z < radio.canopy_height_m && terrain.ForestAtPoint(rx.x, rx.y)) {
    gain.forest_db = -radio.forest_loss_db;
  }
  return gain;
}

PathProfile SampleProfile(const Terrain& terrain, const RadioModel& radio, const Point3& tx,
                          const Point3& rx) {
  radio.Validate();
  ValidateTerminal(terrain, "tx_xyz", tx);
  ValidateTerminal(terrain, "rx_xyz", rx);
  PathProfile profile;
  SampleProfileInto(terrain, radio, tx, terrain.GroundAt(tx.x, tx.y) + tx.z, rx,
                    terrain.GroundAt(rx.x, rx.y) + rx.z, &profile);
  return profile;
}

ChannelGain ChannelGainDb(const Terrain& terrain, const RadioModel& radio, const Point3& tx,
                          const Point3& rx, Link link) {
  radio.Validate();
  ValidateTerminal(terrain, "tx_xyz", tx);
  ValidateTerminal(terrain, "rx_xyz", rx);
  PathProfile scratch;
  return ChannelGainUnchecked(terrain, radio, tx, terrain.GroundAt(tx.x, tx.y) + tx.z, rx, link,
                              std::log10(radio.carrier_hz), radio.wavelength_m(), &scratch);
}

}  // namespace uavrelay
