#include "pca/pca_state.hpp"

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "uavrelay/error.hpp"
#include "uavrelay/io/byte_stream.hpp"
#include "uavrelay/io/file.hpp"

namespace uavrelay {
namespace {

constexpr char kPcaMagic[8] = {'U', 'A', 'V', 'R', 'P', 'C', 'A', '1'};
constexpr std::uint32_t kPcaVersion = 1;
// Sanity bounds that keep a corrupt file from asking for absurd memory.
constexpr std::int64_t kMaxFeatures = 1 << 24;
constexpr std::int64_t kMaxElements = std::int64_t{1} << 31;

}  // namespace

void PcaStateIo::Write(const IncrementalPCA& p, ByteWriter& out) {
  const PcaOptions& o = p.options_;
  out.U32(o.n_components ? 1 : o.fraction ? 2 : o.variance ? 3 : 0);
  out.F64(o.n_components ? *o.n_components : o.fraction ? *o.fraction : o.variance.value_or(0.0));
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

namespace {

// The options: the component selection (kind and value).
PcaOptions ReadOptions(ByteReader& in) {
  PcaOptions o;
  const std::uint32_t kind = in.U32("selection");
  const double value = in.F64("selection value");
  try {
    switch (kind) {
      case 0:
        break;
      case 1:
        if (!(value >= 1 && value <= kMaxFeatures)) in.Fail("bad n_components");
        o.n_components = static_cast<int>(value);
        break;
      case 2:
        o.fraction = value;
        break;
      case 3:
        o.variance = value;
        break;
      default:
        in.Fail("unknown selection kind " + std::to_string(kind));
    }
    o.Validate();
  } catch (const std::invalid_argument& e) {
    in.Fail(std::string("bad options: ") + e.what());
  }
  return o;
}

}  // namespace

void PcaStateIo::ReadSizes(ByteReader& in, IncrementalPCA* p) {
  const std::int64_t f = in.I64("n_features");
  const std::int64_t internal = in.I64("n_internal");
  const std::int64_t k = in.I64("n_components");
  const std::int64_t seen = in.I64("n_samples_seen");
  if (f < 0 || f > kMaxFeatures || internal < 0 || internal > f || k < 0 || k > internal ||
      seen < 0 || internal * f > kMaxElements || (seen > 0) != (f > 0 && internal > 0 && k > 0)) {
    in.Fail("inconsistent sizes (features " + std::to_string(f) + ", basis " +
            std::to_string(internal) + ", components " + std::to_string(k) + ", samples " +
            std::to_string(seen) + ")");
  }
  // The arrays must be in the file before anything is allocated for them
  // (mean, var, basis, singular values; 8-byte count + values each).
  const std::int64_t array_bytes = (2 * f + internal * f + internal) * 8 + 4 * 8;
  if (static_cast<std::uint64_t>(array_bytes) > in.remaining()) {
    in.Fail("truncated: sizes (features " + std::to_string(f) + ", basis " +
            std::to_string(internal) + ") need " + std::to_string(array_bytes) + " bytes, " +
            std::to_string(in.remaining()) + " left");
  }
  p->n_features_ = static_cast<int>(f);
  p->n_internal_ = static_cast<int>(internal);
  p->n_components_ = static_cast<int>(k);
  p->n_samples_seen_ = seen;
}

void PcaStateIo::ReadArrays(ByteReader& in, IncrementalPCA* p) {
  const std::int64_t f = p->n_features_;
  const std::int64_t internal = p->n_internal_;
  p->noise_variance_ = in.F64("noise_variance");
  p->mean_.resize(f);
  in.F64Array(p->mean_.data(), f, "mean");
  p->var_.resize(f);
  in.F64Array(p->var_.data(), f, "var");
  p->basis_.resize(internal, f);
  in.F64Array(p->basis_.data(), internal * f, "components");
  p->singular_.resize(internal);
  in.F64Array(p->singular_.data(), internal, "singular_values");
  const std::int64_t all_n = in.I64("spectrum length");
  if (all_n < internal || all_n > kMaxFeatures ||
      static_cast<std::uint64_t>(all_n) * 16 > in.remaining()) {
    in.Fail("bad spectrum length " + std::to_string(all_n));
  }
  p->all_variance_.resize(all_n);
  in.F64Array(p->all_variance_.data(), all_n, "explained_variance");
  p->all_ratio_.resize(all_n);
  in.F64Array(p->all_ratio_.data(), all_n, "explained_variance_ratio");
}

void PcaStateIo::CheckValues(ByteReader& in, IncrementalPCA* p) {
  const bool finite = p->mean_.allFinite() && p->var_.allFinite() && p->basis_.allFinite() &&
                      p->singular_.allFinite() && p->all_variance_.allFinite() &&
                      p->all_ratio_.allFinite() && std::isfinite(p->noise_variance_);
  if (!finite) in.Fail("non-finite values in the state");
  if (p->n_samples_seen_ > 0) {
    p->components_f_ = p->basis_.topRows(p->n_components_).cast<float>();
    p->mean_f_ = p->mean_.cast<float>();
    // Transforms use these float32 copies: a finite double beyond the float
    // range would make every compressed image non-finite.
    if (!p->components_f_.allFinite() || !p->mean_f_.allFinite()) {
      in.Fail("components or mean beyond the float32 range");
    }
  }
}

IncrementalPCA PcaStateIo::Read(ByteReader& in) {
  IncrementalPCA p(ReadOptions(in));
  p.frozen_ = in.U32("frozen") != 0;
  ReadSizes(in, &p);
  ReadArrays(in, &p);
  in.ExpectEnd();
  CheckValues(in, &p);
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
