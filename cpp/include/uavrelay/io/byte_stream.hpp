// The binary layout of every file of the library: little-endian fields after
// an 8-byte magic and a u32 format version, and an FNV-1a 64-bit checksum of
// everything before it (io/checksum.hpp). Readers check magic, version,
// every size against the bytes left, and the checksum, and throw
// uavrelay::Error "<path>: <problem>".
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace uavrelay {

// Appends little-endian fields to a byte string; Finish() appends the
// checksum.
class ByteWriter {
 public:
  explicit ByteWriter(const char magic[8], std::uint32_t version);
  void U32(std::uint32_t v);
  void I64(std::int64_t v);
  void F64(double v);
  void Str(const std::string& s);
  void F64Array(const double* data, std::size_t n);
  void F32Array(const float* data, std::size_t n);
  void U8Array(const std::uint8_t* data, std::size_t n);
  // Returns the bytes with the checksum appended.
  std::string Finish() const;

 private:
  std::string bytes_;
};

// Reads what ByteWriter wrote, checking bounds; errors name `path`.
class ByteReader {
 public:
  // Checks length, magic, version (== expected) and checksum first.
  ByteReader(std::string bytes, const char magic[8], std::uint32_t expected_version,
             std::string path);
  std::uint32_t U32(const char* field);
  std::int64_t I64(const char* field);
  double F64(const char* field);
  std::string Str(const char* field);
  // n doubles; throws when fewer bytes remain.
  void F64Array(double* data, std::size_t n, const char* field);
  void F32Array(float* data, std::size_t n, const char* field);
  void U8Array(std::uint8_t* data, std::size_t n, const char* field);
  // Throws unless every byte before the checksum was read.
  void ExpectEnd();
  // Bytes left before the checksum (to check a length before allocating).
  std::size_t remaining() const { return end_ - pos_; }
  [[noreturn]] void Fail(const std::string& problem) const;
  const std::string& path() const { return path_; }

 private:
  void Need(std::size_t n, const char* field);
  std::string bytes_;
  std::size_t pos_ = 0;
  std::size_t end_ = 0;  // checksum offset
  std::string path_;
};

}  // namespace uavrelay
