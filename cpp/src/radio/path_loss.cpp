#include "uavrelay/radio/path_loss.hpp"

#include <cmath>
#include <stdexcept>

#include "uavrelay/error.hpp"

namespace uavrelay {

Link ParseLink(const std::string& name) {
  if (name == "uav") return Link::kUav;
  if (name == "bs") return Link::kBs;
  throw std::invalid_argument("link: must be \"uav\" or \"bs\", got \"" + name + "\"");
}

const char* LinkName(Link link) { return link == Link::kBs ? "bs" : "uav"; }

double PathLossDb(double distance_m, double carrier_hz, Link link) {
  RequirePositive("distance_m", distance_m);
  RequirePositive("carrier_hz", carrier_hz);
  return PathLossDbUnchecked(std::log10(distance_m), std::log10(carrier_hz), link);
}

}  // namespace uavrelay
