// The parallel loop and the side-by-side pair on the pool's threads: every
// index once, work that waits for other work, work inside work, and the pool
// reusing its threads.

#include "parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace shellmorph {
namespace {

//! Spins until `flag` is set or ten seconds pass; false on the timeout.
bool wait_for(const std::atomic<bool>& flag) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!flag.load()) {
    if (std::chrono::steady_clock::now() > give_up) return false;
    std::this_thread::yield();
  }
  return true;
}

// A body that throws on a helper thread hands its exception back to the
// caller, which rethrows it once both are done.
TEST(Parallel, ExceptionOfKeepsWhatABodyThrew) {
  int ran = 0;
  EXPECT_EQ(exception_of([&] { ++ran; }), nullptr);
  std::exception_ptr own, beside;
  run_side_by_side(
      true, [&] { own = exception_of([&] { ++ran; }); },
      [&] { beside = exception_of([] { throw std::runtime_error("beside failed"); }); });
  EXPECT_EQ(ran, 2);
  EXPECT_EQ(own, nullptr);
  ASSERT_NE(beside, nullptr);
  try {
    std::rethrow_exception(beside);
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "beside failed");
  }
}

TEST(Parallel, EveryIndexOnceForEveryThreadCount) {
  for (const int count : {0, 1, 1023, 1024, 5000, 100000})
    for (const int threads : {1, 2, 3, 8}) {
      std::vector<int> hits(count, 0);
      parallel_for(count, threads, [&](int begin, int end) {
        for (int i = begin; i < end; ++i) ++hits[i];
      });
      for (int i = 0; i < count; ++i) ASSERT_EQ(hits[i], 1) << count << " " << threads << " " << i;
    }
}

TEST(Parallel, SideBySideRunsBothAtOnce) {
  // Each side waits for the other's flag: run one after the other, neither
  // would see the other's.
  for (int round = 0; round < 50; ++round) {
    std::atomic<bool> own_started{false}, beside_started{false};
    bool own_saw = false, beside_saw = false;
    run_side_by_side(
        true,
        [&] {
          own_started = true;
          own_saw = wait_for(beside_started);
        },
        [&] {
          beside_started = true;
          beside_saw = wait_for(own_started);
        });
    ASSERT_TRUE(own_saw && beside_saw) << round;
  }
}

TEST(Parallel, WithoutTwoTheSecondRunsAfterTheFirst) {
  std::vector<int> order;
  run_side_by_side(
      false, [&] { order.push_back(1); }, [&] { order.push_back(2); });
  EXPECT_EQ(order, (std::vector<int>{1, 2}));
}

TEST(Parallel, LoopsInsideSideBySideWork) {
  std::vector<int> hits(20000, 0);
  auto half = [&](int first) {
    parallel_for(10000, 2, [&](int begin, int end) {
      for (int i = begin; i < end; ++i) ++hits[first + i];
    });
  };
  run_side_by_side(
      true, [&] { half(0); }, [&] { half(10000); });
  for (int h : hits) ASSERT_EQ(h, 1);
}

TEST(Parallel, ThePoolReusesItsThreads) {
  // Many loops one after another need no more threads than one loop.
  for (int round = 0; round < 200; ++round) parallel_for(4096, 2, [](int, int) {});
  const std::size_t after_loops = WorkerPool::instance().threads();
  for (int round = 0; round < 200; ++round) parallel_for(4096, 2, [](int, int) {});
  EXPECT_EQ(WorkerPool::instance().threads(), after_loops);
  EXPECT_GE(after_loops, 1u);
}

}  // namespace
}  // namespace shellmorph
