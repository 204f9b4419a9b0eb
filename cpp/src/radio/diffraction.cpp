#include "uavrelay/radio/diffraction.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "uavrelay/radio/knife_edge.hpp"

namespace uavrelay {

Diffraction ParseDiffraction(const std::string& name) {
  for (Diffraction d : {Diffraction::kNone, Diffraction::kSingle, Diffraction::kBullington,
                        Diffraction::kDeygout}) {
    if (name == DiffractionName(d)) return d;
  }
  throw std::invalid_argument(
      "diffraction: must be one of none, single, bullington, deygout; got \"" + name + "\"");
}

const std::vector<std::string>& DiffractionNames() {
  static const std::vector<std::string> names = {
      DiffractionName(Diffraction::kNone), DiffractionName(Diffraction::kSingle),
      DiffractionName(Diffraction::kBullington), DiffractionName(Diffraction::kDeygout)};
  return names;
}

const char* DiffractionName(Diffraction method) {
  switch (method) {
    case Diffraction::kNone:
      return "none";
    case Diffraction::kSingle:
      return "single";
    case Diffraction::kBullington:
      return "bullington";
    case Diffraction::kDeygout:
      return "deygout";
  }
  return "unknown";
}

namespace {

struct Edge {
  int index = -1;       // profile index, -1 when the range has no point
  double v = -1.0e300;  // Fresnel parameter
};

// The point of largest v among profile indices [first, last) for the
// sub-path from terminal A (distance da, height ha) to terminal B (db, hb).
// Compares v |v| scaled by 1/(d1 d2), which orders like v, so only the
// winner pays a square root.
Edge LargestEdge(const PathProfile& p, int first, int last, double da, double ha, double db,
                 double hb, double wavelength_m) {
  const double length = db - da;
  const double slope = (hb - ha) / length;
  double best = -1.0e300;
  int best_index = -1;
  for (int k = first; k < last; ++k) {
    const double d1 = p.distances_m[k] - da;
    const double d2 = db - p.distances_m[k];
    const double e = p.heights_m[k] - (ha + slope * d1);
    const double s = e * std::fabs(e) / (d1 * d2);
    if (s > best) {
      best = s;
      best_index = k;
    }
  }
  Edge edge;
  if (best_index < 0) return edge;
  edge.index = best_index;
  edge.v = FresnelFromOrderKey(best, length, wavelength_m);
  return edge;
}

double SingleEdge(const PathProfile& p, double wavelength_m) {
  const int n = static_cast<int>(p.distances_m.size());
  const Edge e =
      LargestEdge(p, 0, n, 0.0, p.tx_height_m, p.distance_m, p.rx_height_m, wavelength_m);
  return e.index < 0 ? 0.0 : KnifeEdgeLossDb(e.v);
}

double Bullington(const PathProfile& p, double wavelength_m) {
  const int n = static_cast<int>(p.distances_m.size());
  if (n == 0) return 0.0;
  const double d = p.distance_m, hts = p.tx_height_m, hrs = p.rx_height_m;
  double s_tim = -1.0e300, s_rim = -1.0e300;
  for (int k = 0; k < n; ++k) {
    s_tim = std::fmax(s_tim, (p.heights_m[k] - hts) / p.distances_m[k]);
    s_rim = std::fmax(s_rim, (p.heights_m[k] - hrs) / (d - p.distances_m[k]));
  }
  const Edge e = LargestEdge(p, 0, n, 0.0, hts, d, hrs, wavelength_m);
  return BullingtonFromMaxima(d, hts, hrs, s_tim, s_rim, e.v, wavelength_m);
}

double Deygout(const PathProfile& p, double wavelength_m) {
  const int n = static_cast<int>(p.distances_m.size());
  const double d = p.distance_m;
  const Edge principal = LargestEdge(p, 0, n, 0.0, p.tx_height_m, d, p.rx_height_m, wavelength_m);
  if (principal.index < 0 || !(principal.v > kKnifeEdgeThresholdV)) return 0.0;
  const double jp = KnifeEdgeLossDb(principal.v);
  const double dp = p.distances_m[principal.index];
  const double hp = p.heights_m[principal.index];
  const Edge tx_side = LargestEdge(p, 0, principal.index, 0.0, p.tx_height_m, dp, hp, wavelength_m);
  const Edge rx_side =
      LargestEdge(p, principal.index + 1, n, dp, hp, d, p.rx_height_m, wavelength_m);
  const double jt = tx_side.index < 0 ? 0.0 : KnifeEdgeLossDb(tx_side.v);
  const double jr = rx_side.index < 0 ? 0.0 : KnifeEdgeLossDb(rx_side.v);
  const double t = 1.0 - std::exp(-jp / 6.0);
  const double c = 10.0 + 0.04 * d * 1.0e-3;
  return jp + t * (jt + jr + c);
}

}  // namespace

double BullingtonFromMaxima(double d, double hts, double hrs, double s_tim, double s_rim,
                            double v_los, double wavelength_m) {
  const double s_tr = (hrs - hts) / d;
  double luc;
  if (s_tim < s_tr) {
    luc = KnifeEdgeLossDb(v_los);  // line of sight: the largest-v point
  } else {
    // The Bullington point: where the steepest rays from both ends meet.
    const double denom = s_tim + s_rim;
    double db = denom > 0.0 ? (hrs - hts + s_rim * d) / denom : 0.5 * d;
    db = std::fmin(std::fmax(db, 1.0e-6 * d), d * (1.0 - 1.0e-6));
    const double h = hts + s_tim * db - (hts * (d - db) + hrs * db) / d;
    luc = KnifeEdgeLossDb(FresnelParameter(h, db, d - db, wavelength_m));
  }
  return luc + (1.0 - std::exp(-luc / 6.0)) * (10.0 + 0.02 * d * 1.0e-3);
}

double DiffractionLossDb(Diffraction method, const PathProfile& profile, double wavelength_m) {
  if (profile.distances_m.empty() || method == Diffraction::kNone) return 0.0;
  switch (method) {
    case Diffraction::kSingle:
      return SingleEdge(profile, wavelength_m);
    case Diffraction::kBullington:
      return Bullington(profile, wavelength_m);
    case Diffraction::kDeygout:
      return Deygout(profile, wavelength_m);
    case Diffraction::kNone:
      break;
  }
  return 0.0;
}

}  // namespace uavrelay
