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

// What an algorithm is in a comparison: a reference is compared against `compared_with`.
enum class ComparisonRole { kReference, kBenchmark };

// What an algorithm does with an eavesdropper known only to lie in a disc (eve_radius_m > 0).
enum class EveUncertaintyHandling {
  kWorstCase,  // maximizes the safe worst case of (9) over the disc (eve_disc.h, docs/planner.md)
  kNominal,    // plans for E at its nominal position, as without a radius
  kRefused,    // refuses the radius (InputError)
};

struct PlanRequest;  // planner.h
struct PlanResult;   // planner.h

// One row of the algorithm registry. Adding an algorithm is one row in algorithm.cc (and its
// enumerator above) plus its planning function if none of planner.h's fits, and its tests;
// the planner, help texts, campaigns, comparisons and the generated name lists follow the row.
struct AlgorithmInfo {
  Algorithm id;
  std::string name;         // as on the command line and in every file
  std::string description;  // one line, for help texts
  // The blocks BCD runs (the paper's Algorithm 1): source power by (10), jamming power by (14)
  // (SCA), trajectory (SCA, Dinkelbach); `jams` is whether p_U may be positive at all (NJ/T:
  // p_U = 0 throughout).
  bool source_power_block = false;
  bool jamming_block = false;
  bool trajectory_block = false;
  bool jams = true;
  // Plans the algorithm (planner.h): the registry's one dispatch.
  PlanResult (*plan)(const PlanRequest& request) = nullptr;
  // Algorithms whose designs (for the same scenario and planner options) this one starts from:
  // planned first, once, and passed to Plan() (PlannedDesigns).
  std::vector<Algorithm> starts_from = {};
  EveUncertaintyHandling eve_uncertainty = EveUncertaintyHandling::kWorstCase;
  ComparisonRole role = ComparisonRole::kBenchmark;
  std::vector<Algorithm> compared_with = {};  // a reference's benchmarks in `campaign compare`
  // Whether a reference is also compared against every imported design of a campaign ([designs]).
  bool compared_with_imported = false;
  bool in_default_campaign = false;  // run by campaigns that name no algorithms
  // Planning cost of its own BCD (prerequisites not included), ms per slot on one core of this
  // machine kind (bench/plan_bench --designs): dry-run estimates only.
  double planning_ms_per_slot = 0.0;
};

// The registry, in the order of help texts and default campaigns.
const std::vector<AlgorithmInfo>& Algorithms();
const AlgorithmInfo& Info(Algorithm a);

// The registry's name of `a`; ParseAlgorithm throws InputError naming every algorithm otherwise.
std::string AlgorithmName(Algorithm a);
Algorithm ParseAlgorithm(const std::string& name);
// "P&T, NJ/T, NP/T, P/BET or P&T-exact": every name, for help texts and messages; with
// `handling`, only the algorithms that treat an uncertain eavesdropper so, joined by `last`
// before the last ("P&T, NJ/T and NP/T").
std::string AlgorithmNameList();
std::string AlgorithmNameList(EveUncertaintyHandling handling, const std::string& last);
// The algorithms of a campaign that names none (the paper's four).
std::vector<Algorithm> DefaultCampaignAlgorithms();

// `algorithms` (no duplicates) in an order where each comes after every one of them it depends
// on, directly or through prerequisites not in the list; otherwise in the given order.
std::vector<Algorithm> PlanningOrder(const std::vector<Algorithm>& algorithms);

}  // namespace uavsec

#endif  // UAVSEC_PLAN_ALGORITHM_H_
