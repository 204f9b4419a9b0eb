// The FNV-1a 64-bit checksum that ends every binary file of the library
// (PCA and compressor states, replay buffers, checkpoints, agent states).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace uavrelay {

// FNV-1a 64-bit hash of `n` bytes.
std::uint64_t Fnv1a(const char* data, std::size_t n);

// `body` with its checksum appended, little-endian (tests and fuzz harnesses
// that edit a file's fields).
std::string WithChecksum(std::string body);

}  // namespace uavrelay
