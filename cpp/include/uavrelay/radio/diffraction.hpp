// Terrain diffraction loss over a path profile (the KED term of eqs. 1-2).
//
// The paper models terrain blockage as knife-edge diffraction and omits the
// expressions; we implement ITU-R P.526 (details
// in docs/model.md). Methods:
//   kNone        0 dB.
//   kSingle      J(v) at the intermediate profile point of largest v.
//   kBullington  ITU-R P.526 s.4.5.1 / P.452 s.4.2.1: the Bullington
//                equivalent edge (intersection of the steepest rays from both
//                terminals), L = Luc + (1 - exp(-Luc/6)) (10 + 0.02 d_km).
//   kDeygout     ITU-R P.526 method for up to three edges: principal edge p,
//                then the largest edge on each side,
//                L = J(vp) + T [J(vt) + J(vr) + C], T = 1 - exp(-J(vp)/6),
//                C = 10 + 0.04 d_km; 0 when vp <= -0.78.
// Earth curvature enters as the bulge d1 d2 / (2 k a) added to the terrain
// heights (effective Earth radius k a, a = 6371 km).
#pragma once

#include <cmath>
#include <string>
#include <vector>

namespace uavrelay {

enum class Diffraction { kNone, kSingle, kBullington, kDeygout };

// "none", "single", "bullington", "deygout"; throws std::invalid_argument
// naming `diffraction` and the value otherwise.
Diffraction ParseDiffraction(const std::string& name);
const char* DiffractionName(Diffraction method);
// The names ParseDiffraction takes, in the order above.
const std::vector<std::string>& DiffractionNames();

inline constexpr double kEarthRadiusM = 6371.0e3;

// A terrain profile between two terminals: heights_m[k] is the terrain height
// (above sea level, Earth bulge already added) at horizontal distance
// distances_m[k] from the transmitter, for intermediate points only
// (0 < distances_m[k] < distance_m, increasing).
struct PathProfile {
  double distance_m = 0.0;   // horizontal length of the path
  double tx_height_m = 0.0;  // transmitter antenna, above sea level
  double rx_height_m = 0.0;  // receiver antenna, above sea level
  std::vector<double> distances_m;
  std::vector<double> heights_m;
};

// Diffraction loss in dB (>= 0) of `method` over `profile`.
double DiffractionLossDb(Diffraction method, const PathProfile& profile, double wavelength_m);

// Building blocks shared by DiffractionLossDb and the fused single-pass
// profile loop of radio.cpp (which never stores the profile).
//
// Edges are ordered by the key s = e |e| / (d1 d2) (e: height above the
// terminal line), which orders like v; v itself is recovered from the key
// of the winner: v |v| = s * 2 d / lambda.
inline double FresnelFromOrderKey(double key, double distance_m, double wavelength_m) {
  const double v2 = key * 2.0 * distance_m / wavelength_m;
  return v2 >= 0.0 ? std::sqrt(v2) : -std::sqrt(-v2);
}

// Bullington's loss (kBullington above) from the profile maxima:
// s_tim = max (h_i - h_ts) / d_i, s_rim = max (h_i - h_rs) / (d - d_i), and
// v_los = the largest v of an intermediate point (used when the path is in
// line of sight, s_tim < (h_rs - h_ts) / d).
double BullingtonFromMaxima(double distance_m, double tx_height_m, double rx_height_m, double s_tim,
                            double s_rim, double v_los, double wavelength_m);

}  // namespace uavrelay
