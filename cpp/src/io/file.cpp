#include "uavrelay/io/file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <string>
#include <utility>

#include "uavrelay/error.hpp"

namespace uavrelay {

namespace {

std::string Cause(int error) { return std::strerror(error); }

// The folder part of `path` ("." for a bare name) and the name part.
std::pair<std::string, std::string> SplitPath(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return {".", path};
  if (slash == 0) return {"/", path.substr(1)};
  return {path.substr(0, slash), path.substr(slash + 1)};
}

// close(2), retried never (POSIX leaves the descriptor state unspecified
// after EINTR; on Linux it is closed); returns 0 or the errno.
int CloseFd(int fd) { return ::close(fd) == 0 ? 0 : errno; }

// Creates a new temporary file next to `name` in `folder` (O_EXCL: never
// one another writer made); returns the descriptor and sets *tmp.
int CreateTemporary(const std::string& path, const std::string& folder, const std::string& name,
                    std::string* tmp) {
  static std::atomic<unsigned> counter{0};
  for (int attempt = 0; attempt < 100; ++attempt) {
    *tmp = folder + "/." + name + "." + std::to_string(::getpid()) + "." +
           std::to_string(counter.fetch_add(1)) + ".tmp";
    const int fd = ::open(tmp->c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) return fd;
    if (errno == EEXIST || errno == EINTR) continue;
    throw Error(path + ": cannot create a temporary file in " + folder + ": " + Cause(errno));
  }
  throw Error(path + ": cannot create a temporary file in " + folder +
              ": 100 names were taken (stale temporary files?)");
}

}  // namespace

std::string ReadFileBytes(const std::string& path) {
  int fd;
  do {
    fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  } while (fd < 0 && errno == EINTR);
  if (fd < 0) throw Error(path + ": cannot open for reading: " + Cause(errno));
  std::string bytes;
  char buf[1 << 16];
  while (true) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      const int error = errno;
      CloseFd(fd);
      throw Error(path + ": cannot read: " + Cause(error));
    }
    bytes.append(buf, static_cast<std::size_t>(n));
  }
  CloseFd(fd);  // a read-only descriptor: nothing to lose
  return bytes;
}

void WriteFileAtomically(const std::string& path, const std::string& bytes) {
  const auto [folder, name] = SplitPath(path);
  std::string tmp;
  int fd = CreateTemporary(path, folder, name, &tmp);
  const auto fail = [&](const std::string& what, int error) {
    if (fd >= 0) CloseFd(fd);
    ::unlink(tmp.c_str());
    throw Error(path + ": " + what + ": " + Cause(error));
  };
  const char* p = bytes.data();
  std::size_t left = bytes.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("cannot write", errno);
    }
    if (n == 0) fail("cannot write", ENOSPC);  // no progress: the device is full
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  while (::fsync(fd) != 0) {
    if (errno != EINTR) fail("cannot flush to disk (fsync)", errno);
  }
  const int closed = CloseFd(fd);
  fd = -1;
  if (closed != 0) fail("cannot close", closed);
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail("cannot rename " + tmp + " into place", errno);
  // Make the rename itself durable; best effort (some filesystems refuse a
  // directory fsync, and the new file is in place either way).
  const int dir = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    CloseFd(dir);
  }
}

}  // namespace uavrelay
