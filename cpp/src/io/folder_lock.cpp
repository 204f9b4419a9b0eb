#include "uavrelay/io/folder_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <ctime>
#include <sstream>
#include <string>
#include <thread>
#include <utility>

namespace uavrelay {

namespace {

std::string Cause(int error) { return std::strerror(error); }

std::string HostName() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

std::string NowUtc() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  ::gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// One line: control characters (the NULs between arguments, newlines)
// become spaces; at most 1000 characters.
std::string OneLine(std::string s) {
  for (char& c : s) {
    if (static_cast<unsigned char>(c) < 0x20) c = ' ';
  }
  while (!s.empty() && s.back() == ' ') s.pop_back();
  if (s.size() > 1000) s = s.substr(0, 1000) + "...";
  return s;
}

std::string OwnCommandLine() {
  const int fd = ::open("/proc/self/cmdline", O_RDONLY | O_CLOEXEC);
  if (fd < 0) return "";
  std::string s;
  char buf[4096];
  ssize_t n;
  while ((n = ::read(fd, buf, sizeof buf)) > 0 && s.size() < 4096) s.append(buf, n);
  ::close(fd);
  return s;
}

std::string ReadAll(int fd) {
  std::string s;
  char buf[4096];
  off_t at = 0;
  while (true) {
    const ssize_t n = ::pread(fd, buf, sizeof buf, at);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    s.append(buf, static_cast<std::size_t>(n));
    at += n;
  }
  return s;
}

// Whether `pid` names no running process on this machine.
bool IsDead(long pid) {
  return pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

std::string Describe(const LockHolder& h) {
  std::string s = "pid " + std::to_string(h.pid) + " on host " + (h.host.empty() ? "?" : h.host);
  if (!h.started.empty() || !h.command.empty()) {
    s += " (";
    if (!h.started.empty()) s += "started " + h.started;
    if (!h.started.empty() && !h.command.empty()) s += ", ";
    if (!h.command.empty()) s += "command: " + h.command;
    s += ")";
  }
  return s;
}

// Whether the descriptor and the path still name the same file (a
// releasing holder removes the path; a lock on the removed file is void).
bool SameFile(int fd, const std::string& path) {
  struct stat a {
  }, b{};
  if (::fstat(fd, &a) != 0 || ::stat(path.c_str(), &b) != 0) return false;
  return a.st_dev == b.st_dev && a.st_ino == b.st_ino;
}

}  // namespace

LockHolder ParseLockHolder(const std::string& text) {
  LockHolder h;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t colon = line.find(": ");
    if (colon == std::string::npos) continue;
    const std::string key = line.substr(0, colon), value = line.substr(colon + 2);
    if (key == "host") {
      h.host = value;
    } else if (key == "pid") {
      try {
        h.pid = std::stol(value);
      } catch (const std::exception&) {
        h.pid = 0;
      }
    } else if (key == "started") {
      h.started = value;
    } else if (key == "command") {
      h.command = value;
    }
  }
  return h;
}

FolderLock::FolderLock(const std::string& folder, const std::string& command)
    : folder_(folder), path_(folder + "/" + kLockFile) {
  const std::string host = HostName();
  for (int attempt = 0;; ++attempt) {
    int fd;
    do {
      fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    } while (fd < 0 && errno == EINTR);
    if (fd < 0) throw Error(path_ + ": cannot open the lock file: " + Cause(errno));
    int rc;
    do {
      rc = ::flock(fd, LOCK_EX | LOCK_NB);
    } while (rc != 0 && errno == EINTR);
    if (rc != 0) {
      const int error = errno;
      if (error != EWOULDBLOCK) {
        ::close(fd);
        throw Error(path_ + ": cannot lock: " + Cause(error));
      }
      // The holder writes its name right after locking: give it a moment.
      std::string text = ReadAll(fd);
      for (int i = 0; i < 20 && text.find("pid: ") == std::string::npos; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        text = ReadAll(fd);
      }
      ::close(fd);
      const LockHolder h = ParseLockHolder(text);
      std::string who;
      if (h.pid == 0) {
        who = "another process (it has not written its host and pid yet)";
      } else {
        who = Describe(h);
        if (h.host == host && h.pid == static_cast<long>(::getpid())) {
          who +=
              ", this process: another object of it still holds the folder; close or "
              "release it first";
        } else if (h.host == host && IsDead(h.pid)) {
          who +=
              ", which is no longer running; a process that inherited its lock (a fork) "
              "still holds it";
        }
      }
      throw FolderBusyError(folder_ + ": in use by another writer, " + who + "; it holds " + path_ +
                            " (one writer per folder: wait for it to end, or stop it)");
    }
    if (!SameFile(fd, path_)) {  // released (removed) between our open and flock
      ::close(fd);
      if (attempt >= 100) throw Error(path_ + ": cannot lock: the file keeps being replaced");
      continue;
    }
    fd_ = fd;
    break;
  }
  const std::string old = ReadAll(fd_);
  if (old.find("pid: ") != std::string::npos) {
    taken_over_ = ParseLockHolder(old);
    taken_over_dead_ = taken_over_->host == host && IsDead(taken_over_->pid);
  }
  const std::string text =
      "host: " + OneLine(host) + "\npid: " + std::to_string(::getpid()) + "\nstarted: " + NowUtc() +
      "\ncommand: " + OneLine(command.empty() ? OwnCommandLine() : command) + "\n";
  int error = 0;
  if (::ftruncate(fd_, 0) != 0) error = errno;
  std::size_t done = 0;
  while (error == 0 && done < text.size()) {
    const ssize_t n =
        ::pwrite(fd_, text.data() + done, text.size() - done, static_cast<off_t>(done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      error = n < 0 ? errno : ENOSPC;
      break;
    }
    done += static_cast<std::size_t>(n);
  }
  if (error != 0) {
    Release();
    throw Error(path_ + ": cannot write: " + Cause(error));
  }
}

FolderLock::~FolderLock() { Release(); }

FolderLock::FolderLock(FolderLock&& other) noexcept
    : folder_(std::move(other.folder_)),
      path_(std::move(other.path_)),
      fd_(std::exchange(other.fd_, -1)),
      taken_over_(std::move(other.taken_over_)),
      taken_over_dead_(other.taken_over_dead_) {}

FolderLock& FolderLock::operator=(FolderLock&& other) noexcept {
  if (this != &other) {
    Release();
    folder_ = std::move(other.folder_);
    path_ = std::move(other.path_);
    fd_ = std::exchange(other.fd_, -1);
    taken_over_ = std::move(other.taken_over_);
    taken_over_dead_ = other.taken_over_dead_;
  }
  return *this;
}

void FolderLock::Release() {
  if (fd_ < 0) return;
  // Remove the file while still holding it (never one another writer made).
  if (SameFile(fd_, path_)) ::unlink(path_.c_str());
  ::close(fd_);
  fd_ = -1;
}

std::string FolderLock::TakenOverMessage() const {
  if (!taken_over_) return "";
  return path_ + ": took over the lock left by " + Describe(*taken_over_) +
         (taken_over_dead_ ? ", which is no longer running" : ", which no longer held it");
}

}  // namespace uavrelay
