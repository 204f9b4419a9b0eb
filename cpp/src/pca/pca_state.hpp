// Internal: the binary layout of a fitted IncrementalPCA (io/byte_stream.hpp),
// shared by IncrementalPCA::Save/Load and MapCompressor::Save/Load.
#pragma once

#include "uavrelay/io/byte_stream.hpp"
#include "uavrelay/pca/pca.hpp"

namespace uavrelay {

class PcaStateIo {
 public:
  static void Write(const IncrementalPCA& pca, ByteWriter& out);
  static IncrementalPCA Read(ByteReader& in);
};

}  // namespace uavrelay
