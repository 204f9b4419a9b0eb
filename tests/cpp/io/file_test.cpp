// WriteFileAtomically and ReadFileBytes (io/file.hpp): a failed write (a
// full tmpfs: ENOSPC; a file-size limit: EFBIG) leaves the previous file
// byte for byte and no temporary file, and the message names the path and
// the strerror text; concurrent writers never share a temporary file.
#include "uavrelay/io/file.hpp"

#include <fcntl.h>
#include <sched.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/stat.h>

#include <atomic>
#include <csignal>
#include <cstring>
#include <thread>

#include "io/io_test_support.hpp"
#include "uavrelay/error.hpp"

namespace uavrelay {
namespace {

namespace fs = std::filesystem;
using io_test::InChild;
using io_test::Names;
using io_test::Slurp;
using io_test::TempFolder;

std::string MessageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(FileTest, WritesReplacesAndLeavesNoTemporaryFile) {
  TempFolder dir;
  const std::string path = dir / "a.bin";
  WriteFileAtomically(path, "first");
  WriteFileAtomically(path, std::string(100000, 'x'));
  EXPECT_EQ(ReadFileBytes(path), std::string(100000, 'x'));
  EXPECT_EQ(Names(dir.path), std::vector<std::string>{"a.bin"});
  // The mode of an ordinary create: 0666 minus the umask.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0666 & ~mask);
}

TEST(FileTest, ErrorsNameThePathAndTheCause) {
  TempFolder dir;
  const std::string missing = dir / "no/such/folder/a.bin";
  const std::string msg = MessageOf([&] { WriteFileAtomically(missing, "x"); });
  EXPECT_EQ(msg.rfind(missing + ": cannot create a temporary file in ", 0), 0u) << msg;
  EXPECT_NE(msg.find("No such file or directory"), std::string::npos) << msg;
  const std::string read = MessageOf([&] { ReadFileBytes(missing); });
  EXPECT_EQ(read, missing + ": cannot open for reading: No such file or directory");
  // A folder in the way of the rename: the temporary file is removed.
  fs::create_directory(dir.path / "taken");
  fs::create_directory(dir.path / "taken" / "inside");
  const std::string taken = dir / "taken";
  const std::string rename = MessageOf([&] { WriteFileAtomically(taken, "x"); });
  EXPECT_NE(rename.find(taken + ": cannot rename "), std::string::npos) << rename;
  EXPECT_NE(rename.find("Is a directory"), std::string::npos) << rename;
  EXPECT_EQ(Names(dir.path), (std::vector<std::string>{"taken"}));
}

// RLIMIT_FSIZE with SIGXFSZ ignored: write(2) fails with EFBIG past the
// limit, as it does on a full disk with ENOSPC; runs without privileges.
TEST(FileTest, AFileSizeLimitKeepsThePreviousFile) {
  TempFolder dir;
  const std::string path = dir / "checkpoint.bin";
  WriteFileAtomically(path, "previous checkpoint");
  const int code = InChild([&] {
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{4096, 4096};
    if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) return 2;
    const std::string msg = MessageOf([&] { WriteFileAtomically(path, std::string(65536, 'n')); });
    if (msg != path + ": cannot write: File too large") {
      std::fprintf(stderr, "message: '%s'\n", msg.c_str());
      return 3;
    }
    return 0;
  });
  EXPECT_EQ(code, 0);
  EXPECT_EQ(ReadFileBytes(path), "previous checkpoint");
  EXPECT_EQ(Names(dir.path), std::vector<std::string>{"checkpoint.bin"});
}

// A real full filesystem: a 64 KiB tmpfs mounted in a private mount
// namespace of a child process (it vanishes with the child), filled by a
// filler file. Needs CAP_SYS_ADMIN (root in CI); skipped otherwise.
TEST(FileTest, AFullTmpfsKeepsThePreviousFileAndWritesOnceFreed) {
  TempFolder dir;
  const std::string mnt = dir.path.string();
  const int code = InChild([&] {
    if (::unshare(CLONE_NEWNS) != 0) return 77;
    if (::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0) return 77;
    if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=64k") != 0) return 77;
    const std::string path = mnt + "/episodes.csv";
    WriteFileAtomically(path, "episode,return\n1,0.5\n");
    // Fill what is left.
    const int fd = ::open((mnt + "/filler").c_str(), O_WRONLY | O_CREAT, 0644);
    const std::string block(4096, 'f');
    while (::write(fd, block.data(), block.size()) > 0) {
    }
    const bool full = errno == ENOSPC;
    ::close(fd);
    if (!full) return 4;
    const std::string msg =
        MessageOf([&] { WriteFileAtomically(path, "episode,return\n1,0.5\n2,0.7\n"); });
    if (msg != path + ": cannot write: No space left on device") {
      std::fprintf(stderr, "message: '%s'\n", msg.c_str());
      return 5;
    }
    if (ReadFileBytes(path) != "episode,return\n1,0.5\n") return 6;
    if (Names(mnt) != std::vector<std::string>{"episodes.csv", "filler"}) return 7;
    ::unlink((mnt + "/filler").c_str());
    WriteFileAtomically(path, "episode,return\n1,0.5\n2,0.7\n");
    if (ReadFileBytes(path) != "episode,return\n1,0.5\n2,0.7\n") return 8;
    return 0;
  });
  if (code == 77) GTEST_SKIP() << "cannot mount a tmpfs here (needs CAP_SYS_ADMIN)";
  EXPECT_EQ(code, 0) << "see the child's message above";
}

// Two threads replacing one file: with one fixed temporary name they would
// write into each other's file; with unique names every read is whole.
TEST(FileTest, ConcurrentWritersNeverShareATemporaryFile) {
  TempFolder dir;
  const std::string path = dir / "status.json";
  const std::string a(50000, 'a'), b(70000, 'b');
  WriteFileAtomically(path, a);
  std::atomic<bool> torn{false};
  auto writer = [&](const std::string& bytes) {
    for (int i = 0; i < 100; ++i) {
      WriteFileAtomically(path, bytes);
      const std::string now = Slurp(path);
      if (now != a && now != b) torn = true;
    }
  };
  std::thread t1(writer, a), t2(writer, b);
  t1.join();
  t2.join();
  EXPECT_FALSE(torn);
  EXPECT_EQ(Names(dir.path), std::vector<std::string>{"status.json"});
}

}  // namespace
}  // namespace uavrelay
