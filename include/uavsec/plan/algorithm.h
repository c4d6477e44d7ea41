#ifndef UAVSEC_PLAN_ALGORITHM_H_
#define UAVSEC_PLAN_ALGORITHM_H_

#include <string>
#include <string_view>
#include <vector>

namespace uavsec {

// The planning algorithms; what each one is and does is its AlgorithmInfo in Algorithms().
enum class Algorithm {
  kPowerAndTrajectory,
  kNoJamming,
  kNoPowerControl,
  kPowerBestEffort,
  kPowerAndTrajectoryExact,
};

// The initial designs an algorithm builds itself (PlannerOptions says which paths).
enum class OwnStarts {
  kMeanPowerPaths,       // PlannerOptions::starts with the mean powers (NJ/T, NP/T)
  kPowerAndTrajectory,   // PlannerOptions::pt_own_starts (P&T)
  kBestEffort,           // the best-effort path with mean and with zero jamming (P/BET)
  kRefinePrerequisites,  // none: it refines the design of its prerequisite (P&T-exact)
};

// What an algorithm is in a comparison: a reference is compared against `compared_with`.
enum class ComparisonRole { kReference, kBenchmark };

// One row of the algorithm registry. Adding an algorithm is one row here plus its code.
struct AlgorithmInfo {
  Algorithm id;
  std::string name;         // as on the command line and in every file
  std::string description;  // one line, for help texts
  // The blocks BCD runs: source power by (10), jamming power by (14) (SCA), trajectory (SCA,
  // Dinkelbach); `jams` is whether p_U may be positive at all (NJ/T: p_U = 0 throughout).
  bool source_power_block;
  bool jamming_block;
  bool trajectory_block;
  bool jams;
  bool exact_objective;  // BCD on the exact ergodic EE instead of the bound EE (9)
  OwnStarts own_starts;
  // Algorithms whose designs (for the same scenario and planner options) this one starts from:
  // planned first, once, and passed to Plan() (PlannedDesigns).
  std::vector<Algorithm> starts_from;
  ComparisonRole role;
  std::vector<Algorithm> compared_with;  // a reference's benchmarks in `campaign compare`
  bool in_default_campaign;              // run by campaigns that name no algorithms
  // Planning cost of its own BCD (prerequisites not included), ms per slot on one core of this
  // machine kind (bench/plan_bench --designs): dry-run estimates only.
  double planning_ms_per_slot;
};

// The registry, in the order of help texts and default campaigns.
const std::vector<AlgorithmInfo>& Algorithms();
const AlgorithmInfo& Info(Algorithm a);

// The registry's name of `a`; ParseAlgorithm throws InputError naming every algorithm otherwise.
std::string AlgorithmName(Algorithm a);
Algorithm ParseAlgorithm(const std::string& name);
// "P&T, NJ/T, NP/T, P/BET or P&T-exact": every name, for help texts and messages.
std::string AlgorithmNameList();
// The algorithms of a campaign that names none (the paper's four).
std::vector<Algorithm> DefaultCampaignAlgorithms();

// `algorithms` (no duplicates) in an order where each comes after every one of them it depends
// on, directly or through prerequisites not in the list; otherwise in the given order.
std::vector<Algorithm> PlanningOrder(const std::vector<Algorithm>& algorithms);

}  // namespace uavsec

#endif  // UAVSEC_PLAN_ALGORITHM_H_
