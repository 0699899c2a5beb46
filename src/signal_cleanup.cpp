#include "signal_cleanup.h"

#include <limits.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <mutex>

namespace shellmorph {
namespace {

constexpr int kSlots = 32;

//! One registered file. A handler reads `path` only while `owner` is this
//! process's id, which is stored after the path is complete.
struct Slot {
  std::atomic<bool> claimed{false};
  std::atomic<pid_t> owner{0};
  char path[PATH_MAX];
};
static_assert(std::atomic<pid_t>::is_always_lock_free && std::atomic<bool>::is_always_lock_free,
              "the signal handler reads these");

Slot slots[kSlots];

constexpr int kHandled[] = {SIGHUP,  SIGINT,  SIGQUIT, SIGTERM, SIGPIPE,
                            SIGALRM, SIGUSR1, SIGUSR2, SIGXCPU};

//! Async-signal-safe: removes this process's registered files, then ends it
//! by the same signal with the signal's default action.
extern "C" void remove_and_end(int signal) {
  const int saved_errno = errno;
  const pid_t self = ::getpid();
  for (Slot& slot : slots)
    if (slot.owner.load(std::memory_order_acquire) == self) ::unlink(slot.path);
  struct sigaction fallback {};
  fallback.sa_handler = SIG_DFL;
  ::sigemptyset(&fallback.sa_mask);
  ::sigaction(signal, &fallback, nullptr);
  sigset_t just;
  ::sigemptyset(&just);
  ::sigaddset(&just, signal);
  ::sigprocmask(SIG_UNBLOCK, &just, nullptr);
  ::raise(signal);
  errno = saved_errno;  // not reached: every handled signal's default ends the process
}

}  // namespace

void remove_files_on_signals() {
  static std::once_flag once;
  std::call_once(once, [] {
    struct sigaction action {};
    action.sa_handler = remove_and_end;
    ::sigemptyset(&action.sa_mask);
    for (const int s : kHandled) ::sigaddset(&action.sa_mask, s);  // one clean-up at a time
    for (const int s : kHandled) {
      struct sigaction current {};
      if (::sigaction(s, nullptr, &current) != 0 || current.sa_handler == SIG_IGN) continue;
      ::sigaction(s, &action, nullptr);
    }
    struct sigaction ignore {};
    ignore.sa_handler = SIG_IGN;
    ::sigemptyset(&ignore.sa_mask);
    ::sigaction(SIGXFSZ, &ignore, nullptr);
  });
}

RemovedOnSignal::RemovedOnSignal(const std::string& path) {
  if (path.empty() || path.size() >= PATH_MAX) return;
  for (int i = 0; i < kSlots; ++i) {
    bool expected = false;
    if (!slots[i].claimed.compare_exchange_strong(expected, true, std::memory_order_acquire))
      continue;
    std::memcpy(slots[i].path, path.c_str(), path.size() + 1);
    slots[i].owner.store(::getpid(), std::memory_order_release);
    slot_ = i;
    return;
  }
}

void RemovedOnSignal::release() {
  if (slot_ < 0) return;
  slots[slot_].owner.store(0, std::memory_order_release);
  slots[slot_].claimed.store(false, std::memory_order_release);
  slot_ = -1;
}

}  // namespace shellmorph
