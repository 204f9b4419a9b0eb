// Non-finite coordinates and bad options of the coverage and channel
// functions raise std::invalid_argument naming the argument.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "bad_input.hpp"
#include "test_messages.hpp"
#include "uavrelay/coverage/coverage.hpp"
#include "uavrelay/error.hpp"
#include "uavrelay/radio/radio.hpp"
#include "uavrelay/terrain/terrain.hpp"

namespace uavrelay {
namespace {

using test::Contains;
using test::kInf;
using test::kNaN;
using test::MessageOf;

TEST(CoverageBadInputTest, NonFiniteAndOutsideCoordinates) {
  const Terrain terrain = Terrain::Synthetic(4000.0, 16, 1);
  const RadioModel radio;
  const std::vector<Point3> bad = {{kNaN, 100, 50},  {kInf, 100, 50},  {100, -kInf, 50},
                                   {100, 100, kNaN}, {100, 100, kInf}, {1e30, 100, 50},
                                   {100, 100, -5}};
  for (const Point3& p : bad) {
    SCOPED_TRACE(FormatValue(p.x) + "," + FormatValue(p.y) + "," + FormatValue(p.z));
    EXPECT_FALSE(
        MessageOf<std::invalid_argument>([&] { CoverageMap(terrain, radio, {p}); }).empty());
    EXPECT_FALSE(MessageOf<std::invalid_argument>([&] {
                   CoverageMap(terrain, radio, {{1000, 1000, 50}, p});
                 }).empty());
    EXPECT_FALSE(MessageOf<std::invalid_argument>([&] {
                   ChannelGainDb(terrain, radio, p, {2000, 2000, 1.5}, Link::kUav);
                 }).empty());
    EXPECT_FALSE(MessageOf<std::invalid_argument>([&] {
                   ChannelGainDb(terrain, radio, {2000, 2000, 50}, p, Link::kUav);
                 }).empty());
  }
  EXPECT_THROW(CoverageMap(terrain, radio, {}), std::invalid_argument);
  CoverageOptions o;
  o.tx_power_dbm = kNaN;
  EXPECT_TRUE(Contains(MessageOf<std::invalid_argument>([&] {
                         CoverageMap(terrain, radio, {{1000, 1000, 50}}, o);
                       }),
                       "tx_power_dbm"));
  o = CoverageOptions();
  o.rx_height_m = -kInf;
  EXPECT_TRUE(Contains(MessageOf<std::invalid_argument>([&] {
                         CoverageMap(terrain, radio, {{1000, 1000, 50}}, o);
                       }),
                       "rx_height_m"));
  // OpenMP aborted the process (out of memory) for 2^31 - 1 threads.
  o = CoverageOptions();
  o.num_threads = std::numeric_limits<int>::max();
  EXPECT_TRUE(Contains(MessageOf<std::invalid_argument>([&] {
                         CoverageMap(terrain, radio, {{1000, 1000, 50}}, o);
                       }),
                       "num_threads"));
  const std::vector<float> map = CoverageMap(terrain, radio, {{1000, 1000, 50}});
  EXPECT_EQ(map.size(), 16u * 16u);
  for (float v : map) EXPECT_TRUE(std::isfinite(v));
}

}  // namespace
}  // namespace uavrelay
