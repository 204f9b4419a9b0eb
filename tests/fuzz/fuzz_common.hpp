// Shared by the harnesses (tests/fuzz/) and the corpus writer.
//
// The binary formats (pca_state_io.hpp, checkpoint.hpp) end in an FNV-1a
// checksum of everything before it, which a fuzzer almost never gets right.
// So the binary harnesses take the file WITHOUT its last 8 bytes and append
// the correct checksum: the mutations reach the field parsers. (A wrong
// checksum is one comparison in the ByteReader constructor, which
// the unit tests cover.) The corpus files are stored in that form, too.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

namespace uavrelay::fuzz {

// The harness's own container for MapCompressor::WriteState (the library
// embeds that state in the environment's; any magic works for ByteReader).
inline constexpr char kCompressorStateMagic[8] = {'F', 'U', 'Z', 'Z', 'M', 'C', 'S', 'T'};

inline std::uint64_t Fnv1a(const char* data, std::size_t n) {
  std::uint64_t h = 1469598103934665603ULL;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 1099511628211ULL;
  }
  return h;
}

// body + its little-endian FNV-1a checksum: a file the readers accept up to
// the checksum check.
inline std::string WithChecksum(const std::uint8_t* data, std::size_t size) {
  std::string out(reinterpret_cast<const char*>(data), size);
  const std::uint64_t h = Fnv1a(out.data(), out.size());
  char buf[8];
  std::memcpy(buf, &h, 8);
  out.append(buf, 8);
  return out;
}

// The corpus form of a file written by the library: without its checksum.
inline std::string WithoutChecksum(const std::string& file) {
  return file.size() >= 8 ? file.substr(0, file.size() - 8) : file;
}

}  // namespace uavrelay::fuzz
