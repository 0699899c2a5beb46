#include "atomic_file.h"

#include <dirent.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "errors.h"

namespace shellmorph {
namespace {

//! A fresh directory under the test temp dir, removed with its files.
class ScratchDir {
 public:
  ScratchDir() {
    std::string name = ::testing::TempDir() + "/atomic_file_test-XXXXXX";
    if (::mkdtemp(name.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = name;
  }
  ~ScratchDir() {
    for (const std::string& file : files()) ::unlink((path_ + "/" + file).c_str());
    ::rmdir(path_.c_str());
  }
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }

  //! Names of the regular files in the directory, sorted.
  std::vector<std::string> files() const {
    std::vector<std::string> names;
    if (DIR* dir = ::opendir(path_.c_str())) {
      while (const dirent* entry = ::readdir(dir)) {
        const std::string name = entry->d_name;
        if (name != "." && name != "..") names.push_back(name);
      }
      ::closedir(dir);
    }
    std::sort(names.begin(), names.end());
    return names;
  }

 private:
  std::string path_;
};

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

}  // namespace
}  // namespace shellmorph
