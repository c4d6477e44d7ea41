#ifndef UAVSEC_BENCH_BENCH_SUPPORT_H_
#define UAVSEC_BENCH_BENCH_SUPPORT_H_

// What the benchmarks share: Google Benchmark with our defaults (every case repeated, the
// repetitions of all cases interleaved in random order, so that a burst of load from a neighbour
// on a shared machine spreads over all cases instead of landing on one), and a reporter that
// keeps every repetition's numbers so the benchmark can print ratios of medians at the end.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace uavsec::bench {

// benchmark::Initialize with defaults placed before the command line's flags, which override them.
// Returns false (after printing) on an unknown flag.
inline bool InitializeBenchmarks(int argc, char** argv, int repetitions) {
  std::vector<std::string> defaults = {"--benchmark_enable_random_interleaving=true",
                                       "--benchmark_repetitions=" + std::to_string(repetitions)};
  std::vector<char*> args = {argv[0]};
  for (std::string& d : defaults) args.push_back(d.data());
  for (int i = 1; i < argc; ++i) args.push_back(argv[i]);
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  return !benchmark::ReportUnrecognizedArguments(n, args.data());
}

// One timed call per repetition, wall time (the work is OpenMP-parallel), arguments named `arg`.
inline benchmark::internal::Benchmark* OneCallPerRepetition(benchmark::internal::Benchmark* b,
                                                            const char* arg,
                                                            const std::vector<int>& values) {
  b->ArgName(arg)->Iterations(1)->UseRealTime()->Unit(benchmark::kMillisecond);
  for (int v : values) b->Arg(v);
  return b;
}

// Prints as the console reporter does and keeps, per case ("name/arg:value"), every repetition's
// counters and its wall time ("seconds").
class Collector : public benchmark::ConsoleReporter {
 public:
  Collector() : ConsoleReporter(::isatty(STDOUT_FILENO) ? OO_ColorTabular : OO_Tabular) {}
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.run_type != Run::RT_Iteration || run.error_occurred) continue;
      auto& values = values_[run.run_name.function_name + "/" + run.run_name.args];
      for (const auto& [counter, value] : run.counters) values[counter].push_back(value.value);
      values["seconds"].push_back(run.real_accumulated_time / static_cast<double>(run.iterations));
    }
    ConsoleReporter::ReportRuns(runs);
  }
  // NaN when the case did not run (e.g. filtered out).
  double Median(const std::string& name, const std::string& counter) const {
    std::vector<double> v = Values(name, counter);
    std::sort(v.begin(), v.end());
    if (v.empty()) return NAN;
    return v.size() % 2 ? v[v.size() / 2] : (v[v.size() / 2 - 1] + v[v.size() / 2]) / 2;
  }
  double Max(const std::string& name, const std::string& counter) const {
    const std::vector<double> v = Values(name, counter);
    return v.empty() ? std::numeric_limits<double>::quiet_NaN()
                     : *std::max_element(v.begin(), v.end());
  }

 private:
  std::vector<double> Values(const std::string& name, const std::string& counter) const {
    const auto it = values_.find(name);
    if (it == values_.end()) return {};
    const auto c = it->second.find(counter);
    return c == it->second.end() ? std::vector<double>{} : c->second;
  }
  std::map<std::string, std::map<std::string, std::vector<double>>> values_;
};

}  // namespace uavsec::bench

#endif  // UAVSEC_BENCH_BENCH_SUPPORT_H_
