#include "stdin_input.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "child_process.h"
#include "scratch_dir.h"
#include "signal_cleanup.h"

namespace shellmorph {
namespace {

//! Sets TMPDIR for the life of the object.
class TemporaryDirectorySetting {
 public:
  explicit TemporaryDirectorySetting(const std::string& dir) {
    if (const char* old = std::getenv("TMPDIR")) old_ = old, had_ = true;
    ::setenv("TMPDIR", dir.c_str(), 1);
  }
  ~TemporaryDirectorySetting() {
    if (had_)
      ::setenv("TMPDIR", old_.c_str(), 1);
    else
      ::unsetenv("TMPDIR");
  }

 private:
  std::string old_;
  bool had_ = false;
};

TEST(StdinInput, TheTemporaryIsInTmpdirWithTheExtensionAndGoesWithTheObject) {
  ScratchDir dir;
  const TemporaryDirectorySetting tmpdir(dir.path());
  std::string path;
  {
    const TemporaryFile file("obj");
    path = file.path();
    EXPECT_EQ(path.rfind(dir / "shellmorph-", 0), 0u) << path;
    EXPECT_EQ(path.substr(path.size() - 4), ".obj");
    EXPECT_TRUE(std::filesystem::exists(path));
  }
  EXPECT_FALSE(std::filesystem::exists(path));
}

// A signal while the solve runs on a spooled input, or while a spooled
// output waits for its reader: the temporary goes with the process.
TEST(StdinInput, ASignalRemovesTheTemporary) {
  ScratchDir dir;
  const TemporaryDirectorySetting tmpdir(dir.path());
  const ChildEnd end = run_in_child([] {
    remove_files_on_signals();
    const TemporaryFile input("off"), output("glb");
    ::raise(SIGTERM);
  });
  EXPECT_EQ(end.signal, SIGTERM);
  EXPECT_TRUE(dir.files().empty());
}

TEST(StdinInput, MessagesNameStandardInputInsteadOfTheTemporary) {
  EXPECT_EQ(name_as_stdin("/tmp/shellmorph-ab.obj: line 3; /tmp/shellmorph-ab.obj",
                          "/tmp/shellmorph-ab.obj"),
            "-: line 3; -");
}

}  // namespace
}  // namespace shellmorph
