#include <cstdio>

#include "uavsec/model/energy.h"
#include "uavsec/plan/planner.h"
using namespace uavsec;
int main(int argc, char** argv) {
  double t = argc > 1 ? atof(argv[1]) : 100;
  double lil = argc > 2 ? atof(argv[2]) : -80;
  for (Algorithm a : AllAlgorithms()) {
    Scenario s = MakeScenario({{"t_s", t}, {"sigma_rsi2_dbm", lil}});
    PlannerOptions o;
    o.threads = 2;
    PlanResult r = Plan(s, a, o);
    DesignMetrics m = ComputeMetrics(s, r.design);
    printf("jam=%d ", r.summary.jamming_sca_iterations);
    printf(
        "%-6s T=%g EE=%.1f exact=%.1f E=%.0f it=%d conv=%d start=%s dink=%d stages=%d ceres=%d "
        "t=%.2fs minv=%.2f viol='%s'\n",
        AlgorithmName(a).c_str(), t, m.ee_bound_bits_per_j, m.ee_exact_bits_per_j, m.energy_j_total,
        r.summary.iterations, r.summary.converged, r.summary.start.c_str(),
        r.summary.dinkelbach_iterations, r.summary.penalty_stages, r.summary.ceres_iterations,
        r.summary.solve_time_s, m.speed_mps.minCoeff(), FeasibilityViolation(s, r.design).c_str());
  }
}
