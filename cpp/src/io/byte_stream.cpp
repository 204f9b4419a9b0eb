#include "uavrelay/io/byte_stream.hpp"

#include <cstring>
#include <utility>

#include "uavrelay/error.hpp"
#include "uavrelay/io/checksum.hpp"

namespace uavrelay {
namespace {

constexpr std::size_t kHeader = 12;  // magic + version

template <typename T>
void AppendLe(std::string* out, T v) {
  char buf[sizeof(T)];
  std::memcpy(buf, &v, sizeof(T));  // x86-64 and arm64 are little-endian
  out->append(buf, sizeof(T));
}

}  // namespace

ByteWriter::ByteWriter(const char magic[8], std::uint32_t version) {
  bytes_.append(magic, 8);
  U32(version);
}
void ByteWriter::U32(std::uint32_t v) { AppendLe(&bytes_, v); }
void ByteWriter::I64(std::int64_t v) { AppendLe(&bytes_, v); }
void ByteWriter::F64(double v) { AppendLe(&bytes_, v); }
void ByteWriter::Str(const std::string& s) {
  U32(static_cast<std::uint32_t>(s.size()));
  bytes_.append(s);
}
void ByteWriter::F64Array(const double* data, std::size_t n) {
  I64(static_cast<std::int64_t>(n));
  bytes_.append(reinterpret_cast<const char*>(data), n * sizeof(double));
}
void ByteWriter::F32Array(const float* data, std::size_t n) {
  I64(static_cast<std::int64_t>(n));
  bytes_.append(reinterpret_cast<const char*>(data), n * sizeof(float));
}
void ByteWriter::U8Array(const std::uint8_t* data, std::size_t n) {
  I64(static_cast<std::int64_t>(n));
  bytes_.append(reinterpret_cast<const char*>(data), n);
}
std::string ByteWriter::Finish() const {
  std::string out = bytes_;
  AppendLe(&out, Fnv1a(bytes_.data(), bytes_.size()));
  return out;
}

ByteReader::ByteReader(std::string bytes, const char magic[8], std::uint32_t expected_version,
                       std::string path)
    : bytes_(std::move(bytes)), path_(std::move(path)) {
  if (bytes_.size() < kHeader + sizeof(std::uint64_t)) {
    Fail("truncated file (" + std::to_string(bytes_.size()) + " bytes)");
  }
  if (std::memcmp(bytes_.data(), magic, 8) != 0) {
    Fail("not a " + std::string(magic, 7) + " file (wrong magic bytes)");
  }
  std::uint32_t version;
  std::memcpy(&version, bytes_.data() + 8, 4);
  if (version != expected_version) {
    Fail("format version " + std::to_string(version) + ", this library reads " +
         std::to_string(expected_version));
  }
  end_ = bytes_.size() - sizeof(std::uint64_t);
  std::uint64_t stored;
  std::memcpy(&stored, bytes_.data() + end_, sizeof(stored));
  if (stored != Fnv1a(bytes_.data(), end_)) {
    Fail("checksum mismatch (corrupt or truncated file)");
  }
  pos_ = kHeader;
}

void ByteReader::Fail(const std::string& problem) const { throw Error(path_ + ": " + problem); }

void ByteReader::Need(std::size_t n, const char* field) {
  if (n > end_ - pos_) Fail(std::string("truncated at field ") + field);
}

std::uint32_t ByteReader::U32(const char* field) {
  Need(4, field);
  std::uint32_t v;
  std::memcpy(&v, bytes_.data() + pos_, 4);
  pos_ += 4;
  return v;
}
std::int64_t ByteReader::I64(const char* field) {
  Need(8, field);
  std::int64_t v;
  std::memcpy(&v, bytes_.data() + pos_, 8);
  pos_ += 8;
  return v;
}
double ByteReader::F64(const char* field) {
  Need(8, field);
  double v;
  std::memcpy(&v, bytes_.data() + pos_, 8);
  pos_ += 8;
  return v;
}
std::string ByteReader::Str(const char* field) {
  const std::uint32_t n = U32(field);
  Need(n, field);
  std::string s = bytes_.substr(pos_, n);
  pos_ += n;
  return s;
}
void ByteReader::F64Array(double* data, std::size_t n, const char* field) {
  const std::int64_t stored = I64(field);
  if (stored != static_cast<std::int64_t>(n)) {
    Fail(std::string("field ") + field + " holds " + std::to_string(stored) + " values, expected " +
         std::to_string(n));
  }
  Need(n * sizeof(double), field);
  if (n > 0) std::memcpy(data, bytes_.data() + pos_, n * sizeof(double));
  pos_ += n * sizeof(double);
}
void ByteReader::F32Array(float* data, std::size_t n, const char* field) {
  const std::int64_t stored = I64(field);
  if (stored != static_cast<std::int64_t>(n)) {
    Fail(std::string("field ") + field + " holds " + std::to_string(stored) + " values, expected " +
         std::to_string(n));
  }
  Need(n * sizeof(float), field);
  if (n > 0) std::memcpy(data, bytes_.data() + pos_, n * sizeof(float));
  pos_ += n * sizeof(float);
}
void ByteReader::U8Array(std::uint8_t* data, std::size_t n, const char* field) {
  const std::int64_t stored = I64(field);
  if (stored != static_cast<std::int64_t>(n)) {
    Fail(std::string("field ") + field + " holds " + std::to_string(stored) + " values, expected " +
         std::to_string(n));
  }
  Need(n, field);
  if (n > 0) std::memcpy(data, bytes_.data() + pos_, n);
  pos_ += n;
}
void ByteReader::ExpectEnd() {
  if (pos_ != end_) {
    Fail(std::to_string(end_ - pos_) + " unexpected bytes after the state");
  }
}

}  // namespace uavrelay
