// FolderLock (io/folder_lock.hpp): a second writer, in this process or in
// another one, is refused at once with the holder's host and pid; a lock
// left by a SIGKILLed process is taken over and reported; a clean release
// removes the lock file.
#include "uavrelay/io/folder_lock.hpp"

#include <signal.h>
#include <unistd.h>

#include <string>

#include "io/io_test_support.hpp"

namespace uavrelay {
namespace {

using io_test::Names;
using io_test::Slurp;
using io_test::TempFolder;

std::string Host() {
  char buf[256] = {};
  ::gethostname(buf, sizeof buf - 1);
  return buf;
}

std::string BusyMessage(const std::string& folder) {
  try {
    FolderLock second(folder);
  } catch (const FolderBusyError& e) {
    return e.what();
  }
  return "";
}

// A child process that takes the lock, reports through a pipe, and waits
// for a byte on another pipe before releasing it (or is killed).
struct HolderProcess {
  pid_t pid = -1;
  int ready[2] = {-1, -1}, go[2] = {-1, -1};
  explicit HolderProcess(const std::string& folder) {
    if (::pipe(ready) != 0 || ::pipe(go) != 0) ADD_FAILURE() << "pipe";
    pid = ::fork();
    if (pid == 0) {
      char c = 'n';
      try {
        FolderLock lock(folder, "holder of the test");
        c = 'y';
        if (::write(ready[1], &c, 1) != 1) ::_exit(3);
        ::read(go[0], &c, 1);  // until the parent says so, or dies
        lock.Release();
      } catch (const std::exception& e) {
        std::fprintf(stderr, "holder: %s\n", e.what());
        ::write(ready[1], &c, 1);
        ::_exit(2);
      }
      ::_exit(0);
    }
    char c = 0;
    EXPECT_EQ(::read(ready[0], &c, 1), 1);
    EXPECT_EQ(c, 'y') << "the holder could not take the lock";
  }
  int Finish() {
    char c = 'g';
    ::write(go[1], &c, 1);
    return Wait();
  }
  int Kill() {
    ::kill(pid, SIGKILL);
    return Wait();
  }
  int Wait() {
    int status = 0;
    ::waitpid(pid, &status, 0);
    for (int fd : {ready[0], ready[1], go[0], go[1]}) ::close(fd);
    return status;
  }
};

TEST(FolderLockTest, RecordsTheHolderAndRemovesTheFileOnRelease) {
  TempFolder dir;
  {
    FolderLock lock(dir.path.string(), "uavrelay train --out x");
    EXPECT_TRUE(lock.held());
    EXPECT_EQ(lock.path(), dir / ".lock");
    const LockHolder h = ParseLockHolder(Slurp(dir / ".lock"));
    EXPECT_EQ(h.host, Host());
    EXPECT_EQ(h.pid, static_cast<long>(::getpid()));
    EXPECT_EQ(h.command, "uavrelay train --out x");
    EXPECT_EQ(h.started.size(), 20u) << h.started;  // 2026-12-21T19:00:00Z
    EXPECT_FALSE(lock.taken_over());
    EXPECT_EQ(lock.TakenOverMessage(), "");
  }
  EXPECT_TRUE(Names(dir.path).empty());
  // Without a command: this process's command line.
  FolderLock lock(dir.path.string());
  EXPECT_NE(ParseLockHolder(Slurp(dir / ".lock")).command.find("folder_lock_test"),
            std::string::npos);
}

TEST(FolderLockTest, ASecondLockInThisProcessIsRefusedUntilReleased) {
  TempFolder dir;
  FolderLock first(dir.path.string());
  const std::string msg = BusyMessage(dir.path.string());
  EXPECT_EQ(msg.rfind(dir.path.string() + ": in use by another writer, pid " +
                          std::to_string(::getpid()) + " on host " + Host(),
                      0),
            0u)
      << msg;
  EXPECT_NE(msg.find("this process"), std::string::npos) << msg;
  first.Release();
  FolderLock second(dir.path.string());
  EXPECT_TRUE(second.held());
  EXPECT_FALSE(second.taken_over());
}

TEST(FolderLockTest, AnotherProcessIsRefusedWithItsHostAndPid) {
  TempFolder dir;
  HolderProcess holder(dir.path.string());
  const std::string msg = BusyMessage(dir.path.string());
  EXPECT_NE(msg.find("pid " + std::to_string(holder.pid) + " on host " + Host()), std::string::npos)
      << msg;
  EXPECT_NE(msg.find("command: holder of the test"), std::string::npos) << msg;
  EXPECT_NE(msg.find(dir / ".lock"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("this process"), std::string::npos) << msg;
  EXPECT_EQ(holder.Finish(), 0);
  FolderLock mine(dir.path.string());  // a clean release leaves nothing to take over
  EXPECT_FALSE(mine.taken_over());
}

TEST(FolderLockTest, ALockOfAKilledProcessIsTakenOver) {
  TempFolder dir;
  HolderProcess holder(dir.path.string());
  const pid_t dead = holder.pid;
  holder.Kill();
  // The file stays, naming the dead pid; the kernel freed the lock.
  EXPECT_EQ(ParseLockHolder(Slurp(dir / ".lock")).pid, static_cast<long>(dead));
  FolderLock mine(dir.path.string());
  ASSERT_TRUE(mine.taken_over());
  EXPECT_EQ(mine.taken_over()->pid, static_cast<long>(dead));
  EXPECT_EQ(mine.taken_over()->host, Host());
  const std::string note = mine.TakenOverMessage();
  EXPECT_NE(note.find(dir / ".lock"), std::string::npos) << note;
  EXPECT_NE(note.find("pid " + std::to_string(dead)), std::string::npos) << note;
  EXPECT_NE(note.find("no longer running"), std::string::npos) << note;
  EXPECT_EQ(ParseLockHolder(Slurp(dir / ".lock")).pid, static_cast<long>(::getpid()));
}

TEST(FolderLockTest, AMissingFolderIsAnErrorNamingTheFile) {
  TempFolder dir;
  const std::string folder = dir / "missing";
  try {
    FolderLock lock(folder);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              folder + "/.lock: cannot open the lock file: No such file or directory");
  }
}

}  // namespace
}  // namespace uavrelay
