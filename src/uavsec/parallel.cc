#include "uavsec/parallel.h"

#include <omp.h>
#include <pthread.h>
#include <sys/resource.h>

#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "uavsec/error.h"

namespace uavsec {
namespace {

// The least stack a thread of uavsec is given: about ten times what planning and evaluation use.
constexpr std::size_t kMinStackBytes = std::size_t{1} << 20;

std::string Kib(std::size_t bytes) { return std::to_string(bytes / 1024) + " KiB"; }

// libgomp's syntax for OMP_STACKSIZE: a number, then B, K, M or G (K without one), blanks around.
std::optional<std::size_t> ParseStackSize(std::string_view text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front()))) {
    text.remove_prefix(1);
  }
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) {
    text.remove_suffix(1);
  }
  std::size_t digits = 0, value = 0;
  for (; digits < text.size() && std::isdigit(static_cast<unsigned char>(text[digits])); ++digits) {
    if (value > (std::size_t{1} << 40)) return std::nullopt;
    value = value * 10 + static_cast<std::size_t>(text[digits] - '0');
  }
  if (digits == 0 || text.size() > digits + 1) return std::nullopt;
  const char unit = text.size() == digits ? 'k' : static_cast<char>(std::tolower(text.back()));
  const int shift = unit == 'b' ? 0 : unit == 'k' ? 10 : unit == 'm' ? 20 : unit == 'g' ? 30 : -1;
  if (shift < 0 || value > (SIZE_MAX >> shift)) return std::nullopt;  // beyond 64 bits
  return value << shift;
}

// The stack of OpenMP's threads: OMP_STACKSIZE (else GOMP_STACKSIZE), which libgomp read at
// start-up, or nullopt for POSIX threads' default.
std::optional<std::size_t> OpenMpStackBytes() {
  for (const char* name : {"OMP_STACKSIZE", "GOMP_STACKSIZE"}) {
    const char* value = std::getenv(name);
    if (!value) continue;
    const std::optional<std::size_t> bytes = ParseStackSize(value);
    if (!bytes) {
      throw InputError("environment variable " + std::string(name) + " = '" + value +
                       "' is not a stack size (a number with an optional B, K, M or G suffix, "
                       "at least 1M)");
    }
    if (*bytes < kMinStackBytes) {
      throw InputError("environment variable " + std::string(name) + " = '" + value +
                       "' is out of range: must be at least 1M (" + Kib(kMinStackBytes) +
                       ") for uavsec's threads");
    }
    return bytes;
  }
  return std::nullopt;
}

// The main thread grows its stack up to RLIMIT_STACK, and POSIX threads get it as their default.
void CheckStackLimit() {
  struct rlimit limit = {};
  if (::getrlimit(RLIMIT_STACK, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) return;
  if (limit.rlim_cur < kMinStackBytes) {
    throw ResourceError("the stack size limit (ulimit -s) is " + Kib(limit.rlim_cur) +
                        "; uavsec needs at least " + Kib(kMinStackBytes) + " (ulimit -s 8192)");
  }
}

extern "C" void* DoNothing(void*) { return nullptr; }

// Starts and joins `count` threads with the stack OpenMP's get: a failure is the environment's
// (memory, process or stack limits), reported here because libgomp would end the process with
// exit 1 for it.
void ProbeThreads(int count, std::optional<std::size_t> stack_bytes) {
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  if (stack_bytes) pthread_attr_setstacksize(&attr, *stack_bytes);
  std::vector<pthread_t> started;
  int error = 0;
  for (int i = 0; i < count && error == 0; ++i) {
    pthread_t t;
    error = pthread_create(&t, &attr, DoNothing, nullptr);
    if (error == 0) started.push_back(t);
  }
  for (pthread_t t : started) pthread_join(t, nullptr);
  pthread_attr_destroy(&attr);
  if (error != 0) {
    std::string reason = std::strerror(error);
    reason[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(reason[0])));
    // With OMP_STACKSIZE set, its stacks are the likely cause: no limit need be set at all.
    const std::string cause =
        stack_bytes ? "OMP_STACKSIZE = " + Kib(*stack_bytes) +
                          " per thread is more than the memory there is, or the memory limit "
                          "(ulimit -v) or the process limit (ulimit -u) is too low: use a "
                          "smaller OMP_STACKSIZE or fewer --threads"
                    : "the memory limit, ulimit -v, or the process limit, ulimit -u, is too "
                      "low: use fewer --threads";
    throw ResourceError("cannot start " + std::to_string(count + 1) + " threads: " + reason + " (" +
                        cause + ")");
  }
}

}  // namespace

void RequireThreads(int threads) {
  static std::mutex mutex;
  static int proven = 0;  // libgomp keeps the threads it started for later regions
  const std::lock_guard<std::mutex> lock(mutex);
  // --threads K means K threads: OMP_DYNAMIC would let libgomp give fewer on a loaded machine,
  // and the file would record threads that did not run.
  omp_set_dynamic(0);
  // The variables are checked at every thread count: a value refused with two threads is
  // refused with one.
  const std::optional<std::size_t> stack_bytes = OpenMpStackBytes();
  if (proven == 0) CheckStackLimit();
  if (threads <= std::max(proven, 1)) {
    proven = std::max(proven, 1);
    return;
  }
  ProbeThreads(threads - 1, stack_bytes);
  proven = threads;
}

int ThreadsGranted(int threads) {
  // A region nested deeper than OMP_MAX_ACTIVE_LEVELS allows runs on its one thread.
  if (omp_get_active_level() >= omp_get_max_active_levels()) return 1;
  return std::clamp(omp_get_thread_limit(), 1, std::max(1, threads));
}

}  // namespace uavsec
