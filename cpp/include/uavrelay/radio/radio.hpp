// The channel model of the paper, eqs. 1-2: h = PL + KED + F (all gains, dB).
//
//   PL   distance-dependent path loss, eq. 3 (BS link) or eq. 4 (UAV link);
//   KED  terrain diffraction over the profile between the terminals
//        (diffraction.hpp), entered as -loss;
//   F    vegetation: -forest_loss_db when the receiving end stands in a
//        forest cell below the canopy (canopy_height_m above ground).
// Received power P = P_tx + h (paper, section II-A).
//
// Profiles are sampled along the straight horizontal line between the
// terminals at about one cell spacing (ceil(d / cell) segments), intermediate
// points only, with bilinear terrain heights plus the Earth bulge.
#pragma once

#include <string>

#include "uavrelay/radio/diffraction.hpp"
#include "uavrelay/radio/path_loss.hpp"
#include "uavrelay/terrain/geometry.hpp"
#include "uavrelay/terrain/terrain.hpp"

namespace uavrelay {

struct RadioModel {
  double carrier_hz = 2.0e9;  // carrier frequency fc, Hz (> 0)
  Diffraction diffraction = Diffraction::kBullington;
  double earth_k = 4.0 / 3.0;     // effective Earth radius factor (> 0)
  double forest_loss_db = 5.0;    // F_j of the paper, dB (>= 0)
  double canopy_height_m = 20.0;  // receivers below this AGL see F (>= 0)

  // Throws std::invalid_argument naming the field and value.
  void Validate() const;
  double wavelength_m() const;
};

// Breakdown of one link's gain; all in dB, gains negative.
struct ChannelGain {
  double path_loss_db = 0.0;    // PL (eq. 3 or 4)
  double diffraction_db = 0.0;  // -KED loss
  double forest_db = 0.0;       // -F
  double distance_m = 0.0;      // 3-D distance
  double total_db() const { return path_loss_db + diffraction_db + forest_db; }
};

// Distances below this are clamped (path loss is not defined at d = 0).
inline constexpr double kMinLinkDistanceM = 1.0;

// Eqs. 1-2 between tx and rx (x, y in the grid frame, z above ground).
// Throws std::invalid_argument for coordinates that are non-finite, outside
// the area, or below ground, naming the argument ("tx_xyz", "rx_xyz").
ChannelGain ChannelGainDb(const Terrain& terrain, const RadioModel& radio, const Point3& tx,
                          const Point3& rx, Link link);

// Throws std::invalid_argument naming `name` unless p is finite, inside the
// area and not below ground.
void ValidateTerminal(const Terrain& terrain, const std::string& name, const Point3& p);

// The hot path of ChannelGainDb, without validation: tx_abs is the
// transmitter's height above sea level (ground + tx.z), log10_carrier and
// wavelength_m come from `radio`, and scratch is reused across calls.
ChannelGain ChannelGainUnchecked(const Terrain& terrain, const RadioModel& radio, const Point3& tx,
                                 double tx_abs, const Point3& rx, Link link, double log10_carrier,
                                 double wavelength_m, PathProfile* scratch);

// Builds the profile ChannelGainDb uses (exposed for tests and analysis).
PathProfile SampleProfile(const Terrain& terrain, const RadioModel& radio, const Point3& tx,
                          const Point3& rx);

}  // namespace uavrelay
