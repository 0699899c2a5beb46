#include "atomic_file.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "child_process.h"
#include "errors.h"
#include "scratch_dir.h"
#include "signal_cleanup.h"

namespace shellmorph {
namespace {

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream contents;
  contents << in.rdbuf();
  return contents.str();
}

void write_plain(const std::string& path, const std::string& contents) {
  std::ofstream(path, std::ios::binary) << contents;
}

mode_t permissions_of(const std::string& path) {
  struct stat info {};
  EXPECT_EQ(::stat(path.c_str(), &info), 0) << path;
  return info.st_mode & 07777;
}

auto writes(const std::string& contents) {
  return [contents](std::ostream& out) { out << contents; };
}

TEST(AtomicFile, WritesTheContentsAndLeavesNoTemporary) {
  ScratchDir dir;
  write_file_atomically(dir / "out.txt", writes("hello\n"));
  EXPECT_EQ(read_all(dir / "out.txt"), "hello\n");
  EXPECT_EQ(dir.files(), std::vector<std::string>{"out.txt"});
}

TEST(AtomicFile, WritesLargeContentsCompletely) {
  ScratchDir dir;
  std::string contents(3 * 65536 + 17, '\0');
  for (size_t i = 0; i < contents.size(); ++i) contents[i] = static_cast<char>(i * 31 % 251);
  write_file_atomically(dir / "big.bin", writes(contents));
  EXPECT_EQ(read_all(dir / "big.bin"), contents);
}

TEST(AtomicFile, NewFileGetsTheUmaskPermissions) {
  ScratchDir dir;
  const mode_t old_mask = ::umask(027);
  write_file_atomically(dir / "new.txt", writes("x"));
  ::umask(022);
  write_file_atomically(dir / "other.txt", writes("x"));
  ::umask(old_mask);
  EXPECT_EQ(permissions_of(dir / "new.txt"), 0640u);
  EXPECT_EQ(permissions_of(dir / "other.txt"), 0644u);
}

TEST(AtomicFile, ReplacesAnExistingFileAndKeepsItsPermissions) {
  ScratchDir dir;
  write_plain(dir / "out.txt", "old contents, longer than the new ones\n");
  ASSERT_EQ(::chmod((dir / "out.txt").c_str(), 0600), 0);
  write_file_atomically(dir / "out.txt", writes("new\n"));
  EXPECT_EQ(read_all(dir / "out.txt"), "new\n");
  EXPECT_EQ(permissions_of(dir / "out.txt"), 0600u);
  EXPECT_EQ(dir.files(), std::vector<std::string>{"out.txt"});
}

TEST(AtomicFile, MissingDirectoryIsAnOutputErrorNamingThePath) {
  ScratchDir dir;
  const std::string path = dir / "missing/x.glb";
  try {
    write_file_atomically(path, writes("x"));
    FAIL() << "no exception";
  } catch (const OutputError& error) {
    EXPECT_EQ(std::string(error.what()), path + ": cannot write (No such file or directory)");
    EXPECT_EQ(error.exit_code(), 4);
  }
  EXPECT_TRUE(dir.files().empty());
}

// The tests run as root, where a read-only directory still accepts files; a
// regular file used as the directory refuses them for everyone.
TEST(AtomicFile, UnwritableDirectoryIsAnOutputErrorAndLeavesNothing) {
  ScratchDir dir;
  write_plain(dir / "plain", "not a directory");
  const std::string path = dir / "plain/x.glb";
  try {
    write_file_atomically(path, writes("x"));
    FAIL() << "no exception";
  } catch (const OutputError& error) {
    EXPECT_EQ(std::string(error.what()), path + ": cannot write (Not a directory)");
  }
  EXPECT_EQ(dir.files(), std::vector<std::string>{"plain"});
  EXPECT_EQ(read_all(dir / "plain"), "not a directory");
}

TEST(AtomicFile, ADirectoryAtThePathIsAnOutputErrorAndLeavesNoTemporary) {
  ScratchDir dir;
  ASSERT_EQ(::mkdir((dir / "taken").c_str(), 0755), 0);
  EXPECT_THROW(write_file_atomically(dir / "taken", writes("x")), OutputError);
  EXPECT_EQ(dir.files(), std::vector<std::string>{"taken"});
  ::rmdir((dir / "taken").c_str());
}

TEST(AtomicFile, FailedStreamLeavesTheExistingFileIntact) {
  ScratchDir dir;
  write_plain(dir / "out.txt", "precious\n");
  const auto fails_halfway = [](std::ostream& out) {
    out << "half";
    out.setstate(std::ios::badbit);
  };
  try {
    write_file_atomically(dir / "out.txt", fails_halfway);
    FAIL() << "no exception";
  } catch (const OutputError& error) {
    EXPECT_NE(std::string(error.what()).find(dir / "out.txt"), std::string::npos);
  }
  EXPECT_EQ(read_all(dir / "out.txt"), "precious\n");
  EXPECT_EQ(dir.files(), std::vector<std::string>{"out.txt"});
}

TEST(AtomicFile, ExceptionFromTheWriterPropagatesAndLeavesTheExistingFileIntact) {
  ScratchDir dir;
  write_plain(dir / "out.txt", "precious\n");
  const auto throws_halfway = [](std::ostream& out) {
    out << std::string(100000, 'x');  // more than the buffer: some bytes reach the temporary
    throw std::logic_error("writer gave up");
  };
  EXPECT_THROW(write_file_atomically(dir / "out.txt", throws_halfway), std::logic_error);
  EXPECT_EQ(read_all(dir / "out.txt"), "precious\n");
  EXPECT_EQ(dir.files(), std::vector<std::string>{"out.txt"});
}

// A farm's SIGTERM (or Ctrl-C) while the contents are on their way: the
// process ends by the signal, the temporary goes with it, and the file it
// was to replace keeps its bytes. Without remove_files_on_signals the
// temporary stays (out.txt.tmp-XXXXXX, 100,000 bytes).
TEST(AtomicFile, ASignalDuringTheWriteRemovesTheTemporary) {
  ScratchDir dir;
  write_plain(dir / "out.txt", "precious\n");
  const ChildEnd end = run_in_child([&] {
    remove_files_on_signals();
    write_file_atomically(dir / "out.txt", [](std::ostream& out) {
      out << std::string(100000, 'x');
      ::raise(SIGTERM);
    });
  });
  EXPECT_EQ(end.signal, SIGTERM);
  EXPECT_EQ(read_all(dir / "out.txt"), "precious\n");
  EXPECT_EQ(dir.files(), std::vector<std::string>{"out.txt"});
}

// A file-size limit below the contents (ulimit -f): an OutputError naming the
// path and EFBIG's reason, not SIGXFSZ ending the process mid-write.
TEST(AtomicFile, AFileSizeLimitIsAnOutputError) {
  ScratchDir dir;
  const ChildEnd end = run_in_child([&] {
    remove_files_on_signals();
    const rlimit limit{4096, 4096};
    if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) ::_exit(10);
    try {
      write_file_atomically(dir / "big.bin", writes(std::string(100000, 'x')));
    } catch (const OutputError& error) {
      ::_exit(std::string(error.what()) == dir / "big.bin" + ": cannot write (File too large)"
                  ? 0
                  : 11);
    }
    ::_exit(12);
  });
  EXPECT_EQ(end.signal, 0);
  EXPECT_EQ(end.exit_code, 0);
  EXPECT_TRUE(dir.files().empty());
}

}  // namespace
}  // namespace shellmorph
