// Planning benchmark (Google Benchmark; not a test). In one run, side by side:
//  - grid: every algorithm for T in {40, 60, ..., 160} s at LIL -80 and -70 dBm (56 designs, the
//    paper campaign's), each design planned alone (P&T re-plans its three benchmark starts);
//  - grid_planned_once: the same designs as a campaign plans them, a point at a time with
//    PlanEach (P&T starts from the point's benchmark designs);
//  - grid_alone_scalar: the same designs planned as campaigns did when issue 13 was filed, each
//    alone and the jamming block one slot at a time (vectorize_jamming = false), the same bits;
//    a conservative stand-in for that code (06af7bd), which also lacked 813b697's hoisting;
//  - pt_t160: P&T at T = 160 s, LIL -80 dBm (N = 320 slots); pt_t160_amax5 the same with the
//    acceleration limit a_max_mps2 = 5 (target: within 2x of pt_t160);
//  - trajectory_block, trajectory_block_amax5, jamming_block: one trajectory / jamming block for
//    N = 120 ... 320 slots (the second with a_max_mps2 = 5),
//    with the time per slot per inner iteration, to check that planning time per iteration grows
//    no faster than linearly in N (and, for the trajectory blocks, a fit of it to the numbers of
//    Ceres iterations and solves);
// on 1 and 2 planner threads, repetitions interleaved in random order, medians at the end.
//   build/bench/plan_bench [--designs] [Google Benchmark flags]
// --designs first prints one line per design of the grid (EE, iteration counts, wall time).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "bench_support.h"
#include "uavsec/plan/planner.h"
#include "uavsec/plan/power.h"
#include "uavsec/plan/trajectory.h"

namespace {

using namespace uavsec;

std::vector<Scenario> GridScenarios() {
  std::vector<Scenario> out;
  for (double lil : {-80.0, -70.0}) {
    for (double t = 40; t <= 160; t += 20) {
      out.push_back(MakeScenario({{"t_s", t}, {"sigma_rsi2_dbm", lil}}));
    }
  }
  return out;
}

PlanResult PlanWith(const Scenario& s, Algorithm a, int threads) {
  PlannerOptions options;
  options.threads = threads;
  return Plan(s, a, options);
}

void Grid(benchmark::State& state) {
  static const std::vector<Scenario> grid = GridScenarios();
  const int threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    for (const Scenario& s : grid) {
      for (Algorithm a : DefaultCampaignAlgorithms()) {
        benchmark::DoNotOptimize(PlanWith(s, a, threads).summary.iterations);
      }
    }
  }
}

void GridAloneScalar(benchmark::State& state) {
  static const std::vector<Scenario> grid = GridScenarios();
  PlannerOptions options;
  options.threads = static_cast<int>(state.range(0));
  options.vectorize_jamming = false;
  for (auto _ : state) {
    for (const Scenario& s : grid) {
      for (Algorithm a : DefaultCampaignAlgorithms()) {
        benchmark::DoNotOptimize(Plan(s, a, options).summary.iterations);
      }
    }
  }
}

void GridPlannedOnce(benchmark::State& state) {
  static const std::vector<Scenario> grid = GridScenarios();
  PlannerOptions options;
  options.threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    for (const Scenario& s : grid) {
      benchmark::DoNotOptimize(PlanEach(s, DefaultCampaignAlgorithms(), options).size());
    }
  }
}

void PowerAndTrajectoryT160(benchmark::State& state) {
  static const Scenario s = MakeScenario({{"t_s", 160.0}});
  const int threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        PlanWith(s, Algorithm::kPowerAndTrajectory, threads).summary.iterations);
  }
}

void PowerAndTrajectoryT160Limited(benchmark::State& state) {
  static const Scenario s = MakeScenario({{"t_s", 160.0}, {"a_max_mps2", 5.0}});
  const int threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        PlanWith(s, Algorithm::kPowerAndTrajectory, threads).summary.iterations);
  }
}

// The two iterative blocks of a BCD iteration, timed alone for N slots of the default 0.5 s
// (T = N / 2 s) from the straight line with mean powers. Each inner iteration (a Ceres iteration
// of the trajectory block, an SCA step of the jamming block) is a pass over all slots, so the
// time per slot per inner iteration is flat in N when planning is linear in N. (Whole plans are
// not used for this: the number of iterations, and P&T's starts from every benchmark, vary.)
struct BlockInput {
  Scenario s;
  Trajectory q;
  Eigen::VectorXd p_s_w, p_u_w;
};
BlockInput MakeBlockInput(int n, double a_max_mps2 = 0.0) {
  BlockInput in{MakeScenario({{"t_s", 0.5 * n}, {"a_max_mps2", a_max_mps2}}), {}, {}, {}};
  in.q = StraightLine(in.s);
  in.p_s_w = Eigen::VectorXd::Constant(n, in.s.source_power_avg_w);
  in.p_u_w = Eigen::VectorXd::Constant(n, in.s.jam_power_avg_w);
  return in;
}

// Seconds per slot per inner iteration, as a Google Benchmark counter: the time of the timed
// loop divided by (loop iterations x slots x inner iterations per call).
benchmark::Counter PerSlotIteration(int slots, int inner_iterations) {
  return benchmark::Counter(
      static_cast<double>(slots) * std::max(1, inner_iterations),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void TrajectoryBlock(benchmark::State& state, double a_max_mps2) {
  const BlockInput in = MakeBlockInput(static_cast<int>(state.range(0)), a_max_mps2);
  TrajectorySummary summary;
  for (auto _ : state) {
    summary = {};
    benchmark::DoNotOptimize(
        OptimizeTrajectory(in.s, in.q, in.p_s_w, in.p_u_w, TrajectoryOptions{}, &summary));
  }
  state.counters["ceres_iterations"] = summary.ceres_iterations;
  state.counters["ceres_solves"] = summary.penalty_stages;  // one Ceres solve per stage
  state.counters["s_per_slot_iteration"] =
      PerSlotIteration(in.s.num_slots, summary.ceres_iterations);
}

void JammingBlock(benchmark::State& state) {
  const BlockInput in = MakeBlockInput(static_cast<int>(state.range(0)));
  const SlotGains gains = ComputeSlotGains(in.s, in.q);
  JammingSummary summary;
  for (auto _ : state) {
    summary = {};
    benchmark::DoNotOptimize(OptimizeJammingPower(in.s, gains, in.p_s_w, in.p_u_w, &summary));
  }
  state.counters["sca_steps"] = summary.sca_iterations;
  state.counters["s_per_slot_iteration"] = PerSlotIteration(in.s.num_slots, summary.sca_iterations);
}

void PrintDesigns(int threads) {
  std::printf("%-6s %5s %6s %4s %11s %5s %6s %6s %6s %8s\n", "alg", "LIL", "T_s", "N", "EE_bit/J",
              "bcd", "jamSCA", "dinkel", "ceres", "wall_s");
  for (const Scenario& s : GridScenarios()) {
    for (Algorithm a : DefaultCampaignAlgorithms()) {
      const PlanSummary m = PlanWith(s, a, threads).summary;
      std::printf("%-6s %5.0f %6.0f %4d %11.2f %5d %6d %6d %6d %8.3f\n", AlgorithmName(a).c_str(),
                  s.values.at("sigma_rsi2_dbm"), s.duration_s, s.num_slots,
                  m.ee_history_bits_per_j.back(), m.iterations, m.jamming_sca_iterations,
                  m.dinkelbach_iterations, m.ceres_iterations, m.solve_time_s);
    }
  }
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args;
  bool designs = false;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--designs") == 0) {
      designs = true;
    } else {
      args.push_back(argv[i]);
    }
  }
  if (!bench::InitializeBenchmarks(static_cast<int>(args.size()), args.data(), 3)) return 2;
  if (designs) PrintDesigns(2);

  bench::OneCallPerRepetition(benchmark::RegisterBenchmark("grid", Grid), "threads", {1, 2});
  bench::OneCallPerRepetition(benchmark::RegisterBenchmark("grid_planned_once", GridPlannedOnce),
                              "threads", {1, 2});
  bench::OneCallPerRepetition(benchmark::RegisterBenchmark("grid_alone_scalar", GridAloneScalar),
                              "threads", {1, 2});
  bench::OneCallPerRepetition(benchmark::RegisterBenchmark("pt_t160", PowerAndTrajectoryT160),
                              "threads", {1, 2});
  bench::OneCallPerRepetition(
      benchmark::RegisterBenchmark("pt_t160_amax5", PowerAndTrajectoryT160Limited), "threads",
      {1, 2});
  const std::vector<int> slots = {120, 160, 200, 240, 280, 320};
  for (auto* b : {benchmark::RegisterBenchmark("trajectory_block", TrajectoryBlock, 0.0),
                  benchmark::RegisterBenchmark("trajectory_block_amax5", TrajectoryBlock, 5.0),
                  benchmark::RegisterBenchmark("jamming_block", JammingBlock)}) {
    b->ArgName("N")->UseRealTime()->Unit(benchmark::kMicrosecond);
    for (int n : slots) b->Arg(n);
  }

  bench::Collector collector;
  benchmark::RunSpecifiedBenchmarks(&collector);

  std::printf("\nmedians of repetitions\n");
  std::printf("all 56 designs of the grid: %.2f s on 1 thread, %.2f s on 2 (target < 60 s)\n",
              collector.Median("grid/threads:1", "seconds"),
              collector.Median("grid/threads:2", "seconds"));
  for (int threads : {1, 2}) {
    const std::string suffix = "/threads:" + std::to_string(threads);
    const double alone = collector.Median("grid" + suffix, "seconds");
    const double once = collector.Median("grid_planned_once" + suffix, "seconds");
    const double before = collector.Median("grid_alone_scalar" + suffix, "seconds");
    std::printf(
        "the same 56 designs planned once per point: %.2f s on %d thread(s), %.0f%% less than "
        "each alone, %.0f%% less than each alone with the jamming block a slot at a time, as "
        "when issue 13 was filed (%.2f s; target >= 30%%)\n",
        once, threads, 100.0 * (1.0 - once / alone), 100.0 * (1.0 - once / before), before);
  }
  std::printf("P&T at T = 160 s, LIL -80 dBm: %.2f s on 1 thread, %.2f s on 2 (target < 2 s)\n",
              collector.Median("pt_t160/threads:1", "seconds"),
              collector.Median("pt_t160/threads:2", "seconds"));
  for (int threads : {1, 2}) {
    const std::string suffix = "/threads:" + std::to_string(threads);
    const double free = collector.Median("pt_t160" + suffix, "seconds");
    const double limited = collector.Median("pt_t160_amax5" + suffix, "seconds");
    std::printf(
        "P&T at T = 160 s with a_max_mps2 = 5: %.2f s on %d thread(s), %.2fx the time without "
        "the limit (target <= 2x)\n",
        limited, threads, limited / free);
  }
  for (const char* block : {"trajectory_block", "trajectory_block_amax5", "jamming_block"}) {
    std::printf("%s, time per slot per inner iteration:", block);
    double lo = 1e300, hi = 0;
    int measured = 0;
    for (int n : slots) {
      const double per = 1e6 * collector.Median(std::string(block) + "/N:" + std::to_string(n),
                                                "s_per_slot_iteration");
      if (std::isfinite(per)) lo = std::min(lo, per), hi = std::max(hi, per), ++measured;
      std::printf(" N = %d: %.3f us;", n, per);
    }
    if (measured == static_cast<int>(slots.size())) {
      std::printf(" max / min %.2f (1 = linear in N)\n", hi / lo);
    } else {
      std::printf(" max / min not given (%d of %zu N measured)\n", measured, slots.size());
    }
  }
  // The block's iteration and solve counts vary with N (T = N/2 is a different flight), and a
  // Ceres solve has a setup cost of its own, so the ratio above mixes both. Fitting each block's
  // time per slot as a x (iterations) + b x (solves) over N separates them: when planning is
  // linear in N, a and b are constants and the fit leaves small residuals.
  for (const char* block : {"trajectory_block", "trajectory_block_amax5"}) {
    double sxx = 0, sxz = 0, szz = 0, sxy = 0, szy = 0;
    std::vector<double> x, z, y;
    for (int n : slots) {
      const std::string name = std::string(block) + "/N:" + std::to_string(n);
      x.push_back(collector.Median(name, "ceres_iterations"));
      z.push_back(collector.Median(name, "ceres_solves"));
      y.push_back(collector.Median(name, "seconds") / n);
      sxx += x.back() * x.back(), sxz += x.back() * z.back(), szz += z.back() * z.back();
      sxy += x.back() * y.back(), szy += z.back() * y.back();
    }
    const double det = sxx * szz - sxz * sxz;
    const double a = (sxy * szz - szy * sxz) / det, b = (szy * sxx - sxy * sxz) / det;
    if (!std::isfinite(a) || !std::isfinite(b)) {  // a case filtered out (NaN), or no fit
      std::printf(
          "%s, fit to Ceres iterations and solves: not given (not every N measured, or "
          "the counts do not separate the two)\n",
          block);
      continue;
    }
    double worst = 0;
    for (size_t i = 0; i < y.size(); ++i) {
      worst = std::max(worst, std::abs(a * x[i] + b * z[i] - y[i]) / y[i]);
    }
    // A negative cost is noise (a disturbed repetition, or counts that barely vary with N).
    std::printf(
        "%s, time per slot = a x Ceres iterations + b x Ceres solves: a = %.3f us, b = %.3f us; "
        "largest residual over N %.1f%% (small = linear in N)%s\n",
        block, 1e6 * a, 1e6 * b, 100 * worst,
        a < 0 || b < 0 ? "; a negative cost: the timings are too noisy for this fit" : "");
  }
  benchmark::Shutdown();
  return 0;
}
