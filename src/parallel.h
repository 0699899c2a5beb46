// A minimal parallel loop, and two pieces of work side by side. The loop
// splits its work into contiguous, disjoint ranges; as long as each index's
// work writes only its own outputs, the result does not depend on the thread
// count.
#pragma once

#include <algorithm>
#include <system_error>
#include <thread>
#include <vector>

namespace shellmorph {

//! The machine's hardware threads (at least 1).
inline int hardware_threads() {
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

//! Runs body(begin, end) over `threads` ranges covering [0, count); ranges
//! whose thread cannot be started run on the calling thread.
//! \pre body does not throw
template <typename Body>
void parallel_for(int count, int threads, const Body& body) {
  constexpr int kSmallest = 1024;  // below this a thread costs more than it saves
  threads = std::clamp(count / kSmallest, 1, std::max(threads, 1));
  if (threads == 1) {
    body(0, count);
    return;
  }
  auto range = [count, threads, &body](int t) {
    body(static_cast<int>(static_cast<long long>(count) * t / threads),
         static_cast<int>(static_cast<long long>(count) * (t + 1) / threads));
  };
  std::vector<std::thread> workers;
  workers.reserve(threads - 1);
  int t = 1;
  try {
    for (; t < threads; ++t) workers.emplace_back(range, t);
  } catch (const std::system_error&) {  // no more threads: the rest runs here
    for (; t < threads; ++t) range(t);
  }
  range(0);
  for (std::thread& w : workers) w.join();
}

//! Runs own() on the calling thread and, side by side, beside() on a helper
//! thread when `two` and one can be started; otherwise beside() after own(),
//! on the calling thread.
//! \pre neither throws; they write disjoint memory
template <typename Own, typename Beside>
void run_side_by_side(bool two, const Own& own, const Beside& beside) {
  std::thread helper;
  if (two) {
    try {
      helper = std::thread(beside);
    } catch (const std::system_error&) {  // no thread to be had: both on this one
    }
  }
  own();
  if (helper.joinable())
    helper.join();
  else
    beside();
}

}  // namespace shellmorph
