#include "pca_state_io.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "uavrelay/error.hpp"

namespace uavrelay {
namespace {

constexpr char kPcaMagic[8] = {'U', 'A', 'V', 'R', 'P', 'C', 'A', '1'};
constexpr std::uint32_t kPcaVersion = 1;
constexpr std::size_t kHeader = 12;  // magic + version
// Sanity bounds that keep a corrupt file from asking for absurd memory.
constexpr std::int64_t kMaxFeatures = 1 << 24;
constexpr std::int64_t kMaxElements = std::int64_t{1} << 31;

template <typename T>
void AppendLe(std::string* out, T v) {
  char buf[sizeof(T)];
  std::memcpy(buf, &v, sizeof(T));  // x86-64 and arm64 are little-endian
  out->append(buf, sizeof(T));
}

}  // namespace

std::uint64_t Fnv1a(const char* data, std::size_t n) {
  std::uint64_t h = 1469598103934665603ULL;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 1099511628211ULL;
  }
  return h;
}

std::string WithChecksum(std::string body) {
  AppendLe(&body, Fnv1a(body.data(), body.size()));
  return body;
}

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

ByteReader::ByteReader(std::string bytes, const char magic[8],
                       std::uint32_t expected_version, std::string path)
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

void ByteReader::Fail(const std::string& problem) const {
  throw Error(path_ + ": " + problem);
}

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
    Fail(std::string("field ") + field + " holds " + std::to_string(stored) +
         " values, expected " + std::to_string(n));
  }
  Need(n * sizeof(double), field);
  if (n > 0) std::memcpy(data, bytes_.data() + pos_, n * sizeof(double));
  pos_ += n * sizeof(double);
}
void ByteReader::F32Array(float* data, std::size_t n, const char* field) {
  const std::int64_t stored = I64(field);
  if (stored != static_cast<std::int64_t>(n)) {
    Fail(std::string("field ") + field + " holds " + std::to_string(stored) +
         " values, expected " + std::to_string(n));
  }
  Need(n * sizeof(float), field);
  if (n > 0) std::memcpy(data, bytes_.data() + pos_, n * sizeof(float));
  pos_ += n * sizeof(float);
}
void ByteReader::U8Array(std::uint8_t* data, std::size_t n, const char* field) {
  const std::int64_t stored = I64(field);
  if (stored != static_cast<std::int64_t>(n)) {
    Fail(std::string("field ") + field + " holds " + std::to_string(stored) +
         " values, expected " + std::to_string(n));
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

std::string ReadFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open for reading");
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) throw Error(path + ": read error");
  return buf.str();
}

void WriteFileAtomically(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(path + ": cannot open for writing");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw Error(path + ": write failed");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw Error(path + ": cannot rename the temporary file into place");
  }
}

// ---- IncrementalPCA state ------------------------------------------------

void PcaStateIo::Write(const IncrementalPCA& p, ByteWriter& out) {
  const PcaOptions& o = p.options_;
  out.U32(o.n_components ? 1 : o.fraction ? 2 : o.variance ? 3 : 0);
  out.F64(o.n_components ? *o.n_components : o.fraction ? *o.fraction
                                                         : o.variance.value_or(0.0));
  out.U32(p.frozen_ ? 1 : 0);
  out.I64(p.n_features_);
  out.I64(p.n_internal_);
  out.I64(p.n_components_);
  out.I64(p.n_samples_seen_);
  out.F64(p.noise_variance_);
  out.F64Array(p.mean_.data(), p.mean_.size());
  out.F64Array(p.var_.data(), p.var_.size());
  out.F64Array(p.basis_.data(), p.basis_.size());
  out.F64Array(p.singular_.data(), p.singular_.size());
  out.I64(p.all_variance_.size());
  out.F64Array(p.all_variance_.data(), p.all_variance_.size());
  out.F64Array(p.all_ratio_.data(), p.all_ratio_.size());
}

IncrementalPCA PcaStateIo::Read(ByteReader& in) {
  PcaOptions o;
  const std::uint32_t kind = in.U32("selection");
  const double value = in.F64("selection value");
  try {
    switch (kind) {
      case 0: break;
      case 1:
        if (!(value >= 1 && value <= kMaxFeatures)) in.Fail("bad n_components");
        o.n_components = static_cast<int>(value);
        break;
      case 2: o.fraction = value; break;
      case 3: o.variance = value; break;
      default: in.Fail("unknown selection kind " + std::to_string(kind));
    }
    o.Validate();
  } catch (const std::invalid_argument& e) {
    in.Fail(std::string("bad options: ") + e.what());
  }
  IncrementalPCA p(o);
  p.frozen_ = in.U32("frozen") != 0;
  const std::int64_t f = in.I64("n_features");
  const std::int64_t internal = in.I64("n_internal");
  const std::int64_t k = in.I64("n_components");
  const std::int64_t seen = in.I64("n_samples_seen");
  if (f < 0 || f > kMaxFeatures || internal < 0 || internal > f || k < 0 ||
      k > internal || seen < 0 || internal * f > kMaxElements ||
      (seen > 0) != (f > 0 && internal > 0 && k > 0)) {
    in.Fail("inconsistent sizes (features " + std::to_string(f) +
            ", basis " + std::to_string(internal) + ", components " +
            std::to_string(k) + ", samples " + std::to_string(seen) + ")");
  }
  // The arrays must be in the file before anything is allocated for them
  // (mean, var, basis, singular values; 8-byte count + values each).
  const std::int64_t array_bytes = (2 * f + internal * f + internal) * 8 + 4 * 8;
  if (static_cast<std::uint64_t>(array_bytes) > in.remaining()) {
    in.Fail("truncated: sizes (features " + std::to_string(f) + ", basis " +
            std::to_string(internal) + ") need " + std::to_string(array_bytes) +
            " bytes, " + std::to_string(in.remaining()) + " left");
  }
  p.n_features_ = static_cast<int>(f);
  p.n_internal_ = static_cast<int>(internal);
  p.n_components_ = static_cast<int>(k);
  p.n_samples_seen_ = seen;
  p.noise_variance_ = in.F64("noise_variance");
  p.mean_.resize(f);
  in.F64Array(p.mean_.data(), f, "mean");
  p.var_.resize(f);
  in.F64Array(p.var_.data(), f, "var");
  p.basis_.resize(internal, f);
  in.F64Array(p.basis_.data(), internal * f, "components");
  p.singular_.resize(internal);
  in.F64Array(p.singular_.data(), internal, "singular_values");
  const std::int64_t all_n = in.I64("spectrum length");
  if (all_n < internal || all_n > kMaxFeatures ||
      static_cast<std::uint64_t>(all_n) * 16 > in.remaining()) {
    in.Fail("bad spectrum length " + std::to_string(all_n));
  }
  p.all_variance_.resize(all_n);
  in.F64Array(p.all_variance_.data(), all_n, "explained_variance");
  p.all_ratio_.resize(all_n);
  in.F64Array(p.all_ratio_.data(), all_n, "explained_variance_ratio");
  in.ExpectEnd();
  const bool finite = p.mean_.allFinite() && p.var_.allFinite() &&
                      p.basis_.allFinite() && p.singular_.allFinite() &&
                      p.all_variance_.allFinite() && p.all_ratio_.allFinite() &&
                      std::isfinite(p.noise_variance_);
  if (!finite) in.Fail("non-finite values in the state");
  if (seen > 0) {
    p.components_f_ = p.basis_.topRows(k).cast<float>();
    p.mean_f_ = p.mean_.cast<float>();
    // Transforms use these float32 copies: a finite double beyond the float
    // range would make every compressed image non-finite.
    if (!p.components_f_.allFinite() || !p.mean_f_.allFinite()) {
      in.Fail("components or mean beyond the float32 range");
    }
  }
  return p;
}

void IncrementalPCA::Save(const std::string& path) const {
  ByteWriter out(kPcaMagic, kPcaVersion);
  PcaStateIo::Write(*this, out);
  WriteFileAtomically(path, out.Finish());
}

IncrementalPCA IncrementalPCA::Load(const std::string& path) {
  ByteReader in(ReadFileBytes(path), kPcaMagic, kPcaVersion, path);
  return PcaStateIo::Read(in);
}

}  // namespace uavrelay
