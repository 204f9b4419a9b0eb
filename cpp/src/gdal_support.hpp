// Internal GDAL helpers shared by terrain_file.cpp and raster_writer.cpp
// (not installed): one-time driver registration, a scope that keeps GDAL's
// error chatter off stderr, and the last GDAL error message for exception
// texts.
#pragma once

#include <cpl_error.h>
#include <gdal.h>

#include <mutex>
#include <string>

namespace uavrelay {
namespace gdal_support {

// Registers every GDAL driver, once per process.
inline void EnsureRegistered() {
  static std::once_flag once;
  std::call_once(once, [] { GDALAllRegister(); });
}

// While alive, GDAL errors on this thread are recorded (CPLGetLastErrorMsg)
// instead of printed. Resets the last error on entry.
class QuietErrors {
 public:
  QuietErrors() {
    CPLPushErrorHandler(CPLQuietErrorHandler);
    CPLErrorReset();
  }
  ~QuietErrors() { CPLPopErrorHandler(); }
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;
};

// The last GDAL error message, or a placeholder when GDAL gave none.
inline std::string LastMessage() {
  const char* message = CPLGetLastErrorMsg();
  if (message == nullptr || message[0] == '\0') return "(no GDAL message)";
  return message;
}

}  // namespace gdal_support
}  // namespace uavrelay
