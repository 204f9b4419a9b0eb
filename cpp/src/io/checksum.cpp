#include "uavrelay/io/checksum.hpp"

#include <cstring>

namespace uavrelay {

std::uint64_t Fnv1a(const char* data, std::size_t n) {
  std::uint64_t h = 1469598103934665603ULL;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 1099511628211ULL;
  }
  return h;
}

std::string WithChecksum(std::string body) {
  const std::uint64_t h = Fnv1a(body.data(), body.size());
  char buf[sizeof(h)];
  std::memcpy(buf, &h, sizeof(h));  // x86-64 and arm64 are little-endian
  body.append(buf, sizeof(h));
  return body;
}

}  // namespace uavrelay
