// Error types of uavrelay.
//
// Conventions (docs/usage.md): bad arguments raise
// std::invalid_argument (Python ValueError), indices out of range raise
// std::out_of_range (IndexError), and I/O or data faults raise
// uavrelay::Error (Python uavrelay.Error). Every message names the argument
// or file and the offending value.
#pragma once

#include <stdexcept>
#include <string>

namespace uavrelay {

// I/O and data faults: unreadable or malformed files, rasters without a CRS,
// windows without valid data.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// A model used before it was fitted (transform before any fit). Python:
// uavrelay.NotFittedError, a ValueError, like scikit-learn's.
class NotFittedError : public std::logic_error {
 public:
  explicit NotFittedError(const std::string& message) : std::logic_error(message) {}
};

// Formats a double the way messages quote values ("nan", "inf", "12.5").
std::string FormatValue(double value);

// Throws std::invalid_argument("<name>: must be finite, got <value>") unless
// value is finite.
void RequireFinite(const std::string& name, double value);

// Throws std::invalid_argument("<name>: must be > 0, got <value>") unless
// value is finite and strictly positive.
void RequirePositive(const std::string& name, double value);

}  // namespace uavrelay
