#ifndef UAVSEC_PARALLEL_H_
#define UAVSEC_PARALLEL_H_

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>

namespace uavsec {

// Runs body(i) for i in [0, n) on up to `threads` OpenMP threads, one iteration at a time per
// thread (dynamic schedule). An exception leaving an OpenMP region calls std::terminate, so the
// first exception any iteration throws is captured, the iterations not yet started are skipped,
// and it is rethrown on the calling thread after the loop.
// Throws ResourceError unless the stack limit (ulimit -s) and `threads` threads with OpenMP's
// stack can be had, and InputError for an OMP_STACKSIZE below what uavsec needs: libgomp would
// end the process with exit 1 where its threads cannot start, and a thread with too small a
// stack dies of SIGSEGV. Checked once per higher thread count.
void RequireThreads(int threads);

// The threads a ParallelFor of `threads` gets: OMP_THREAD_LIMIT caps the team OpenMP forms, and
// a region nested beyond OMP_MAX_ACTIVE_LEVELS gets one (OMP_DYNAMIC is switched off).
int ThreadsGranted(int threads);

template <typename Index, typename Body>
void ParallelFor(Index n, int threads, Body&& body) {
  RequireThreads(threads);
  std::exception_ptr first;
  std::mutex mutex;
  std::atomic<bool> failed{false};
#pragma omp parallel for schedule(dynamic, 1) num_threads(std::max(1, threads))
  for (Index i = 0; i < n; ++i) {
    if (failed.load(std::memory_order_relaxed)) continue;
    try {
      body(i);
    } catch (...) {
      const std::lock_guard<std::mutex> lock(mutex);
      if (!first) first = std::current_exception();
      failed.store(true, std::memory_order_relaxed);
    }
  }
  if (first) std::rethrow_exception(first);
}

}  // namespace uavsec

#endif  // UAVSEC_PARALLEL_H_
