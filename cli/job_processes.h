// Jobs of batch --jobs N run side by side, each as a process of its own
// (this executable, `interpolate` with the job's arguments), so that jobs
// share nothing but the machine. Each job's standard error is kept whole
// and handed back when the job ends.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace shellmorph::cli {

//! One job that has ended.
struct EndedJob {
  int tag = 0;           //!< the caller's number for the job
  int exit_code = 0;     //!< its exit status; 3 when a signal ended it
  std::string messages;  //!< all it wrote on standard error
};

class JobProcesses {
 public:
  JobProcesses() = default;
  JobProcesses(const JobProcesses&) = delete;
  JobProcesses& operator=(const JobProcesses&) = delete;
  //! Waits for the jobs still running.
  ~JobProcesses();

  //! Starts `shellmorph interpolate ARGS...`; false (and why in `reason`)
  //! when no process can be started.
  bool start(int tag, const std::vector<std::string>& interpolate_args, std::string& reason);
  //! Jobs started and not yet handed back by wait_any.
  std::size_t running() const { return jobs_.size(); }
  //! Waits until a running job ends and hands it back. \pre running() > 0
  EndedJob wait_any();

 private:
  struct Job {
    int tag;
    pid_t pid;
    int error_fd;  //!< the read end of its standard error (closed when it ends)
    std::string messages;
  };
  static EndedJob reap(Job& job);
  std::vector<Job> jobs_;
};

}  // namespace shellmorph::cli
