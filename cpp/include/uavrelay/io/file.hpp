// Whole-file reads and atomic writes, with uavrelay::Error naming the path
// and the cause (the strerror text of errno).
//
// WriteFileAtomically writes a temporary file in the destination's own
// folder (".<name>.<pid>.<n>.tmp", created with O_EXCL, so concurrent
// writers never share one), in a loop of write(2) calls, then fsync(2),
// close(2) and rename(2) over the destination, and last an fsync of the
// folder. errno is checked at every step: a full disk (ENOSPC), an I/O
// error (EIO) or a file-size limit (EFBIG, RLIMIT_FSIZE) can surface at
// write, at fsync or at close. On any failure the temporary file is
// removed, the destination keeps its previous content (or stays absent),
// and the message reads "<path>: cannot write: No space left on device"
// (or "cannot create a temporary file in <folder>", "cannot flush to disk
// (fsync)", "cannot close", "cannot rename <tmp> into place"). A failed
// fsync of the folder after the rename is not an error: the new file is
// in place, only its survival of a power cut is not guaranteed.
#pragma once

#include <string>

namespace uavrelay {

// The bytes of the file at `path`; Error "<path>: cannot open for reading:
// <strerror>" or "<path>: cannot read: <strerror>".
std::string ReadFileBytes(const std::string& path);

// Writes `bytes` to `path` so that a reader sees the old file or the new
// one, never a part, and a failed write leaves the old one intact. The new
// file's mode is 0666 minus the umask, as for an ordinary create.
void WriteFileAtomically(const std::string& path, const std::string& bytes);

}  // namespace uavrelay
