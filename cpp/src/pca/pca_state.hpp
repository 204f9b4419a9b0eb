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

 private:
  // Read's steps, in the file's order: the sizes (checked against each
  // other and the bytes left), the arrays they size, then the values
  // (finite, and within float32 for the transform copies it sets).
  static void ReadSizes(ByteReader& in, IncrementalPCA* p);
  static void ReadArrays(ByteReader& in, IncrementalPCA* p);
  static void CheckValues(ByteReader& in, IncrementalPCA* p);
};

}  // namespace uavrelay
