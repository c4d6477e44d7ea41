#include "uavsec/parallel.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include "uavsec/error.h"

namespace uavsec {
namespace {

TEST(ParallelFor, RunsEveryIterationOnce) {
  std::vector<std::atomic<int>> runs(1000);
  ParallelFor(runs.size(), 2, [&](size_t i) { ++runs[i]; });
  for (const auto& r : runs) EXPECT_EQ(r.load(), 1);
}

// An exception leaving an OpenMP region would call std::terminate; thrown by a worker thread
// (not the calling one), it must reach the caller as itself, message included.
TEST(ParallelFor, ExceptionOfAWorkerThreadReachesTheCaller) {
  std::atomic<int> arrived{0};
  std::mutex mutex;
  std::set<int> threads;
  const auto body = [&](int) {
    {
      const std::lock_guard<std::mutex> lock(mutex);
      threads.insert(omp_get_thread_num());
    }
    // Each of the two iterations waits for the other, so both threads take one (5 s at most).
    ++arrived;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (arrived.load() < 2 && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::yield();
    }
    if (omp_get_thread_num() == 1) throw InputError("thrown by thread 1");
  };
  try {
    ParallelFor(2, 2, body);
    FAIL() << "no exception reached the caller";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "thrown by thread 1");
  }
  EXPECT_EQ(threads, (std::set<int>{0, 1})) << "the loop did not run on 2 threads";
}

TEST(ParallelFor, IterationsAfterAFailureAreSkipped) {
  std::atomic<int> runs{0};
  EXPECT_THROW(ParallelFor(100000, 1,
                           [&](int i) {
                             ++runs;
                             if (i == 10) throw FileError("stop");
                           }),
               FileError);
  EXPECT_EQ(runs.load(), 11);  // one thread: iterations 0..10, then the rest skipped
}

}  // namespace
}  // namespace uavsec
