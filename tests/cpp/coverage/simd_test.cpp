// The vectorised coverage path against the scalar reference (runtime.hpp,
// cpp/src/radio/profile_walk.hpp, cpp/src/coverage/coverage_row.hpp):
// - the AVX2 and AVX-512 profile walks return bit-identical maxima to the scalar walks,
//   inside the hull of the cell centres and in the border strip;
// - the AVX2 and AVX-512 coverage rows equal the scalar ChannelGain to
//   1e-9 dB (their log10 and exp are not libm's);
// - CoverageMap with SIMD on and off differs by at most one float32 step,
//   for every grid size, UAV position, link and several UAVs.
// Skipped on CPUs without AVX2 (the scalar path is then the only one).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "coverage/coverage_row.hpp"
#include "radio/profile_walk.hpp"
#include "uavrelay/coverage/coverage.hpp"
#include "uavrelay/radio/radio.hpp"
#include "uavrelay/runtime.hpp"
#include "uavrelay/terrain/terrain.hpp"

namespace uavrelay {
namespace {

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

internal::ProfileWalk MakeWalk(const Terrain& t, double x0, double y0, double x1, double y1,
                               bool bullington) {
  internal::ProfileWalk w;
  w.elevation = t.elevation().data();
  w.cells = t.cells();
  w.inv_cell = 1.0 / t.cell_size_m();
  w.x0 = x0;
  w.y0 = y0;
  w.dx = x1 - x0;
  w.dy = y1 - y0;
  w.d = std::sqrt(w.dx * w.dx + w.dy * w.dy);
  w.segments = std::max(2, static_cast<int>(std::ceil(w.d / t.cell_size_m() - 1e-9)));
  w.hts = t.GroundAt(x0, y0) + 120.0;
  w.hrs = t.GroundAt(x1, y1) + 1.5;
  w.inv_2ka = 1.0 / (2.0 * (4.0 / 3.0) * kEarthRadiusM);
  w.inv = internal::Reciprocals(w.segments);
  w.bullington = bullington;
  internal::PrepareWalk(&w);
  return w;
}

class SimdTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!internal::Avx2WalkAvailable()) GTEST_SKIP() << "CPU without AVX2 and FMA";
    avx512_ = internal::Avx512WalkAvailable();  // false under UAVRELAY_SIMD=avx2
  }
  void TearDown() override {
    SetSimdEnabled(true);
    internal::SetAvx512Allowed(avx512_);
  }
  bool avx512_ = false;
};

TEST_F(SimdTest, Avx2WalkIsBitIdenticalToTheScalarWalks) {
  const Terrain t = Terrain::Synthetic(28000.0, 64, 3, 300.0, 0.3);
  std::mt19937 rng(7);
  const double s = t.size_m(), half = 0.5 * t.cell_size_m();
  std::uniform_real_distribution<double> inside(half, s - half), anywhere(0.0, s);
  const std::vector<double> patches = internal::CornerPatches(t);
  const std::vector<float> quads = internal::CornerQuads(t);
  int walks = 0;
  for (int n = 0; n < 2000; ++n) {
    const bool border = n % 2 == 1;  // every other walk may leave the hull
    auto& pick = border ? anywhere : inside;
    const double x0 = pick(rng), y0 = pick(rng), x1 = pick(rng), y1 = pick(rng);
    for (bool bullington : {false, true}) {
      const internal::ProfileWalk w = MakeWalk(t, x0, y0, x1, y1, bullington);
      const internal::ProfileMaxima fast = internal::WalkInteriorProfileAvx2(w);
      const internal::ProfileMaxima ref =
          border ? internal::WalkClampedProfile(w) : internal::WalkInteriorProfileScalar(w);
      ASSERT_TRUE(SameBits(fast.key, ref.key)) << n << ": " << fast.key << " vs " << ref.key;
      ASSERT_TRUE(SameBits(fast.s_tim, ref.s_tim)) << n;
      ASSERT_TRUE(SameBits(fast.s_rim, ref.s_rim)) << n;
      const internal::ProfileMaxima loaded = internal::WalkInteriorProfileAvx2(w, patches.data());
      ASSERT_TRUE(SameBits(loaded.key, ref.key)) << n << ": " << loaded.key << " vs " << ref.key;
      ASSERT_TRUE(SameBits(loaded.s_tim, ref.s_tim)) << n;
      ASSERT_TRUE(SameBits(loaded.s_rim, ref.s_rim)) << n;
      if (internal::Avx512WalkAvailable()) {
        for (const float* q : {static_cast<const float*>(nullptr), quads.data()}) {
          const internal::ProfileMaxima wide = internal::WalkInteriorProfileAvx512(w, q);
          ASSERT_TRUE(SameBits(wide.key, ref.key)) << n << ": " << wide.key << " vs " << ref.key;
          ASSERT_TRUE(SameBits(wide.s_tim, ref.s_tim)) << n;
          ASSERT_TRUE(SameBits(wide.s_rim, ref.s_rim)) << n;
        }
      }
      ++walks;
    }
  }
  // Short walks (1 to 17 points) exercise the repeated or masked lanes.
  for (int segments = 2; segments <= 18; ++segments) {
    internal::ProfileWalk w = MakeWalk(t, 5000.0, 6000.0, 5000.0 + 200.0 * segments, 6100.0, true);
    w.segments = segments;
    w.inv = internal::Reciprocals(segments);
    internal::PrepareWalk(&w);
    const internal::ProfileMaxima ref = internal::WalkInteriorProfileScalar(w);
    for (const double* p : {static_cast<const double*>(nullptr), patches.data()}) {
      const internal::ProfileMaxima fast = internal::WalkInteriorProfileAvx2(w, p);
      EXPECT_TRUE(SameBits(fast.key, ref.key) && SameBits(fast.s_tim, ref.s_tim) &&
                  SameBits(fast.s_rim, ref.s_rim))
          << segments << " segments" << (p ? ", corner patches" : "");
    }
    if (internal::Avx512WalkAvailable()) {
      const internal::ProfileMaxima wide = internal::WalkInteriorProfileAvx512(w);
      EXPECT_TRUE(SameBits(wide.key, ref.key) && SameBits(wide.s_tim, ref.s_tim) &&
                  SameBits(wide.s_rim, ref.s_rim))
          << segments << " segments, avx512";
    }
  }
  EXPECT_EQ(walks, 4000);
}

// wide: the AVX-512 kernel, else the AVX2 kernel; with their corner quads
// (AVX-512) or corner patches (AVX2) when `quads`, else gathers.
void ExpectRowsMatchChannelGain(const Terrain& t, Diffraction method, const Point3& uav, Link link,
                                bool wide, bool quads = false) {
  RadioModel radio;
  radio.diffraction = method;
  const int g = t.cells();
  internal::CoverageRowInputs in;
  in.terrain = &t;
  in.tx_x = uav.x;
  in.tx_y = uav.y;
  in.tx_abs = t.GroundAt(uav.x, uav.y) + uav.z;
  in.rx_height_m = 1.5;
  in.method = method;
  in.inv_2ka = 1.0 / (2.0 * radio.earth_k * kEarthRadiusM);
  in.wavelength_m = radio.wavelength_m();
  in.log10_carrier = std::log10(radio.carrier_hz);
  in.link = link;
  in.inv = internal::Reciprocals(2 * g + 2);
  const std::vector<float> corner_quads = internal::CornerQuads(t);
  const std::vector<double> corner_patches = internal::CornerPatches(t);
  if (quads && wide) in.corner_quads = corner_quads.data();
  if (quads && !wide) in.corner_patches = corner_patches.data();
  std::vector<double> scratch(internal::kRowScratchArrays * internal::RowScratchSize(g)), gain(g);
  for (int i = 0; i < g; ++i) {
    if (wide) {
      internal::CoverageRowAvx512(in, i, scratch.data(), gain.data());
    } else {
      internal::CoverageRowAvx2(in, i, scratch.data(), gain.data());
    }
    for (int j = 0; j < g; ++j) {
      const Point3 rx{(j + 0.5) * t.cell_size_m(), (i + 0.5) * t.cell_size_m(), 1.5};
      const ChannelGain ref = ChannelGainDb(t, radio, uav, rx, link);
      ASSERT_NEAR(gain[j], ref.path_loss_db + ref.diffraction_db, 1e-9)
          << DiffractionName(method) << " cell " << i << "," << j << " uav (" << uav.x << ", "
          << uav.y << ")" << (wide ? " avx512" : " avx2");
    }
  }
}

TEST_F(SimdTest, CoverageRowsEqualTheScalarChannelGain) {
  for (int cells : {2, 3, 5, 16, 33}) {
    const Terrain t = Terrain::Synthetic(9000.0, cells, 11, 400.0, 0.3);
    const double s = t.size_m(), c = t.cell_size_m();
    const std::vector<Point3> uavs = {
        {0.37 * s, 0.61 * s, 80.0},  // inside
        {0.5 * c, 0.5 * c, 30.0},    // above a cell centre
        {0.0, 0.0, 120.0},           // corner: the border strip
        {s, 0.4 * s, 5.0},           // edge, low
    };
    for (const Point3& uav : uavs) {
      for (Diffraction m : {Diffraction::kNone, Diffraction::kSingle, Diffraction::kBullington}) {
        for (Link link : {Link::kUav, Link::kBs}) {
          ExpectRowsMatchChannelGain(t, m, uav, link, false);
          ExpectRowsMatchChannelGain(t, m, uav, link, false, true);
          if (internal::Avx512WalkAvailable()) {
            ExpectRowsMatchChannelGain(t, m, uav, link, true, false);
            ExpectRowsMatchChannelGain(t, m, uav, link, true, true);
          }
        }
      }
    }
  }
}

TEST_F(SimdTest, MapsWithAndWithoutSimdDifferByAtMostOneFloatStep) {
  const Terrain t = Terrain::Synthetic(28000.0, 48, 2, 300.0, 0.4);
  const double s = t.size_m();
  const std::vector<std::vector<Point3>> fleets = {
      {{0.3 * s, 0.7 * s, 120.0}},
      {{0.1 * s, 0.2 * s, 60.0}, {0.8 * s, 0.9 * s, 200.0}, {s, s, 10.0}},
  };
  for (Diffraction m : {Diffraction::kNone, Diffraction::kSingle, Diffraction::kBullington}) {
    RadioModel radio;
    radio.diffraction = m;
    for (const auto& fleet : fleets) {
      for (int threads : {1, 2}) {
        CoverageOptions options;
        options.num_threads = threads;
        SetSimdEnabled(false);
        EXPECT_STREQ(SimdKernel(), "scalar");
        const std::vector<float> ref = CoverageMap(t, radio, fleet, options);
        SetSimdEnabled(true);
        // Each vectorised kernel this CPU has: AVX-512 (if any), then AVX2.
        for (bool allow_avx512 : {true, false}) {
          internal::SetAvx512Allowed(allow_avx512);
          const std::string kernel = SimdKernel();
          EXPECT_NE(kernel, "scalar");
          if (allow_avx512 && kernel != "avx512") continue;  // the AVX2 pass covers it
          const std::vector<float> fast = CoverageMap(t, radio, fleet, options);
          ASSERT_EQ(ref.size(), fast.size());
          int differing = 0;
          for (std::size_t k = 0; k < ref.size(); ++k) {
            const float step = std::nextafter(std::fabs(ref[k]), INFINITY) - std::fabs(ref[k]);
            ASSERT_LE(std::fabs(ref[k] - fast[k]), step)
                << DiffractionName(m) << " cell " << k << " " << kernel;
            differing += ref[k] != fast[k];
          }
          // Rounding to float hides the last-place differences of log10.
          EXPECT_LT(differing, static_cast<int>(ref.size()) / 50) << DiffractionName(m);
        }
        internal::SetAvx512Allowed(avx512_);
      }
    }
  }
}

}  // namespace
}  // namespace uavrelay
