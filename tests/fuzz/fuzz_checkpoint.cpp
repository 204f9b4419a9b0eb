// libFuzzer harness: the training checkpoint container, ReadCheckpointBytes
// (uavrelay/rl/checkpoint.hpp). Input: the file without its checksum, which
// the harness appends (fuzz_common.hpp). Documented failure: uavrelay::Error.
// A checkpoint that reads must write back to the same bytes.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuzz_common.hpp"
#include "uavrelay/error.hpp"
#include "uavrelay/rl/checkpoint.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes = uavrelay::fuzz::WithChecksum(data, size);
  uavrelay::rl::Checkpoint c;
  try {
    c = uavrelay::rl::ReadCheckpointBytes(bytes, "fuzz.bin");
  } catch (const uavrelay::Error&) {
    return 0;
  }
  if (uavrelay::rl::WriteCheckpointBytes(c) != bytes) {
    std::fprintf(stderr, "checkpoint: read then write changed the bytes\n");
    std::abort();
  }
  return 0;
}
