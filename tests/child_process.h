// Test helper: running a piece of a test in a child process of its own, for
// what would end or change the test process (signals, resource limits).
#pragma once

#include <functional>

namespace shellmorph {

//! How a child process ended.
struct ChildEnd {
  int exit_code = -1;  //!< its exit status, -1 if a signal ended it
  int signal = 0;      //!< the signal that ended it, 0 if it exited
};

//! Forks, runs `body` in the child and ends it with _exit(0) (or 125 if body
//! throws; body may _exit with a code of its own), and waits for it.
ChildEnd run_in_child(const std::function<void()>& body);

}  // namespace shellmorph
