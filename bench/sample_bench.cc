// Monte Carlo sampler benchmark (not a test). In one run, side by side:
//  - the naive baseline: std::mt19937_64 + std::exponential_distribution + std::log2 per sample;
//  - the production kernel (batched Philox4x32-10 + vectorized logs), double and float, compiled
//    for each instruction set this CPU has (the best one is what `evaluate` runs by default);
// on 1 and 2 threads, in samples per second (one sample = one X and one Z draw and both rates),
// and a whole evaluation of an N = 320 design at 1e6 samples per slot.
//   build/bench/sample_bench
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "uavsec/plan/planner.h"
#include "uavsec/sample/evaluate.h"

namespace {

using Clock = std::chrono::steady_clock;
using namespace uavsec;

double Seconds(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// One slot of the paper scenario hovering above S with mean powers.
SlotSampler TypicalSlot() {
  const Scenario s = MakeScenario({});
  return MakeSlotSampler(MakeSlotLink(s, {0, 0}, s.source_power_avg_w, s.jam_power_avg_w));
}

double NaiveRate(const SlotSampler& p, std::int64_t samples, int threads, double* checksum) {
  double total = 0.0;
  const auto t0 = Clock::now();
#pragma omp parallel num_threads(threads) reduction(+ : total)
  {
    std::mt19937_64 rng(1234 + omp_get_thread_num());
    std::exponential_distribution<double> exp1(1.0);
    const std::int64_t mine = samples / threads;
    double sum = 0.0;
    for (std::int64_t i = 0; i < mine; ++i) {
      const double x = exp1(rng), z = exp1(rng);
      const double ru = std::log2(1.0 + p.a / (p.b * x + p.c));
      const double re = std::log2(1.0 + p.t * z);
      sum += ru + re;
    }
    total += sum;
  }
  *checksum = total;
  return static_cast<double>(samples) / Seconds(t0);
}

double KernelRate(const SlotSampler& p, std::int64_t samples, int threads, Precision precision,
                  Isa isa, double* checksum) {
  constexpr std::int64_t kChunk = 1 << 16;
  const std::int64_t chunks = samples / kChunk;
  double total = 0.0;
  const auto t0 = Clock::now();
#pragma omp parallel for num_threads(threads) reduction(+ : total) schedule(static)
  for (std::int64_t c = 0; c < chunks; ++c) {
    const RateMoments m = SampleSlot(
        p, SampleStream{1, 0, 0}, static_cast<std::uint64_t>(c * kChunk), kChunk, precision, isa);
    total += m.sum_u + m.sum_e;
  }
  *checksum = total;
  return static_cast<double>(chunks * kChunk) / Seconds(t0);
}

}  // namespace

int main() {
  const SlotSampler p = TypicalSlot();
  const std::int64_t samples = 1 << 27;  // 1.3e8 per measurement
  double checksum = 0.0;
  std::printf("%-38s %8s %14s %10s\n", "sampler", "threads", "samples/s", "vs naive");
  double naive1 = 0.0, kernel1 = 0.0, kernel2 = 0.0;
  for (int threads : {1, 2}) {
    const double naive = NaiveRate(p, samples / 4, threads, &checksum);
    if (threads == 1) naive1 = naive;
    std::printf("%-38s %8d %14.3e %9.2fx\n", "naive (mt19937_64 + exp + log2)", threads, naive,
                naive / naive1);
    // Every instruction set on one thread; the best one (the default) on two.
    for (Isa isa : SupportedIsas()) {
      if (threads == 2 && isa != BestIsa()) continue;
      for (Precision precision : {Precision::kDouble, Precision::kFloat}) {
        const double rate = KernelRate(p, samples, threads, precision, isa, &checksum);
        if (isa == BestIsa() && precision == Precision::kDouble) {
          (threads == 1 ? kernel1 : kernel2) = rate;
        }
        const std::string label = std::string("kernel ") + IsaName(isa) +
                                  (precision == Precision::kDouble ? ", double" : ", float");
        std::printf("%-38s %8d %14.3e %9.2fx\n", label.c_str(), threads, rate, rate / naive1);
      }
    }
  }
  std::printf("\nkernel (%s, double) over naive, one thread: %.2fx (target >= 5x)\n",
              IsaName(BestIsa()), kernel1 / naive1);
  std::printf("kernel scaling 1 -> 2 threads: %.2fx (target >= 1.85x)\n", kernel2 / kernel1);

  const Scenario s = MakeScenario({{"t_s", 160.0}});
  PlannerOptions plan_options;
  plan_options.threads = 2;
  // NP/T jams in every slot, so every slot samples both links (the expensive case).
  const Design d = Plan(s, Algorithm::kNoPowerControl, plan_options).design;
  for (int threads : {1, 2}) {
    EvaluationOptions o;
    o.samples_per_slot = 1'000'000;
    o.threads = threads;
    const Evaluation ev = Evaluate(s, d, o);
    std::printf(
        "evaluation N = 320 x 1e6 samples/slot, %d thread(s): %.3f s (target < 1.5 s on 2)\n",
        threads, ev.wall_time_s);
  }
  std::printf("(checksum %g)\n", checksum);
  return 0;
}
