// Monte Carlo sampler benchmark (Google Benchmark; not a test). Side by side, in one run:
//  - the naive baseline: std::mt19937_64 + std::exponential_distribution + std::log2 per sample;
//  - the production kernel (batched Philox4x32-10 + vectorized logs), double and float, compiled
//    for each instruction set this CPU has (the best one is what `evaluate` runs by default);
//  - the truth-model kernel (sample/truth_kernel.h, vectorized like the Rayleigh kernel) on the
//    paper's models and on Rician / Nakagami ones, each against a naive sampler of the same model
//    (std::mt19937_64 + std::normal_distribution for Rician, std::gamma_distribution for
//    Nakagami, std::exponential_distribution for Rayleigh, std::log2), on one thread;
//  - a whole evaluation of an N = 320 design at 1e6 samples per slot;
//  - an evaluation under an uncertain E (truth_eve_radius_m = 50, 100 positions) beside the same
//    evaluation with E known, and the exact EE per position of E under each model of E's links;
// on 1 and 2 threads, in samples per second (one sample = one X and one Z draw and both rates).
// Every case is repeated and the repetitions of all cases are interleaved in random order, so a
// burst of load from a neighbour on a shared machine spreads over all of them instead of landing
// on one; the ratios at the end are of medians (and of the best repetitions).
//   build/bench/sample_bench [--benchmark_repetitions=N] [other Google Benchmark flags]
// (a summary line of a case filtered out with --benchmark_filter shows nan)
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <variant>
#include <vector>

#include "bench_support.h"
#include "uavsec/plan/planner.h"
#include "uavsec/sample/evaluate.h"
#include "uavsec/sample/eve_positions.h"
#include "uavsec/sample/truth_kernel.h"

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

// The truth kernel on the same slot: `values` picks the models (empty: the paper's models, drawn
// by the truth kernel instead of the Rayleigh one).
constexpr std::int64_t kTruthSamples = 1 << 24;
constexpr std::int64_t kNaiveTruthSamples = 1 << 22;

TruthSlotSampler TypicalTruthSlot(const uavsec::TruthValues& values) {
  const Scenario s = MakeScenario({});
  return MakeTruthSlotSampler(MakeSlotLink(s, {0, 0}, s.source_power_avg_w, s.jam_power_avg_w),
                              MakeTruth(values, s));
}

void TruthKernel(benchmark::State& state, const uavsec::TruthValues& values) {
  const TruthSlotSampler p = TypicalTruthSlot(values);
  for (auto _ : state) {
    double total = 0.0;
    for (std::int64_t c = 0; c < kTruthSamples / kChunkSamples; ++c) {
      const RateMoments m = SampleSlotTruth(
          p, SampleStream{1, 0, 0}, static_cast<std::uint64_t>(c * kChunkSamples), kChunkSamples);
      total += m.sum_u + m.sum_e;
    }
    benchmark::DoNotOptimize(total);
  }
  state.SetItemsProcessed(state.iterations() * kTruthSamples);
}

// One link's gain drawn the textbook way: LoS 1; Rayleigh Exp(1); Rician
// |sqrt(k/(k+1)) + N(0, 1/(2(k+1))) + i N(0, 1/(2(k+1)))|^2; Nakagami Gamma(m, 1/m).
class NaiveGain {
 public:
  explicit NaiveGain(const fading::Model& model) {
    if (std::holds_alternative<fading::Rayleigh>(model)) {
      kind_ = Kind::kRayleigh;
    } else if (const auto* r = std::get_if<fading::Rician>(&model); r && std::isfinite(r->k)) {
      kind_ = Kind::kRician;
      los_ = std::sqrt(r->k / (r->k + 1.0));
      normal_ = std::normal_distribution<double>(0.0, std::sqrt(0.5 / (r->k + 1.0)));
    } else if (const auto* n = std::get_if<fading::Nakagami>(&model)) {
      kind_ = Kind::kNakagami;
      gamma_ = std::gamma_distribution<double>(n->m, 1.0 / n->m);
    }
  }
  double operator()(std::mt19937_64& rng) {
    switch (kind_) {
      case Kind::kRayleigh:
        return exponential_(rng);
      case Kind::kRician: {
        const double in_phase = los_ + normal_(rng), quadrature = normal_(rng);
        return in_phase * in_phase + quadrature * quadrature;
      }
      case Kind::kNakagami:
        return gamma_(rng);
      case Kind::kLos:
        break;
    }
    return 1.0;
  }

 private:
  enum class Kind { kLos, kRayleigh, kRician, kNakagami } kind_ = Kind::kLos;
  double los_ = 0.0;
  std::exponential_distribution<double> exponential_{1.0};
  std::normal_distribution<double> normal_;
  std::gamma_distribution<double> gamma_;
};

// The naive sampler of the same truth model and slot as TruthKernel: both rates per sample.
void NaiveTruth(benchmark::State& state, const uavsec::TruthValues& values) {
  const TruthSlotSampler p = TypicalTruthSlot(values);
  for (auto _ : state) {
    std::mt19937_64 rng(1234);
    NaiveGain g_su(p.source_uav), x(p.rsi), g_ue(p.uav_eve), z(p.source_eve);
    double total = 0.0;
    for (std::int64_t i = 0; i < kNaiveTruthSamples; ++i) {
      const double ru = std::log2(1.0 + p.a * g_su(rng) / (p.b * x(rng) + p.c));
      const double re = std::log2(1.0 + p.s * z(rng) / (p.j * g_ue(rng) + p.c));
      total += ru + re;
    }
    benchmark::DoNotOptimize(total);
  }
  state.SetItemsProcessed(state.iterations() * kNaiveTruthSamples);
}

const std::vector<std::pair<std::string, uavsec::TruthValues>>& TruthCases() {
  static const std::vector<std::pair<std::string, uavsec::TruthValues>> cases = {
      {"truth/paper_models", {}},
      {"truth/su_rician_10db", {{"truth_su_k_db", 10.0}}},
      {"truth/se_nakagami_2", {{"truth_se_m", 2.0}}},
      {"truth/se_nakagami_1.5", {{"truth_se_m", 1.5}}},
      {"truth/rsi_rician_3db", {{"truth_rsi_k_db", 3.0}}},
      {"truth/all_four_fading",
       {{"truth_su_k_db", 10.0},
        {"truth_ue_k_db", 10.0},
        {"truth_se_m", 2.5},
        {"truth_rsi_k_db", 3.0}}},
  };
  return cases;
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

// An uncertain E beside a known one (issue 28), side by side on the same design and sample
// count: the evaluation without a radius, and under truth_eve_radius_m = 50 with 100 positions
// (E's links otherwise the paper's: exact EEs by closed forms, one audited position).
const Scenario& EveScenario() {
  static const Scenario s = MakeScenario({{"t_s", 160.0}});
  return s;
}
const Design& EveDesign() {
  static const Design d = [] {
    PlannerOptions o;
    o.threads = 2;
    return Plan(EveScenario(), Algorithm::kNoPowerControl, o).design;
  }();
  return d;
}
constexpr std::int64_t kEveSamples = 65'536;

void EvaluateEve(benchmark::State& state, const uavsec::TruthValues& values) {
  const Scenario& s = EveScenario();
  const Design& d = EveDesign();
  EvaluationOptions o;
  o.samples_per_slot = kEveSamples;
  o.threads = static_cast<int>(state.range(0));
  const Truth truth = MakeTruth(values, s);
  for (auto _ : state) benchmark::DoNotOptimize(Evaluate(s, d, o, truth).ee_ergodic_bits_per_j);
  state.SetItemsProcessed(state.iterations() * d.NumSlots() * o.samples_per_slot);
}

// The exact EE at kExactPositions positions of E (ExactEveEe, one thread): the cost per position
// under the paper's E links (closed forms) and under fading truth models of E's links
// (quadrature).
constexpr int kExactPositions = 200;
void ExactPositions(benchmark::State& state, const uavsec::TruthValues& values) {
  const Scenario& s = EveScenario();
  const Design& d = EveDesign();
  const Truth truth = MakeTruth(values, s);
  std::vector<Eigen::Vector2d> positions;
  for (int w = 0; w < kExactPositions; ++w) {
    positions.push_back(DrawEvePosition(truth, s.eve_m, 1, 0, w));
  }
  const ExactEveEe exact(s, d, truth, std::vector<double>(d.NumSlots(), 1.0), 1.0, 1.0);
  std::vector<double> ee;
  for (auto _ : state) {
    ee = exact.At(positions, 1);
    benchmark::DoNotOptimize(ee.front());
  }
  state.SetItemsProcessed(state.iterations() * kExactPositions);
  // The dense search's cost, in positions (outside the timing).
  state.counters["search_positions"] =
      FindWorstEvePosition(exact, s.eve_m, truth.eve_radius_m, positions, ee, 1)
          .positions_evaluated;
}

const std::vector<std::pair<std::string, uavsec::TruthValues>>& EveCases() {
  static const std::vector<std::pair<std::string, uavsec::TruthValues>> cases = {
      {"paper_links", {{"truth_eve_radius_m", 50.0}}},
      {"se_nakagami_2", {{"truth_eve_radius_m", 50.0}, {"truth_se_m", 2.0}}},
      {"se_rician_10db", {{"truth_eve_radius_m", 50.0}, {"truth_se_k_db", 10.0}}},
      {"ue_rician_10db", {{"truth_eve_radius_m", 50.0}, {"truth_ue_k_db", 10.0}}},
  };
  return cases;
}

std::string KernelName(Isa isa, Precision precision) {
  return std::string("kernel/") + IsaName(isa) +
         (precision == Precision::kDouble ? "/double" : "/float");
}

}  // namespace

int main(int argc, char** argv) {
  if (!bench::InitializeBenchmarks(argc, argv, 5)) return 2;
  bench::OneCallPerRepetition(benchmark::RegisterBenchmark("naive", Naive), "threads", {1, 2});
  for (Isa isa : SupportedIsas()) {
    for (Precision precision : {Precision::kDouble, Precision::kFloat}) {
      // The default build also on two threads.
      bench::OneCallPerRepetition(
          benchmark::RegisterBenchmark(KernelName(isa, precision).c_str(), Kernel, isa, precision),
          "threads", isa == BestIsa() ? std::vector<int>{1, 2} : std::vector<int>{1});
    }
  }
  for (const auto& [name, values] : TruthCases()) {
    bench::OneCallPerRepetition(benchmark::RegisterBenchmark(name.c_str(), TruthKernel, values),
                                "threads", {1});
    bench::OneCallPerRepetition(
        benchmark::RegisterBenchmark(("naive_" + name).c_str(), NaiveTruth, values), "threads",
        {1});
  }
  bench::OneCallPerRepetition(benchmark::RegisterBenchmark("evaluate_n320_1e6", EvaluateDesign),
                              "threads", {1, 2});
  bench::OneCallPerRepetition(
      benchmark::RegisterBenchmark("evaluate_eve_known", EvaluateEve, uavsec::TruthValues{}),
      "threads", {2});
  bench::OneCallPerRepetition(
      benchmark::RegisterBenchmark("evaluate_eve_radius50_p100", EvaluateEve,
                                   uavsec::TruthValues{{"truth_eve_radius_m", 50.0}}),
      "threads", {2});
  for (const auto& [name, values] : EveCases()) {
    bench::OneCallPerRepetition(
        benchmark::RegisterBenchmark(("exact_positions/" + name).c_str(), ExactPositions, values),
        "threads", {1});
  }

  bench::Collector collector;
  benchmark::RunSpecifiedBenchmarks(&collector);
  auto rate = [&](const std::string& name) { return collector.Median(name, "items_per_second"); };

  const std::string best = KernelName(BestIsa(), Precision::kDouble);
  const double naive1 = rate("naive/threads:1");
  std::printf("\nsamples/s, median of repetitions (one sample = X and Z drawn, both rates)\n");
  std::printf("%-26s %8s %12s %10s\n", "sampler", "threads", "samples/s", "vs naive");
  std::printf("%-26s %8d %12.3e %9.2fx\n", "naive", 1, naive1, 1.0);
  for (Isa isa : SupportedIsas()) {
    for (Precision precision : {Precision::kDouble, Precision::kFloat}) {
      const std::string name = KernelName(isa, precision);
      for (int threads : {1, 2}) {
        const double r = rate(name + "/threads:" + std::to_string(threads));
        if (std::isnan(r)) continue;
        std::printf("%-26s %8d %12.3e %9.2fx\n", name.c_str(), threads, r, r / naive1);
      }
    }
  }
  std::printf("\ntruth kernel against a naive sampler of the same model, one thread\n");
  std::printf("%-26s %12s %12s %10s %s\n", "model", "kernel/s", "naive/s", "ratio",
              "(kernel vs Rayleigh kernel)");
  for (const auto& [name, values] : TruthCases()) {
    const double r = rate(name + "/threads:1"), naive = rate("naive_" + name + "/threads:1");
    if (std::isnan(r)) continue;
    std::printf("%-26s %12.3e %12.3e %9.2fx  (%.3fx %s)\n", name.c_str(), r, naive, r / naive,
                r / rate(best + "/threads:1"), best.c_str());
  }
  std::printf("(target >= 4x for every fading model)\n");
  std::printf("\n%s over naive, one thread: %.2fx (target >= 5x)\n", best.c_str(),
              rate(best + "/threads:1") / naive1);
  std::printf("%s scaling 1 -> 2 threads: %.2fx median, %.2fx best (target >= 1.85x)\n",
              best.c_str(), rate(best + "/threads:2") / rate(best + "/threads:1"),
              collector.Max(best + "/threads:2", "items_per_second") /
                  collector.Max(best + "/threads:1", "items_per_second"));
  std::printf("naive scaling 1 -> 2 threads: %.2fx median\n", rate("naive/threads:2") / naive1);
  std::printf(
      "evaluation N = 320 x 1e6 samples/slot: %.3f s on 1 thread, %.3f s on 2 "
      "(target < 1.5 s on 2)\n",
      collector.Median("evaluate_n320_1e6/threads:1", "seconds"),
      collector.Median("evaluate_n320_1e6/threads:2", "seconds"));
  const double known_s = collector.Median("evaluate_eve_known/threads:2", "seconds");
  std::printf(
      "uncertain E (radius 50 m, 100 positions, exact) over known E, N = %d x %lld samples/slot, "
      "2 threads: %.3f s / %.3f s = %.2fx (target <= 2x)\n",
      EveDesign().NumSlots(), static_cast<long long>(kEveSamples),
      collector.Median("evaluate_eve_radius50_p100/threads:2", "seconds"), known_s,
      collector.Median("evaluate_eve_radius50_p100/threads:2", "seconds") / known_s);
  std::printf("exact EE per position of E, N = %d slots, one thread:\n", EveDesign().NumSlots());
  for (const auto& [name, values] : EveCases()) {
    const double per_position =
        collector.Median("exact_positions/" + name + "/threads:1", "seconds") / kExactPositions;
    const double search =
        collector.Median("exact_positions/" + name + "/threads:1", "search_positions");
    std::printf(
        "  %-16s %10.4f ms per position (%.3f us per slot); the dense search of the disc: "
        "%.0f positions, %.3f s\n",
        name.c_str(), 1e3 * per_position, 1e6 * per_position / EveDesign().NumSlots(), search,
        search * per_position);
  }
  benchmark::Shutdown();
  return 0;
}
