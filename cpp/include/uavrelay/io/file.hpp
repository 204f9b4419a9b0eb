// Whole-file reads and atomic writes (a temporary file in the same
// directory, then a rename), with uavrelay::Error naming the path.
#pragma once

#include <string>

namespace uavrelay {

// The bytes of the file at `path`.
std::string ReadFileBytes(const std::string& path);

// Writes `bytes` to `path` through `path`.tmp and a rename, so that a reader
// sees the old file or the new one, never a part.
void WriteFileAtomically(const std::string& path, const std::string& bytes);

}  // namespace uavrelay
