// Planning benchmark (not a test): plans every algorithm for T in {40, 60, ..., 160} s at LIL -80
// and -70 dBm (56 designs) and reports wall time, iteration counts, time per slot and time per
// BCD iteration (to check that planning time per iteration grows no faster than linearly in N).
//   build/bench/plan_bench [--threads K]
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>

#include "uavsec/plan/planner.h"

int main(int argc, char** argv) {
  using namespace uavsec;
  int threads = 1;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--threads") == 0) threads = std::atoi(argv[i + 1]);
  }
  std::printf("%-6s %5s %6s %4s %11s %5s %6s %6s %6s %8s %10s %12s\n", "alg", "LIL", "T_s", "N",
              "EE_bit/J", "bcd", "jamSCA", "dinkel", "ceres", "wall_s", "ms/slot", "ms/slot/it");
  double total_s = 0.0, pt160_s = 0.0;
  const auto start = std::chrono::steady_clock::now();
  for (double lil : {-80.0, -70.0}) {
    for (double t = 40; t <= 160; t += 20) {
      const Scenario s = MakeScenario({{"t_s", t}, {"sigma_rsi2_dbm", lil}});
      for (Algorithm a : AllAlgorithms()) {
        PlannerOptions options;
        options.threads = threads;
        const PlanResult r = Plan(s, a, options);
        const PlanSummary& m = r.summary;
        const double per_slot_ms = 1e3 * m.solve_time_s / s.num_slots;
        std::printf("%-6s %5.0f %6.0f %4d %11.2f %5d %6d %6d %6d %8.3f %10.4f %12.5f\n",
                    AlgorithmName(a).c_str(), lil, t, s.num_slots, m.ee_history_bits_per_j.back(),
                    m.iterations, m.jamming_sca_iterations, m.dinkelbach_iterations,
                    m.ceres_iterations, m.solve_time_s, per_slot_ms,
                    per_slot_ms / std::max(1, m.iterations));
        if (a == Algorithm::kPowerAndTrajectory && t == 160 && lil == -80) pt160_s = m.solve_time_s;
      }
    }
  }
  total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "\nthreads %d: all 56 designs in %.2f s (target < 60 s); P&T at T = 160 s, LIL -80 dBm: "
      "%.2f s (target < 2 s)\n",
      threads, total_s, pt160_s);
  return 0;
}
