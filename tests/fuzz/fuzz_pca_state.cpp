// libFuzzer harness: the PCA state files (cpp/src/pca/pca_state.cpp) read by
// IncrementalPCA::Load and MapCompressor::Load, and the compressor state with
// its pending maps that environment checkpoints embed
// (MapCompressor::ReadState). Input: one selector byte (% 3 == 0:
// IncrementalPCA, 1: MapCompressor file, 2: MapCompressor state), then the
// bytes without their checksum, which the harness appends (fuzz_common.hpp). The loaded state is
// used once (a transform of zeros), so inconsistent sizes that the reader
// let through show up as memory errors. Documented failure: uavrelay::Error.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

#include "fuzz_common.hpp"
#include "uavrelay/error.hpp"
#include "uavrelay/io/byte_stream.hpp"
#include "uavrelay/io/checksum.hpp"
#include "uavrelay/io/file.hpp"
#include "uavrelay/pca/map_compressor.hpp"
#include "uavrelay/pca/pca.hpp"

namespace {

std::string TempPath() {
  static const std::string path = "/tmp/uavrelay_fuzz_pca_" + std::to_string(getpid()) + ".bin";
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const int selector = data[0] % 3;
  const std::string path = TempPath();
  const std::string bytes = uavrelay::fuzz::WithChecksum(data + 1, size - 1);
  if (selector != 0 && bytes.size() >= 24) {
    // A compressor costs stack_depth G x G float maps (its history) by
    // design: a valid 28-byte header may ask for 64 x 4096^2 floats (4 GB),
    // as the constructor would. Not a reader bug; skip those (> 64 MB).
    std::uint32_t grid, depth;
    std::memcpy(&grid, bytes.data() + 12, 4);
    std::memcpy(&depth, bytes.data() + 20, 4);
    if (std::uint64_t{grid} * grid * depth * 4 > (std::uint64_t{64} << 20)) return 0;
  }
  if (selector != 2) uavrelay::WriteFileAtomically(path, bytes);
  try {
    if (selector != 0) {
      uavrelay::MapCompressor c = selector == 1 ? uavrelay::MapCompressor::Load(path) : [&] {
        uavrelay::ByteReader in(bytes, uavrelay::fuzz::kCompressorStateMagic, 1, "state");
        return uavrelay::MapCompressor::ReadState(in);
      }();
      if (c.fitted() && c.grid() <= 128) {
        const uavrelay::RowMatrixXf map = uavrelay::RowMatrixXf::Zero(c.grid(), c.grid());
        const uavrelay::RowMatrixXf image = c.Compress(map);
        (void)c.Decompress(image);
      }
    } else {
      uavrelay::IncrementalPCA p = uavrelay::IncrementalPCA::Load(path);
      if (p.fitted() && p.n_features() > 0 && p.n_features() <= 4096) {
        uavrelay::RowMatrixXd x = uavrelay::RowMatrixXd::Zero(1, p.n_features());
        (void)p.Transform(x);
      }
    }
  } catch (const uavrelay::Error&) {
  }
  if (selector != 2) std::remove(path.c_str());
  return 0;
}
