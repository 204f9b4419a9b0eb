// Eqs. 3-4 (path_loss.hpp).
#include "uavrelay/radio/path_loss.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace uavrelay {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kC = 299792458.0;

TEST(PathLossTest, BsLinkIsFreeSpace) {
  for (double d : {1.0, 10.0, 250.0, 1.0e4, 3.0e4}) {
    for (double f : {9.0e8, 2.0e9, 3.5e9}) {
      const double fspl = 20.0 * std::log10(4.0 * kPi * d * f / kC);
      // 147.55 is the rounded constant of eq. 3, so agree to ~0.01 dB.
      EXPECT_NEAR(PathLossDb(d, f, Link::kBs), -fspl, 0.01) << d << " " << f;
    }
  }
}

TEST(PathLossTest, UavLinkAsPrinted) {
  const double d = 1234.0, f = 2.0e9;
  EXPECT_DOUBLE_EQ(PathLossDb(d, f, Link::kUav),
                   -(21.3 * std::log10(d) + 21.3 * std::log10(f) - 157.2));
  EXPECT_NEAR(PathLossDb(d, f, Link::kUav), 1.065 * PathLossDb(d, f, Link::kBs), 0.2);
}

TEST(PathLossTest, IsAGainThatFallsWithDistance) {
  EXPECT_LT(PathLossDb(100.0, 2e9, Link::kUav), 0.0);
  EXPECT_LT(PathLossDb(200.0, 2e9, Link::kUav), PathLossDb(100.0, 2e9, Link::kUav));
  EXPECT_NEAR(PathLossDb(200.0, 2e9, Link::kBs) - PathLossDb(100.0, 2e9, Link::kBs),
              -20.0 * std::log10(2.0), 1e-9);
}

TEST(PathLossTest, RejectsBadArguments) {
  EXPECT_THROW(PathLossDb(0.0, 2e9, Link::kUav), std::invalid_argument);
  EXPECT_THROW(PathLossDb(-1.0, 2e9, Link::kUav), std::invalid_argument);
  EXPECT_THROW(PathLossDb(10.0, 0.0, Link::kUav), std::invalid_argument);
  EXPECT_THROW(PathLossDb(std::numeric_limits<double>::quiet_NaN(), 2e9, Link::kBs),
               std::invalid_argument);
  try {
    PathLossDb(10.0, -5.0, Link::kBs);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("carrier_hz"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("-5"), std::string::npos);
  }
}

TEST(PathLossTest, ParsesLinkNames) {
  EXPECT_EQ(ParseLink("uav"), Link::kUav);
  EXPECT_EQ(ParseLink("bs"), Link::kBs);
  EXPECT_THROW(ParseLink("sat"), std::invalid_argument);
}

}  // namespace
}  // namespace uavrelay
