// Distance-dependent path loss of the paper, eqs. 3-4, as a gain in dB.
//
// Sign convention of the paper: the returned value is PL, a gain (negative
// for any realistic link), so that received power = P_tx + PL + ... .
//   Link::kBs  (BS -> UAV backhaul, eq. 3, free space):
//     PL = -(20.0 log10 d + 20.0 log10 fc - 147.55)
//   Link::kUav (UAV -> user, eq. 4, path-loss exponent 2.13, as printed):
//     PL = -(21.3 log10 d + 21.3 log10 fc - 157.2)
// d: 3-D distance in metres (> 0); fc: carrier frequency in Hz (> 0).
#pragma once

#include <string>

namespace uavrelay {

enum class Link { kUav, kBs };

// "uav" or "bs"; throws std::invalid_argument naming `link` otherwise.
Link ParseLink(const std::string& name);
const char* LinkName(Link link);

// Eqs. 3-4. Throws std::invalid_argument for non-positive or non-finite
// distance_m or carrier_hz.
double PathLossDb(double distance_m, double carrier_hz, Link link);

// The coefficients of eqs. 3-4: PL = -(slope log10 d + slope log10 fc - offset_db).
struct PathLossCoefficients {
  double slope;
  double offset_db;
};
inline constexpr PathLossCoefficients kBsPathLoss{/*slope=*/20.0, /*offset_db=*/147.55};
inline constexpr PathLossCoefficients kUavPathLoss{/*slope=*/21.3, /*offset_db=*/157.2};
inline constexpr PathLossCoefficients PathLossFor(Link link) {
  return link == Link::kBs ? kBsPathLoss : kUavPathLoss;
}

// The same without argument checks, for hot loops (and, with the same
// coefficients, the vector kernels of cpp/src/coverage/).
inline double PathLossDbUnchecked(double log10_distance, double log10_carrier, Link link) {
  const PathLossCoefficients c = PathLossFor(link);
  return -(c.slope * log10_distance + c.slope * log10_carrier - c.offset_db);
}

}  // namespace uavrelay
