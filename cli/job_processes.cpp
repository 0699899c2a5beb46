#include "job_processes.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace shellmorph::cli {

JobProcesses::~JobProcesses() {
  while (!jobs_.empty()) wait_any();
}

bool JobProcesses::start(int tag, const std::vector<std::string>& interpolate_args,
                         std::string& reason) {
  int error_pipe[2];
  // Close-on-exec: no job inherits another's pipe (the child's own end is
  // duplicated onto its standard error, which keeps it open).
  if (pipe2(error_pipe, O_CLOEXEC) != 0) {
    reason = std::string("cannot make a pipe for a job (") + std::strerror(errno) + ")";
    return false;
  }
  // Everything the child needs is made before fork: between fork and exec it
  // only calls what is safe in a child of a process with threads.
  std::vector<std::string> words = {"shellmorph", "interpolate"};
  words.insert(words.end(), interpolate_args.begin(), interpolate_args.end());
  std::vector<char*> argv;
  for (std::string& word : words) argv.push_back(word.data());
  argv.push_back(nullptr);
  static const char kExecFailed[] = "error: cannot run /proc/self/exe for the job\n";
  const pid_t parent = getpid();

  const pid_t pid = fork();
  if (pid == 0) {
    // A job outlives no batch: killed with it (a farm's scheduler may stop
    // only the batch process).
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(3);
    dup2(error_pipe[1], STDERR_FILENO);
    execv("/proc/self/exe", argv.data());
    [[maybe_unused]] const ssize_t written =
        write(STDERR_FILENO, kExecFailed, sizeof kExecFailed - 1);
    _exit(3);
  }
  const int fork_error = errno;
  close(error_pipe[1]);
  if (pid < 0) {
    close(error_pipe[0]);
    reason = std::string("cannot start a process for the job (") + std::strerror(fork_error) + ")";
    return false;
  }
  jobs_.push_back({tag, pid, error_pipe[0], {}});
  return true;
}

EndedJob JobProcesses::reap(Job& job) {
  int status = 0;
  while (waitpid(job.pid, &status, 0) < 0 && errno == EINTR) {
  }
  EndedJob ended{job.tag, 3, std::move(job.messages)};
  if (WIFEXITED(status)) {
    ended.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    ended.messages += std::string("error: the job's process was killed by signal ") +
                      std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")\n";
  }
  return ended;
}

EndedJob JobProcesses::wait_any() {
  for (;;) {
    std::vector<pollfd> polled;
    for (const Job& job : jobs_) polled.push_back({job.error_fd, POLLIN, 0});
    if (poll(polled.data(), polled.size(), -1) < 0) {
      if (errno == EINTR) continue;
      // No way to watch the pipes: take the first job as it ends.
      Job& job = jobs_.front();
      close(job.error_fd);
      EndedJob ended = reap(job);
      jobs_.erase(jobs_.begin());
      return ended;
    }
    for (std::size_t i = 0; i < polled.size(); ++i) {
      if (polled[i].revents == 0) continue;
      Job& job = jobs_[i];
      char buffer[4096];
      const ssize_t got = read(job.error_fd, buffer, sizeof buffer);
      if (got > 0) {
        job.messages.append(buffer, static_cast<std::size_t>(got));
        continue;
      }
      if (got < 0 && errno == EINTR) continue;
      // The end of its standard error: the process is ending.
      close(job.error_fd);
      EndedJob ended = reap(job);
      jobs_.erase(jobs_.begin() + static_cast<std::ptrdiff_t>(i));
      return ended;
    }
  }
}

}  // namespace shellmorph::cli
