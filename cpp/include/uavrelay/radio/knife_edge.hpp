// Single knife-edge diffraction loss J(v), ITU-R P.526 eq. 31.
//
//   J(v) = 6.9 + 20 log10( sqrt((v - 0.1)^2 + 1) + v - 0.1 )  for v > -0.78,
//   J(v) = 0                                                   otherwise,
// a loss in dB (positive). J(0) = 6.0329 dB, J(1) = 13.9257 dB.
//
// v is the Fresnel-Kirchhoff diffraction parameter of an edge at height h
// (metres, positive above the line between the terminals) at distances d1,
// d2 (metres) from them, wavelength lambda (metres):
//   v = h sqrt( (2 / lambda) (1/d1 + 1/d2) ).
#pragma once

#include <cmath>

namespace uavrelay {

// The constants of P.526 eq. 31, shared by the scalar and vector forms.
inline constexpr double kKnifeEdgeThresholdV = -0.78;
inline constexpr double kKnifeEdgeOffsetDb = 6.9;
inline constexpr double kKnifeEdgeSlopeDb = 20.0;
inline constexpr double kKnifeEdgeShiftV = 0.1;

// J(v) in dB; non-finite v gives NaN (callers validate their inputs).
inline double KnifeEdgeLossDb(double v) {
  if (!(v > kKnifeEdgeThresholdV)) return std::isnan(v) ? v : 0.0;
  const double t = v - kKnifeEdgeShiftV;
  return kKnifeEdgeOffsetDb + kKnifeEdgeSlopeDb * std::log10(std::sqrt(t * t + 1.0) + t);
}

// Fresnel parameter v for an edge of height h above the terminal line.
inline double FresnelParameter(double h_m, double d1_m, double d2_m, double wavelength_m) {
  return h_m * std::sqrt(2.0 / wavelength_m * (1.0 / d1_m + 1.0 / d2_m));
}

}  // namespace uavrelay
