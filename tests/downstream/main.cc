// Plans a short scenario and evaluates the design through the installed uavsec package only.
// Exit 0 when the design is feasible, its bound EE (9) does not exceed the closed-form exact EE
// (the bound is a lower bound), and the Monte Carlo EE agrees with the exact one within five
// standard errors; 1 otherwise.

#include <cmath>
#include <cstdio>
#include <exception>

#include "uavsec/model/feasibility.h"
#include "uavsec/model/scenario.h"
#include "uavsec/plan/planner.h"
#include "uavsec/sample/evaluate.h"
#include "uavsec/version.h"

namespace {

bool PlanAndEvaluate() {
  // T = 50 s: just above the shortest flight time of the built-in scenario (40 s).
  const uavsec::Scenario scenario = uavsec::MakeScenario({{"t_s", 50.0}});
  const uavsec::PlanResult plan =
      uavsec::Plan(scenario, uavsec::ParseAlgorithm("NJ/T"), uavsec::PlannerOptions{});
  const bool feasible = uavsec::CheckFeasibility(scenario, plan.design).Feasible();

  uavsec::EvaluationOptions options;
  options.samples_per_slot = 16384;
  options.flights = 100;
  const uavsec::Evaluation ev = uavsec::Evaluate(scenario, plan.design, options);
  const double z = (ev.ee_ergodic_bits_per_j - ev.ee_exact_bits_per_j) / ev.ee_ergodic_stderr;
  const bool bound_below_exact = ev.ee_bound_bits_per_j <= ev.ee_exact_bits_per_j;

  std::printf("uavsec %s (%s): feasible %d, EE bound %.6g, exact %.6g, MC %.6g +- %.3g (z %.2f)\n",
              uavsec::kVersion, uavsec::kGitCommit, feasible, ev.ee_bound_bits_per_j,
              ev.ee_exact_bits_per_j, ev.ee_ergodic_bits_per_j, ev.ee_ergodic_stderr, z);
  return feasible && bound_below_exact && std::isfinite(z) && std::abs(z) < 5.0;
}

}  // namespace

int main() {
  try {
    return PlanAndEvaluate() ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
