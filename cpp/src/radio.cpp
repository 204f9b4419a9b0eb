#include "uavrelay/radio.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "uavrelay/error.hpp"
#include "uavrelay/knife_edge.hpp"

namespace uavrelay {

namespace {
constexpr double kSpeedOfLight = 299792458.0;
}  // namespace

void RadioModel::Validate() const {
  RequirePositive("carrier_hz", carrier_hz);
  RequirePositive("earth_k", earth_k);
  RequireFinite("forest_loss_db", forest_loss_db);
  if (forest_loss_db < 0.0) {
    throw std::invalid_argument("forest_loss_db: must be >= 0, got " +
                                FormatValue(forest_loss_db));
  }
  RequireFinite("canopy_height_m", canopy_height_m);
  if (canopy_height_m < 0.0) {
    throw std::invalid_argument("canopy_height_m: must be >= 0, got " +
                                FormatValue(canopy_height_m));
  }
}

double RadioModel::wavelength_m() const { return kSpeedOfLight / carrier_hz; }

void ValidateTerminal(const Terrain& terrain, const std::string& name,
                      const Point3& p) {
  terrain.RequireInside(name, p.x, p.y);
  RequireFinite(name + ".z", p.z);
  if (p.z < 0.0) {
    throw std::invalid_argument(name + ".z: height above ground must be >= 0 m"
                                ", got " + FormatValue(p.z) +
                                " (below ground)");
  }
}

void SampleProfileInto(const Terrain& terrain, const RadioModel& radio,
                       const Point3& tx, double tx_abs, const Point3& rx,
                       double rx_abs, PathProfile* profile) {
  const double dx = rx.x - tx.x, dy = rx.y - tx.y;
  const double d = std::sqrt(dx * dx + dy * dy);
  profile->distance_m = d;
  profile->tx_height_m = tx_abs;
  profile->rx_height_m = rx_abs;
  profile->distances_m.clear();
  profile->heights_m.clear();
  const int segments =
      std::max(1, static_cast<int>(std::ceil(d / terrain.cell_size_m() - 1e-9)));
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

// 1/k for k = 0.. (entry 0 unused), grown per thread as longer paths come.
const double* Reciprocals(int n) {
  thread_local std::vector<double> table(1, 0.0);
  if (static_cast<int>(table.size()) <= n) {
    const int old = static_cast<int>(table.size());
    table.resize(std::max(n + 1, 2 * old));
    for (int k = old; k < static_cast<int>(table.size()); ++k) table[k] = 1.0 / k;
  }
  return table.data();
}

// Bilinear ground height without the border clamps of Terrain::GroundAt,
// for points inside the hull of the cell centres.
struct InteriorGround {
  const float* e;
  int cells;
  double inv_cell;
  double operator()(double x, double y) const {
    const double u = x * inv_cell - 0.5;
    const double v = y * inv_cell - 0.5;
    int j = static_cast<int>(u);
    int i = static_cast<int>(v);
    if (j > cells - 2) j = cells - 2;
    if (i > cells - 2) i = cells - 2;
    const double fu = u - j, fv = v - i;
    const float* r0 = e + static_cast<std::size_t>(i) * cells + j;
    const float* r1 = r0 + cells;
    const double top = r0[0] + fu * (r0[1] - r0[0]);
    const double bottom = r1[0] + fu * (r1[1] - r1[0]);
    return top + fv * (bottom - top);
  }
};

// `single` and `bullington` in one pass over the profile, without storing
// it: the same sample points, heights and maxima as SampleProfileInto +
// DiffractionLossDb, with the divisions by d_i and d - d_i replaced by
// (m / d) / k factors from a table.
template <typename Ground>
double FusedLossDb(const Ground& ground, Diffraction method, double x0,
                   double y0, double dx, double dy, double d, int segments,
                   double hts, double hrs, double inv_2ka,
                   double wavelength_m) {
  const double* inv = Reciprocals(segments);
  const double step = 1.0 / segments;
  const double m_over_d = segments / d;
  const double slope = (hrs - hts) / d;
  double key = -1.0e300, s_tim = -1.0e300, s_rim = -1.0e300;
  for (int k = 1; k < segments; ++k) {
    const double t = k * step;
    const double dk = t * d;
    const double h = ground(x0 + t * dx, y0 + t * dy) + dk * (d - dk) * inv_2ka;
    const double r1 = m_over_d * inv[k];             // 1 / d_k
    const double r2 = m_over_d * inv[segments - k];  // 1 / (d - d_k)
    const double e = h - (hts + slope * dk);
    // Plain comparisons: std::fmax is a libm call without -ffast-math.
    const double kk = e * std::fabs(e) * r1 * r2;
    key = kk > key ? kk : key;
    if (method == Diffraction::kBullington) {
      const double a = (h - hts) * r1, b = (h - hrs) * r2;
      s_tim = a > s_tim ? a : s_tim;
      s_rim = b > s_rim ? b : s_rim;
    }
  }
  const double v_max = FresnelFromOrderKey(key, d, wavelength_m);
  if (method == Diffraction::kSingle) return KnifeEdgeLossDb(v_max);
  return BullingtonFromMaxima(d, hts, hrs, s_tim, s_rim, v_max, wavelength_m);
}

bool InsideCentreHull(const Terrain& t, double x, double y) {
  const double lo = 0.5 * t.cell_size_m(), hi = t.size_m() - lo;
  return x >= lo && x <= hi && y >= lo && y <= hi;
}

}  // namespace

ChannelGain ChannelGainUnchecked(const Terrain& terrain, const RadioModel& radio,
                                 const Point3& tx, double tx_abs,
                                 const Point3& rx, Link link,
                                 double log10_carrier, double wavelength_m,
                                 PathProfile* scratch) {
  const double rx_abs = terrain.GroundAt(rx.x, rx.y) + rx.z;
  double horizontal_m;
  double diffraction_loss_db = 0.0;
  if (radio.diffraction == Diffraction::kNone) {
    horizontal_m = std::hypot(rx.x - tx.x, rx.y - tx.y);  // no profile needed
  } else if (radio.diffraction != Diffraction::kDeygout) {
    const double dx = rx.x - tx.x, dy = rx.y - tx.y;
    horizontal_m = std::sqrt(dx * dx + dy * dy);
    const int segments = std::max(
        1, static_cast<int>(std::ceil(horizontal_m / terrain.cell_size_m() - 1e-9)));
    if (segments >= 2) {
      const double inv_2ka = 1.0 / (2.0 * radio.earth_k * kEarthRadiusM);
      if (InsideCentreHull(terrain, tx.x, tx.y) &&
          InsideCentreHull(terrain, rx.x, rx.y)) {
        const InteriorGround ground{terrain.elevation().data(), terrain.cells(),
                                    1.0 / terrain.cell_size_m()};
        diffraction_loss_db = FusedLossDb(ground, radio.diffraction, tx.x, tx.y, dx,
                                          dy, horizontal_m, segments, tx_abs, rx_abs,
                                          inv_2ka, wavelength_m);
      } else {
        auto ground = [&terrain](double x, double y) { return terrain.GroundAt(x, y); };
        diffraction_loss_db = FusedLossDb(ground, radio.diffraction, tx.x, tx.y, dx,
                                          dy, horizontal_m, segments, tx_abs, rx_abs,
                                          inv_2ka, wavelength_m);
      }
    }
  } else {
    SampleProfileInto(terrain, radio, tx, tx_abs, rx, rx_abs, scratch);
    horizontal_m = scratch->distance_m;
    diffraction_loss_db =
        DiffractionLossDb(radio.diffraction, *scratch, wavelength_m);
  }
  const double dz = rx_abs - tx_abs;
  const double d3 = std::fmax(std::sqrt(horizontal_m * horizontal_m + dz * dz),
                              kMinLinkDistanceM);
  ChannelGain gain;
  gain.distance_m = d3;
  gain.path_loss_db = PathLossDbUnchecked(std::log10(d3), log10_carrier, link);
  gain.diffraction_db = -diffraction_loss_db;
  if (rx.z < radio.canopy_height_m && terrain.ForestAtPoint(rx.x, rx.y)) {
    gain.forest_db = -radio.forest_loss_db;
  }
  return gain;
}

PathProfile SampleProfile(const Terrain& terrain, const RadioModel& radio,
                          const Point3& tx, const Point3& rx) {
  radio.Validate();
  ValidateTerminal(terrain, "tx_xyz", tx);
  ValidateTerminal(terrain, "rx_xyz", rx);
  PathProfile profile;
  SampleProfileInto(terrain, radio, tx, terrain.GroundAt(tx.x, tx.y) + tx.z, rx,
                    terrain.GroundAt(rx.x, rx.y) + rx.z, &profile);
  return profile;
}

ChannelGain ChannelGainDb(const Terrain& terrain, const RadioModel& radio,
                          const Point3& tx, const Point3& rx, Link link) {
  radio.Validate();
  ValidateTerminal(terrain, "tx_xyz", tx);
  ValidateTerminal(terrain, "rx_xyz", rx);
  PathProfile scratch;
  return ChannelGainUnchecked(terrain, radio, tx,
                              terrain.GroundAt(tx.x, tx.y) + tx.z, rx, link,
                              std::log10(radio.carrier_hz), radio.wavelength_m(),
                              &scratch);
}

}  // namespace uavrelay
