#include "uavrelay/error.hpp"

#include <cmath>
#include <sstream>

namespace uavrelay {

std::string FormatValue(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

void RequireFinite(const std::string& name, double value) {
  if (!std::isfinite(value)) {
    throw std::invalid_argument(name + ": must be finite, got " + FormatValue(value));
  }
}

void RequirePositive(const std::string& name, double value) {
  if (!std::isfinite(value) || !(value > 0.0)) {
    throw std::invalid_argument(name + ": must be a finite number > 0, got " + FormatValue(value));
  }
}

}  // namespace uavrelay
