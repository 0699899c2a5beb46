#include "signal_cleanup.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "child_process.h"
#include "scratch_dir.h"

namespace shellmorph {
namespace {

void make_file(const std::string& path) { std::ofstream(path) << "contents\n"; }

TEST(SignalCleanup, ASignalRemovesTheRegisteredFilesAndEndsTheProcessByIt) {
  for (const int signal : {SIGTERM, SIGINT, SIGHUP, SIGPIPE, SIGXCPU}) {
    ScratchDir dir;
    const ChildEnd end = run_in_child([&] {
      remove_files_on_signals();
      make_file(dir / "a");
      make_file(dir / "b");
      make_file(dir / "kept");
      const RemovedOnSignal a(dir / "a"), b(dir / "b");
      ::raise(signal);
      ::_exit(20);
    });
    EXPECT_EQ(end.signal, signal) << strsignal(signal);
    EXPECT_EQ(dir.files(), std::vector<std::string>{"kept"}) << strsignal(signal);
  }
}

TEST(SignalCleanup, AReleasedFileStays) {
  ScratchDir dir;
  const ChildEnd end = run_in_child([&] {
    remove_files_on_signals();
    make_file(dir / "renamed");
    RemovedOnSignal registration(dir / "renamed");
    registration.release();
    { const RemovedOnSignal gone_out_of_scope(dir / "renamed"); }
    ::raise(SIGTERM);
  });
  EXPECT_EQ(end.signal, SIGTERM);
  EXPECT_EQ(dir.files(), std::vector<std::string>{"renamed"});
}

// nohup's SIGHUP, a background job's SIGINT: ignored before, ignored after.
TEST(SignalCleanup, AnInheritedIgnoredSignalStaysIgnored) {
  ScratchDir dir;
  const ChildEnd end = run_in_child([&] {
    ::signal(SIGHUP, SIG_IGN);
    remove_files_on_signals();
    make_file(dir / "a");
    const RemovedOnSignal a(dir / "a");
    ::raise(SIGHUP);
    ::_exit(std::filesystem::exists(dir / "a") ? 7 : 8);
  });
  EXPECT_EQ(end.signal, 0);
  EXPECT_EQ(end.exit_code, 7);
}

// A process started by kill(2) may take the signal on any of its threads.
TEST(SignalCleanup, ASignalOnAnotherThreadRemovesTheFiles) {
  ScratchDir dir;
  const ChildEnd end = run_in_child([&] {
    remove_files_on_signals();
    make_file(dir / "a");
    const RemovedOnSignal a(dir / "a");
    std::thread([] { ::raise(SIGTERM); }).join();
    ::_exit(20);
  });
  EXPECT_EQ(end.signal, SIGTERM);
  EXPECT_TRUE(dir.files().empty());
}

// batch --jobs forks its jobs: a job signalled before it has exec'd must not
// remove what its parent is writing.
TEST(SignalCleanup, AForkedChildLeavesItsParentsFiles) {
  ScratchDir dir;
  const ChildEnd end = run_in_child([&] {
    remove_files_on_signals();
    make_file(dir / "parents");
    const RemovedOnSignal parents(dir / "parents");
    const ChildEnd child = run_in_child([&] {
      make_file(dir / "childs");
      const RemovedOnSignal childs(dir / "childs");
      ::raise(SIGTERM);
    });
    ::_exit(child.signal == SIGTERM && std::filesystem::exists(dir / "parents") &&
                    !std::filesystem::exists(dir / "childs")
                ? 0
                : 9);
  });
  EXPECT_EQ(end.exit_code, 0);
}

// The slots are reused: registering and releasing many more files than there
// are slots leaves every one of the last ones removable.
TEST(SignalCleanup, SlotsAreReusedAfterRelease) {
  ScratchDir dir;
  const ChildEnd end = run_in_child([&] {
    remove_files_on_signals();
    for (int i = 0; i < 100; ++i) {
      make_file(dir / "x");
      const RemovedOnSignal x(dir / "x");
    }
    std::vector<std::unique_ptr<RemovedOnSignal>> last;
    for (int i = 0; i < 10; ++i) {
      make_file(dir / std::to_string(i));
      last.push_back(std::make_unique<RemovedOnSignal>(dir / std::to_string(i)));
    }
    ::raise(SIGTERM);
  });
  EXPECT_EQ(end.signal, SIGTERM);
  EXPECT_EQ(dir.files(), std::vector<std::string>{"x"});
}

}  // namespace
}  // namespace shellmorph
