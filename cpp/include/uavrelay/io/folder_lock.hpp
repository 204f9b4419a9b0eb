// One writer per folder: an advisory, exclusive lock on FOLDER/.lock.
//
// A FolderLock opens (creating) FOLDER/.lock and takes flock(2)
// LOCK_EX | LOCK_NB on it, then writes who holds it, one "key: value" per
// line: host (gethostname), pid, started (UTC, ISO 8601) and command (the
// process's command line, /proc/self/cmdline, or the one given). It is
// held until Release() or destruction, which remove the file. The kernel
// frees a flock when the last descriptor of the open file goes, so a
// killed or crashed holder (SIGKILL, a Dask worker's death) leaves the
// file behind but not the lock: the next FolderLock takes it over and
// reports, through taken_over(), the holder the stale file named (a dead
// pid on this host, or a process on another host that no longer holds
// it). The descriptor is O_CLOEXEC: programs the holder executes do not
// inherit the lock (a fork without exec does, as for every flock).
//
// A second FolderLock on a held folder (another process, or another
// object in this one) throws FolderBusyError at once, naming the folder,
// the holder's host and pid, when it started and its command. Advisory:
// only writers that take the lock are kept out. On NFS Linux emulates
// flock with byte-range locks (untested here); a filesystem without locks
// gives uavrelay::Error naming the lock file and the cause.
#pragma once

#include <optional>
#include <string>

#include "uavrelay/error.hpp"

namespace uavrelay {

// The folder is held by another writer.
class FolderBusyError : public Error {
 public:
  using Error::Error;
};

// What a lock file says about its holder (fields empty / 0 when missing).
struct LockHolder {
  std::string host;
  long pid = 0;
  std::string started;  // UTC, ISO 8601
  std::string command;
};

// The name of the lock file in a locked folder.
inline constexpr const char* kLockFile = ".lock";

class FolderLock {
 public:
  // Takes the lock of `folder` (an existing directory). `command` is
  // recorded as the holder's command; "" records this process's command
  // line. FolderBusyError when another holds it; Error naming the lock
  // file and the strerror text when it cannot be created, locked or
  // written (a full disk included).
  explicit FolderLock(const std::string& folder, const std::string& command = "");
  ~FolderLock();
  FolderLock(FolderLock&& other) noexcept;
  FolderLock& operator=(FolderLock&& other) noexcept;
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

  // Removes the lock file and frees the lock; idempotent.
  void Release();
  bool held() const { return fd_ >= 0; }
  const std::string& folder() const { return folder_; }
  const std::string& path() const { return path_; }
  // The holder named by a lock file this lock took over (its process had
  // ended, or no longer held it); empty after an ordinary acquisition.
  const std::optional<LockHolder>& taken_over() const { return taken_over_; }
  // "<path>: took over the lock left by pid P on host H (started T,
  // command C), which is no longer running" (or "... which no longer held
  // it"), or "" when nothing was taken over.
  std::string TakenOverMessage() const;

 private:
  std::string folder_, path_;
  int fd_ = -1;
  std::optional<LockHolder> taken_over_;
  bool taken_over_dead_ = false;  // its pid was not running on this host
};

// The holder a lock file's text names (ParseLockHolder("host: a\npid: 3\n")).
LockHolder ParseLockHolder(const std::string& text);

}  // namespace uavrelay
