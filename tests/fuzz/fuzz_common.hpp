// Shared by the harnesses (tests/fuzz/) and the corpus writer.
//
// The binary formats (io/byte_stream.hpp, rl/checkpoint.hpp) end in an FNV-1a
// checksum of everything before it, which a fuzzer almost never gets right.
// So the binary harnesses take the file WITHOUT its last 8 bytes and append
// the correct checksum: the mutations reach the field parsers. (A wrong
// checksum is one comparison in the ByteReader constructor, which
// the unit tests cover.) The corpus files are stored in that form, too.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "uavrelay/io/byte_stream.hpp"
#include "uavrelay/io/checksum.hpp"

namespace uavrelay::fuzz {

// The harness's own container for MapCompressor::WriteState (the library
// embeds that state in the environment's; any magic works for ByteReader).
inline constexpr char kCompressorStateMagic[8] = {'F', 'U', 'Z', 'Z', 'M', 'C', 'S', 'T'};

// body + its little-endian FNV-1a checksum: a file the readers accept up to
// the checksum check.
inline std::string WithChecksum(const std::uint8_t* data, std::size_t size) {
  return uavrelay::WithChecksum(std::string(reinterpret_cast<const char*>(data), size));
}

// The corpus form of a file written by the library: without its checksum.
inline std::string WithoutChecksum(const std::string& file) {
  return file.size() >= 8 ? file.substr(0, file.size() - 8) : file;
}

}  // namespace uavrelay::fuzz
