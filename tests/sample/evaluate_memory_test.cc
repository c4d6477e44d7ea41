// Peak memory of an evaluation does not grow with the sample count: the batch means keep at most
// kMaxBatches entries per slot (evaluate.h), so 1e11 samples per slot need what 1e9 need.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include "uavsec/model/scenario.h"
#include "uavsec/sample/evaluate.h"

namespace uavsec {
namespace {

// Peak resident memory (KiB) of a child process that evaluates a 24-slot design at
// `samples_per_slot`, killed after `run_s` seconds (the evaluation would take hours: what the
// sample count could make it allocate happens up front, before the first chunk).
long PeakRssOfEvaluationKib(std::int64_t samples_per_slot, double run_s) {
  // q0 = qF and T = 12 s: 24 slots of 0.5 s, parked above the source, jamming in every slot.
  const Scenario s = MakeScenario({{"t_s", 12.0}, {"qf_x_m", 50.0}, {"qf_y_m", -800.0}});
  Design d{Eigen::Matrix<double, Eigen::Dynamic, 2>::Zero(s.num_slots + 1, 2),
           Eigen::VectorXd::Constant(s.num_slots, s.source_power_avg_w),
           Eigen::VectorXd::Constant(s.num_slots, s.jam_power_avg_w)};
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    EvaluationOptions o;
    o.samples_per_slot = samples_per_slot;
    o.flights = 0;
    o.threads = 1;
    Evaluate(s, d, o);
    _exit(0);
  }
  EXPECT_GT(pid, 0);
  std::this_thread::sleep_for(std::chrono::duration<double>(run_s));
  kill(pid, SIGKILL);
  int status = 0;
  rusage usage{};
  EXPECT_EQ(wait4(pid, &status, 0, &usage), pid);
  EXPECT_TRUE(WIFSIGNALED(status)) << "the evaluation finished before it was killed";
  return usage.ru_maxrss;
}

TEST(EvaluateMemory, PeakRssDoesNotGrowWithTheSampleCount) {
  const long small_kib = PeakRssOfEvaluationKib(1'000'000'000, 1.5);
  const long huge_kib = PeakRssOfEvaluationKib(100'000'000'000, 1.5);
  std::printf("peak RSS: 1e9 samples per slot %ld KiB, 1e11 %ld KiB\n", small_kib, huge_kib);
  // Per-chunk storage would be 1e11 / 32768 x 24 doubles = 586 MB.
  EXPECT_LT(huge_kib - small_kib, 16 * 1024);
}

}  // namespace
}  // namespace uavsec
