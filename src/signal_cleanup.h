// Files that must not outlive the process: the temporaries an output is
// written through, standard input spooled to disk. Their owners remove them
// on every return and exception; a signal that ends the process (a farm's
// SIGTERM at its time limit, Ctrl-C, a closed pipe) would skip that, so the
// handlers installed here remove them first.
#pragma once

#include <string>

namespace shellmorph {

//! Installs, once per process, handlers that remove every file registered
//! with RemovedOnSignal and then end the process by the same signal, with
//! its default action (so the exit status still says which signal):
//! SIGHUP, SIGINT, SIGQUIT, SIGTERM, SIGPIPE, SIGALRM, SIGUSR1, SIGUSR2 and
//! SIGXCPU. A signal the process inherited as ignored (nohup's SIGHUP, a
//! background job's SIGINT) stays ignored. SIGXFSZ is ignored, so that a
//! write past the file-size limit fails with EFBIG and is reported as an
//! error ("File too large") instead of killing the process. SIGKILL cannot
//! be caught: it leaves the files behind.
void remove_files_on_signals();

//! Registers `path` for removal on a signal (see remove_files_on_signals)
//! while this object lives, in the process that made it (a child forked
//! after it does not remove the parent's files). Registration is best
//! effort: past 32 files at a time, or for a path longer than PATH_MAX,
//! nothing is registered; and a signal in the instant between a file's
//! creation and its registration leaves it behind. Relative paths are taken
//! from the working directory at the signal (the tool never changes it).
class RemovedOnSignal {
 public:
  explicit RemovedOnSignal(const std::string& path);
  ~RemovedOnSignal() { release(); }
  RemovedOnSignal(const RemovedOnSignal&) = delete;
  RemovedOnSignal& operator=(const RemovedOnSignal&) = delete;

  //! No longer removed on a signal: the file has been removed or renamed.
  void release();

 private:
  int slot_ = -1;
};

}  // namespace shellmorph
