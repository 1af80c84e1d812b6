#include "uafusion/util/parallel_for.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

namespace uafusion {
namespace {

TEST(ParallelFor, RunsEveryIndexOnceWhateverTheThreadCount) {
  for (int threads : {0, 1, 2, 3, 8}) {
    std::vector<std::atomic<int>> runs(37);
    ParallelFor(37, threads, [&](int64_t i) { ++runs[static_cast<size_t>(i)]; });
    for (size_t i = 0; i < runs.size(); ++i) EXPECT_EQ(runs[i].load(), 1) << threads << " " << i;
  }
  int calls = 0;
  ParallelFor(0, 4, [&](int64_t) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(ParallelFor, OneThreadRunsInOrderOnTheCallersThread) {
  std::vector<int64_t> order;
  const std::thread::id caller = std::this_thread::get_id();
  ParallelFor(5, 1, [&](int64_t i) {
    EXPECT_EQ(std::this_thread::get_id(), caller);
    order.push_back(i);
  });
  EXPECT_EQ(order, (std::vector<int64_t>{0, 1, 2, 3, 4}));
}

TEST(ParallelFor, UsesMoreThanOneThreadWhenAsked) {
  // Two items that each wait for the other to start can only finish on two threads.
  std::atomic<int> started{0};
  std::set<std::thread::id> ids;
  std::mutex mu;
  ParallelFor(2, 2, [&](int64_t) {
    ++started;
    for (int spin = 0; started.load() < 2 && spin < 2000000000; ++spin) std::this_thread::yield();
    std::lock_guard<std::mutex> lock(mu);
    ids.insert(std::this_thread::get_id());
  });
  EXPECT_EQ(started.load(), 2);
  EXPECT_EQ(ids.size(), 2u);
}

TEST(ParallelFor, RethrowsTheWorkersException) {
  for (int threads : {1, 2}) {
    std::atomic<int> runs{0};
    EXPECT_THROW(ParallelFor(100, threads,
                             [&](int64_t i) {
                               ++runs;
                               if (i == 3) throw std::runtime_error("item 3");
                               // Slow items after it: the failure is seen before they all run.
                               if (i > 3) std::this_thread::sleep_for(std::chrono::milliseconds(1));
                             }),
                 std::runtime_error);
    EXPECT_GE(runs.load(), 4);
    EXPECT_LT(runs.load(), 100);  // the items after the failure do not all run
  }
}

}  // namespace
}  // namespace uafusion
