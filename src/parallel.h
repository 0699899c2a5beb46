// A minimal parallel loop, and two pieces of work side by side. The loop
// splits its work into contiguous, disjoint ranges; as long as each index's
// work writes only its own outputs, the result does not depend on the thread
// count.
#pragma once

#ifdef __linux__
#include <sched.h>
#endif

#include <algorithm>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <system_error>
#include <thread>
#include <vector>

namespace shellmorph {

//! The CPUs this process may run on (at least 1): those of its affinity
//! mask where the system has one (taskset, a Slurm task's or a container's
//! cpuset), else the machine's hardware threads. A farm task bound to one
//! CPU of a 64-core node then evaluates on one thread, not on 64 that share
//! it.
inline int hardware_threads() {
#ifdef __linux__
  cpu_set_t allowed;
  if (sched_getaffinity(0, sizeof allowed, &allowed) == 0 && CPU_COUNT(&allowed) > 0)
    return CPU_COUNT(&allowed);
#endif
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

//! The thread count an option asks for: `requested`, or hardware_threads()
//! for 0 (the default of --threads).
inline int threads_for(int requested) { return requested > 0 ? requested : hardware_threads(); }

//! Runs work() and returns what it threw, or null: for the bodies given to
//! parallel_for and run_side_by_side, which must not throw; the caller
//! rethrows once they are done.
template <typename Work>
std::exception_ptr exception_of(const Work& work) noexcept {
  try {
    work();
  } catch (...) {
    return std::current_exception();
  }
  return nullptr;
}

//! Threads kept waiting for work, for parallel_for and run_side_by_side:
//! starting a thread and joining it took 55 us on this project's machine,
//! handing work to a waiting one and hearing back 15 us, and the twisted
//! camel's solves ask for about 40 a frame. Every piece of work gets a
//! thread of its own, an idle one or one started for it (the pool grows to
//! the most ever busy at once), so work that waits for other work (the
//! rounded solves' helper waits for the top in between its passes) runs
//! side by side with it as with a thread of its own.
class WorkerPool {
 public:
  //! One piece of work handed to a pool thread; it must outlive wait().
  class Job {
   public:
    template <typename Work>
    explicit Job(const Work& work)
        : run_([](const void* w) { (*static_cast<const Work*>(w))(); }), work_(&work) {}
    //! Returns once the work has run.
    void wait() {
      std::unique_lock<std::mutex> lock(mutex_);
      finished_.wait(lock, [this] { return done_; });
    }

   private:
    friend class WorkerPool;
    void finish() {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
      finished_.notify_one();  // under the lock: the waiter cannot return and free the job first
    }
    void (*run_)(const void*);
    const void* work_;
    std::mutex mutex_;
    std::condition_variable finished_;
    bool done_ = false;
  };

  static WorkerPool& instance() {
    static WorkerPool pool;
    return pool;
  }

  //! Threads started so far (the most ever busy at once).
  std::size_t threads() {
    std::lock_guard<std::mutex> lock(mutex_);
    return workers_.size();
  }

  //! Runs the job on a thread of the pool, started for it if none is idle;
  //! false, the job not run, if no thread can be had.
  bool start(Job& job) {
    Worker* worker = nullptr;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!idle_.empty()) {
        worker = idle_.back();
        idle_.pop_back();
      } else {
        auto fresh = std::make_unique<Worker>();
        worker = fresh.get();
        try {
          worker->thread = std::thread([this, worker] { serve(*worker); });
        } catch (const std::system_error&) {  // no more threads
          return false;
        }
        workers_.push_back(std::move(fresh));
      }
    }
    std::lock_guard<std::mutex> lock(worker->mutex);
    worker->job = &job;
    worker->wake.notify_one();
    return true;
  }

  ~WorkerPool() {
    for (const auto& worker : workers_) {
      std::lock_guard<std::mutex> lock(worker->mutex);
      worker->quit = true;
      worker->wake.notify_one();
    }
    for (const auto& worker : workers_) worker->thread.join();
  }

 private:
  struct Worker {
    std::thread thread;
    std::mutex mutex;
    std::condition_variable wake;
    Job* job = nullptr;
    bool quit = false;
  };

  WorkerPool() = default;

  void serve(Worker& worker) {
    for (;;) {
      Job* job = nullptr;
      {
        std::unique_lock<std::mutex> lock(worker.mutex);
        worker.wake.wait(lock, [&worker] { return worker.job != nullptr || worker.quit; });
        if (worker.job == nullptr) return;
        job = worker.job;
        worker.job = nullptr;
      }
      job->run_(job->work_);
      {
        // Idle again before the job says it is done, so that the caller's
        // next piece of work finds this thread instead of starting one.
        std::lock_guard<std::mutex> lock(mutex_);
        idle_.push_back(&worker);
      }
      job->finish();
    }
  }

  std::mutex mutex_;  //!< guards workers_ and idle_
  std::vector<std::unique_ptr<Worker>> workers_;
  std::vector<Worker*> idle_;
};

//! Runs body(begin, end) over `threads` ranges covering [0, count), each of
//! at least `smallest` items (the default: for items of a few operations,
//! below which a thread costs more than it saves); ranges whose thread
//! cannot be started run on the calling thread.
//! \pre body does not throw
template <typename Body>
void parallel_for(int count, int threads, const Body& body, int smallest = 1024) {
  threads = std::clamp(count / std::max(smallest, 1), 1, std::max(threads, 1));
  if (threads == 1) {
    body(0, count);
    return;
  }
  auto range = [count, threads, &body](int t) {
    body(static_cast<int>(static_cast<long long>(count) * t / threads),
         static_cast<int>(static_cast<long long>(count) * (t + 1) / threads));
  };
  struct Range {
    const decltype(range)& body;
    int t;
    void operator()() const { body(t); }
  };
  std::vector<Range> ranges;
  ranges.reserve(threads - 1);
  for (int t = 1; t < threads; ++t) ranges.push_back({range, t});
  std::vector<std::unique_ptr<WorkerPool::Job>> jobs;
  jobs.reserve(threads - 1);
  int t = 1;
  for (; t < threads; ++t) {
    jobs.push_back(std::make_unique<WorkerPool::Job>(ranges[t - 1]));
    if (!WorkerPool::instance().start(*jobs.back())) {
      jobs.pop_back();
      break;
    }
  }
  for (int rest = t; rest < threads; ++rest) range(rest);  // no more threads: run here
  range(0);
  for (const auto& job : jobs) job->wait();
}

//! Runs own() on the calling thread and, side by side, beside() on a helper
//! thread when `two` and one can be started; otherwise beside() after own(),
//! on the calling thread.
//! \pre neither throws; they write disjoint memory
template <typename Own, typename Beside>
void run_side_by_side(bool two, const Own& own, const Beside& beside) {
  WorkerPool::Job job(beside);
  const bool started = two && WorkerPool::instance().start(job);
  own();
  if (started)
    job.wait();
  else
    beside();  // no thread to be had: both on this one
}

}  // namespace shellmorph
