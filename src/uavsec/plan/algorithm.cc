#include "uavsec/plan/algorithm.h"

#include <algorithm>
#include <stdexcept>

#include "uavsec/error.h"
#include "uavsec/plan/planner.h"

namespace uavsec {

const std::vector<AlgorithmInfo>& Algorithms() {
  using A = Algorithm;
  static const std::vector<AlgorithmInfo> registry = {
      {.id = A::kPowerAndTrajectory,
       .name = "P&T",
       .description =
           "BCD over source power, jamming power and trajectory (the paper's Algorithm 1)",
       .source_power_block = true,
       .jamming_block = true,
       .trajectory_block = true,
       .plan = PlanFromPowerAndTrajectoryStarts,
       // Every benchmark design is feasible for P&T and BCD never lowers the objective, so
       // starting from them makes P&T at least as good as each benchmark.
       .starts_from = {A::kNoJamming, A::kNoPowerControl, A::kPowerBestEffort},
       .role = ComparisonRole::kReference,
       .compared_with = {A::kNoJamming, A::kNoPowerControl, A::kPowerBestEffort},
       .compared_with_imported = true,
       .in_default_campaign = true,
       .planning_ms_per_slot = 1.8},
      {.id = A::kNoJamming,
       .name = "NJ/T",
       .description = "P&T without jamming (p_U = 0)",
       .source_power_block = true,
       .trajectory_block = true,
       .jams = false,
       .plan = PlanFromMeanPowerStarts,
       .in_default_campaign = true,
       .planning_ms_per_slot = 0.8},
      {.id = A::kNoPowerControl,
       .name = "NP/T",
       .description = "mean powers, trajectory only",
       .trajectory_block = true,
       .plan = PlanFromMeanPowerStarts,
       .in_default_campaign = true,
       .planning_ms_per_slot = 0.8},
      {.id = A::kPowerBestEffort,
       .name = "P/BET",
       .description = "best-effort trajectory, then powers by (10) and (14)",
       .source_power_block = true,
       .jamming_block = true,
       .plan = PlanFromBestEffortPath,
       // A fixed heuristic path: its powers are planned for the nominal E (the design file
       // still states what they guarantee over the disc), and it stays P&T's start.
       .eve_uncertainty = EveUncertaintyHandling::kNominal,
       .in_default_campaign = true,
       .planning_ms_per_slot = 0.1},
      // Its blocks are RefineExact's, on the exact ergodic EE instead of the bound EE (9).
      {.id = A::kPowerAndTrajectoryExact,
       .name = "P&T-exact",
       .description = "from the P&T design, BCD on the exact ergodic EE",
       .source_power_block = true,
       .jamming_block = true,
       .trajectory_block = true,
       .plan = RefineExactly,
       .starts_from = {A::kPowerAndTrajectory},
       // The exact ergodic EE of a known E: no worst case over a disc is defined for it.
       .eve_uncertainty = EveUncertaintyHandling::kRefused,
       .role = ComparisonRole::kReference,
       .compared_with = {A::kPowerAndTrajectory},
       .planning_ms_per_slot = 2.0},
  };
  return registry;
}

const AlgorithmInfo& Info(Algorithm a) {
  for (const AlgorithmInfo& info : Algorithms()) {
    if (info.id == a) return info;
  }
  throw std::logic_error("algorithm " + std::to_string(static_cast<int>(a)) +
                         " is not in the registry");
}

std::string AlgorithmName(Algorithm a) { return Info(a).name; }

namespace {

std::string JoinNames(const std::vector<std::string>& names, const std::string& last) {
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) {
    out += (i == 0 ? "" : i + 1 == names.size() ? last : ", ") + names[i];
  }
  return out;
}

}  // namespace

std::string AlgorithmNameList() {
  std::vector<std::string> names;
  for (const AlgorithmInfo& info : Algorithms()) names.push_back(info.name);
  return JoinNames(names, " or ");
}

std::string AlgorithmNameList(EveUncertaintyHandling handling, const std::string& last) {
  std::vector<std::string> names;
  for (const AlgorithmInfo& info : Algorithms()) {
    if (info.eve_uncertainty == handling) names.push_back(info.name);
  }
  return JoinNames(names, last);
}

Algorithm ParseAlgorithm(const std::string& name) {
  for (const AlgorithmInfo& info : Algorithms()) {
    if (info.name == name) return info.id;
  }
  throw InputError("algorithm '" + name + "' is not one of " + AlgorithmNameList());
}

std::vector<Algorithm> DefaultCampaignAlgorithms() {
  std::vector<Algorithm> out;
  for (const AlgorithmInfo& info : Algorithms()) {
    if (info.in_default_campaign) out.push_back(info.id);
  }
  return out;
}

std::vector<Algorithm> PlanningOrder(const std::vector<Algorithm>& algorithms) {
  std::vector<Algorithm> order, visited;
  auto contains = [](const std::vector<Algorithm>& v, Algorithm a) {
    return std::find(v.begin(), v.end(), a) != v.end();
  };
  // Depth first over every prerequisite, also those not in the list (P&T-exact NJ/T: NJ/T first,
  // for the P&T that P&T-exact plans); the registry has no cycles (tests/plan/algorithm_test).
  auto visit = [&](auto&& self, Algorithm a) -> void {
    if (contains(visited, a)) return;
    visited.push_back(a);
    for (Algorithm p : Info(a).starts_from) self(self, p);
    if (contains(algorithms, a)) order.push_back(a);
  };
  for (Algorithm a : algorithms) visit(visit, a);
  return order;
}

}  // namespace uavsec
