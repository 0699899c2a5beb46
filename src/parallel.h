// A minimal parallel loop. Work is split into contiguous, disjoint ranges;
// as long as each index's work writes only its own outputs, the result does
// not depend on the thread count.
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

}  // namespace shellmorph
