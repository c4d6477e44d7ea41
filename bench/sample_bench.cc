// Monte Carlo sampler benchmark (Google Benchmark; not a test). Side by side, in one run:
//  - the naive baseline: std::mt19937_64 + std::exponential_distribution + std::log2 per sample;
//  - the production kernel (batched Philox4x32-10 + vectorized logs), double and float, compiled
//    for each instruction set this CPU has (the best one is what `evaluate` runs by default);
//  - a whole evaluation of an N = 320 design at 1e6 samples per slot;
// on 1 and 2 threads, in samples per second (one sample = one X and one Z draw and both rates).
// Every case is repeated and the repetitions of all cases are interleaved in random order, so a
// burst of load from a neighbour on a shared machine spreads over all of them instead of landing
// on one; the ratios at the end are of medians (and of the best repetitions).
//   build/bench/sample_bench [--benchmark_repetitions=N] [other Google Benchmark flags]
// (a summary line of a case filtered out with --benchmark_filter shows nan)
#include <benchmark/benchmark.h>
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "uavsec/plan/planner.h"
#include "uavsec/sample/evaluate.h"

namespace {

using namespace uavsec;

constexpr std::int64_t kNaiveSamples = 1 << 24;   // per iteration: about 0.6 s on one core
constexpr std::int64_t kKernelSamples = 1 << 26;  // per iteration: 0.2-1 s on one core
constexpr std::int64_t kChunkSamples = 1 << 16;

// One slot of the paper scenario hovering above S with mean powers.
const SlotSampler& TypicalSlot() {
  static const SlotSampler slot = [] {
    const Scenario s = MakeScenario({});
    return MakeSlotSampler(MakeSlotLink(s, {0, 0}, s.source_power_avg_w, s.jam_power_avg_w));
  }();
  return slot;
}

void Naive(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const SlotSampler& p = TypicalSlot();
  for (auto _ : state) {
    double total = 0.0;
#pragma omp parallel num_threads(threads) reduction(+ : total)
    {
      std::mt19937_64 rng(1234 + omp_get_thread_num());
      std::exponential_distribution<double> exp1(1.0);
      const std::int64_t mine = kNaiveSamples / threads;
      for (std::int64_t i = 0; i < mine; ++i) {
        const double x = exp1(rng), z = exp1(rng);
        const double ru = std::log2(1.0 + p.a / (p.b * x + p.c));
        const double re = std::log2(1.0 + p.t * z);
        total += ru + re;
      }
    }
    benchmark::DoNotOptimize(total);
  }
  state.SetItemsProcessed(state.iterations() * kNaiveSamples);
}

void Kernel(benchmark::State& state, Isa isa, Precision precision) {
  const int threads = static_cast<int>(state.range(0));
  const SlotSampler& p = TypicalSlot();
  constexpr std::int64_t chunks = kKernelSamples / kChunkSamples;
  for (auto _ : state) {
    double total = 0.0;
#pragma omp parallel for num_threads(threads) reduction(+ : total) schedule(static)
    for (std::int64_t c = 0; c < chunks; ++c) {
      const RateMoments m =
          SampleSlot(p, SampleStream{1, 0, 0}, static_cast<std::uint64_t>(c * kChunkSamples),
                     kChunkSamples, precision, isa);
      total += m.sum_u + m.sum_e;
    }
    benchmark::DoNotOptimize(total);
  }
  state.SetItemsProcessed(state.iterations() * kKernelSamples);
}

// NP/T jams in every slot, so every slot samples both links (the expensive case).
void EvaluateDesign(benchmark::State& state) {
  static const Scenario s = MakeScenario({{"t_s", 160.0}});
  static const Design d = [] {
    PlannerOptions o;
    o.threads = 2;
    return Plan(s, Algorithm::kNoPowerControl, o).design;
  }();
  EvaluationOptions o;
  o.samples_per_slot = 1'000'000;
  o.threads = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(Evaluate(s, d, o).ee_ergodic_bits_per_j);
  state.SetItemsProcessed(state.iterations() * d.NumSlots() * o.samples_per_slot);
}

// Prints as the console reporter does and keeps every repetition's rate, by case.
class Collector : public benchmark::ConsoleReporter {
 public:
  Collector() : ConsoleReporter(::isatty(STDOUT_FILENO) ? OO_ColorTabular : OO_Tabular) {}
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.run_type != Run::RT_Iteration || run.error_occurred) continue;
      const std::string name = run.run_name.function_name + "/" + run.run_name.args;
      rates_[name].push_back(run.counters.at("items_per_second").value);
      seconds_[name].push_back(run.real_accumulated_time / static_cast<double>(run.iterations));
    }
    ConsoleReporter::ReportRuns(runs);
  }
  static double Median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty()      ? NAN
           : v.size() % 2 ? v[v.size() / 2]
                          : (v[v.size() / 2 - 1] + v[v.size() / 2]) / 2;
  }
  double MedianRate(const std::string& name) const { return Median(Get(rates_, name)); }
  double BestRate(const std::string& name) const {
    const auto v = Get(rates_, name);
    return v.empty() ? NAN : *std::max_element(v.begin(), v.end());
  }
  double MedianSeconds(const std::string& name) const { return Median(Get(seconds_, name)); }

 private:
  static std::vector<double> Get(const std::map<std::string, std::vector<double>>& m,
                                 const std::string& name) {
    const auto it = m.find(name);
    return it == m.end() ? std::vector<double>{} : it->second;
  }
  std::map<std::string, std::vector<double>> rates_, seconds_;
};

std::string KernelName(Isa isa, Precision precision) {
  return std::string("kernel/") + IsaName(isa) +
         (precision == Precision::kDouble ? "/double" : "/float");
}

}  // namespace

int main(int argc, char** argv) {
  // Defaults first, so that flags given on the command line override them.
  std::vector<char*> args = {argv[0]};
  std::string interleave = "--benchmark_enable_random_interleaving=true",
              repetitions = "--benchmark_repetitions=5";
  args.push_back(interleave.data());
  args.push_back(repetitions.data());
  for (int i = 1; i < argc; ++i) args.push_back(argv[i]);
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 2;

  // One timed call per repetition, wall time (the work is OpenMP-parallel), on 1 [and 2] threads.
  auto configure = [](benchmark::internal::Benchmark* b, bool two_threads) {
    b->ArgName("threads")->Arg(1)->Iterations(1)->UseRealTime()->Unit(benchmark::kMillisecond);
    if (two_threads) b->Arg(2);
  };
  configure(benchmark::RegisterBenchmark("naive", Naive), true);
  for (Isa isa : SupportedIsas()) {
    for (Precision precision : {Precision::kDouble, Precision::kFloat}) {
      // The default build also on two threads.
      configure(
          benchmark::RegisterBenchmark(KernelName(isa, precision).c_str(), Kernel, isa, precision),
          isa == BestIsa());
    }
  }
  configure(benchmark::RegisterBenchmark("evaluate_n320_1e6", EvaluateDesign), true);

  Collector collector;
  benchmark::RunSpecifiedBenchmarks(&collector);

  const std::string best = KernelName(BestIsa(), Precision::kDouble);
  const double naive1 = collector.MedianRate("naive/threads:1");
  std::printf("\nsamples/s, median of repetitions (one sample = X and Z drawn, both rates)\n");
  std::printf("%-26s %8s %12s %10s\n", "sampler", "threads", "samples/s", "vs naive");
  std::printf("%-26s %8d %12.3e %9.2fx\n", "naive", 1, naive1, 1.0);
  for (Isa isa : SupportedIsas()) {
    for (Precision precision : {Precision::kDouble, Precision::kFloat}) {
      const std::string name = KernelName(isa, precision);
      for (int threads : {1, 2}) {
        const double rate = collector.MedianRate(name + "/threads:" + std::to_string(threads));
        if (std::isnan(rate)) continue;
        std::printf("%-26s %8d %12.3e %9.2fx\n", name.c_str(), threads, rate, rate / naive1);
      }
    }
  }
  std::printf("\n%s over naive, one thread: %.2fx (target >= 5x)\n", best.c_str(),
              collector.MedianRate(best + "/threads:1") / naive1);
  std::printf("%s scaling 1 -> 2 threads: %.2fx median, %.2fx best (target >= 1.85x)\n",
              best.c_str(),
              collector.MedianRate(best + "/threads:2") / collector.MedianRate(best + "/threads:1"),
              collector.BestRate(best + "/threads:2") / collector.BestRate(best + "/threads:1"));
  std::printf("naive scaling 1 -> 2 threads: %.2fx median\n",
              collector.MedianRate("naive/threads:2") / naive1);
  std::printf(
      "evaluation N = 320 x 1e6 samples/slot: %.3f s on 1 thread, %.3f s on 2 "
      "(target < 1.5 s on 2)\n",
      collector.MedianSeconds("evaluate_n320_1e6/threads:1"),
      collector.MedianSeconds("evaluate_n320_1e6/threads:2"));
  benchmark::Shutdown();
  return 0;
}
