#ifndef UAVSEC_PLAN_PLANNER_H_
#define UAVSEC_PLAN_PLANNER_H_

#include <chrono>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "uavsec/model/design.h"
#include "uavsec/model/eve_disc.h"
#include "uavsec/model/scenario.h"
#include "uavsec/plan/algorithm.h"
#include "uavsec/plan/trajectory.h"

namespace uavsec {

// Initial trajectories for the trajectory-optimizing algorithms (the paper gives none).
enum class InitialTrajectory {
  kStraightLine,    // q0 -> qF at constant speed
  kLoiterAtSource,  // to S at the max-range speed, shuttle through S along S->E, on to qF
};
std::string InitialTrajectoryName(InitialTrajectory t);
Trajectory MakeInitialTrajectory(const Scenario& s, InitialTrajectory t);
// P/BET's best-effort path: to above S at Vmax, hover, on to qF at Vmax; the straight line when
// that path is longer than Vmax T.
Trajectory BestEffortTrajectory(const Scenario& s);

struct PlannerProgress {
  std::string start;
  int iteration;
  double ee_bits_per_j;
  double elapsed_s;
};

struct PlannerOptions {
  // BCD iteration cap per start; reaching it is reported as Termination::kMaxIterations.
  int max_iterations = 100;
  // Initial trajectories of NJ/T and NP/T, from the mean powers; the best final EE is kept. Each
  // start costs a full BCD run; they run in parallel over `threads`.
  std::vector<InitialTrajectory> starts = {InitialTrajectory::kStraightLine,
                                           InitialTrajectory::kLoiterAtSource};
  // P&T's own starts: an initial path with mean source power and mean or zero jamming (from mean
  // jamming at strong RSI the source step silences the slots that jamming spoils, and BCD cannot
  // leave that state). At the minimum flight time: the straight line with both.
  struct OwnStart {
    InitialTrajectory path;
    bool best_effort;  // P/BET's best-effort path instead of `path`
    bool mean_jamming;
  };
  std::vector<OwnStart> pt_own_starts = {{InitialTrajectory::kStraightLine, false, true},
                                         {InitialTrajectory::kStraightLine, false, false},
                                         {InitialTrajectory::kLoiterAtSource, false, false},
                                         {InitialTrajectory::kStraightLine, true, false},
                                         {InitialTrajectory::kStraightLine, true, true}};
  // P&T also starts from the designs of AlgorithmInfo::starts_from (NJ/T, NP/T, P/BET): each is
  // feasible for P&T and BCD never lowers the objective, so P&T is then at least as good as
  // every benchmark. The design file records whether an own start or a benchmark start won.
  bool start_from_benchmarks = true;
  int threads = 1;  // results do not depend on it
  // The jamming block solves four slots at a time where the CPU has AVX2; the results are the
  // same bits either way (plan_bench times the planning before it, one slot at a time, with false).
  bool vectorize_jamming = true;
  TrajectoryOptions trajectory;
  // Called after every BCD iteration of every start, from the start's worker thread (also for
  // the designs it starts from, their starts named "NJ/T straight-line" etc.); never changes
  // the results.
  std::function<void(const PlannerProgress&)> progress;
  // Tests only: called with the iterate after the blocks of every BCD iteration k of every start
  // (from its worker thread), before the iteration is judged; lets a test make an iteration worse
  // to check that BCD stops as stalled and returns its best iterate. Null in production.
  std::function<void(int k, Design* iterate)> perturb_iterate_for_testing;

  bool IsValid(std::string* error) const;
};

// How a BCD run ended, after Ceres' Solver::Summary::termination_type.
enum class Termination {
  kConverged,      // the fractional EE increase fell below epsilon and every block solved normally
  kMaxIterations,  // max_iterations BCD iterations without meeting epsilon
  kStalled,        // a block could not improve: an iteration lowered the EE (BCD theory says it
                   // cannot), the EE is 0 (no slot has a positive secrecy rate), or epsilon was
                   // met while a block ended abnormally (Ceres', a Dinkelbach or a multiplier
                   // search's iteration cap, the augmented Lagrangian's stage cap)
  kFailed,         // a block failed: Ceres reported FAILURE or the EE is not finite
  kImported,       // not planned by uavsec: a design imported from another tool (uavsec design)
};
// "converged", "max_iterations", "stalled", "failed", "imported".
std::string TerminationName(Termination t);

// What the blocks of one BCD run reported (summed over its iterations).
struct BlockDiagnostics {
  int ceres_convergence = 0;           // Ceres solves that ended with CONVERGENCE
  int ceres_no_convergence = 0;        // ... with NO_CONVERGENCE (max_ceres_iterations reached)
  int ceres_failure = 0;               // ... with FAILURE or USER_FAILURE
  int jamming_sca_cap_hits = 0;        // jamming SCA runs stopped at kMaxJammingScaIterations (by
                                       // design: the next BCD iteration resumes there)
  int multiplier_cap_hits = 0;         // multiplier searches of (10) and (14) stopped at their cap
  int penalty_stage_cap_hits = 0;      // Dinkelbach subproblems that used every penalty stage
  int dinkelbach_cap_hits = 0;         // Dinkelbach searches stopped at max_dinkelbach_iterations
  int trajectory_steps_rejected = 0;   // trajectory steps not taken because they lowered the EE
  double max_restoration_blend = 0.0;  // largest straight-line weight mixed in for mobility (1)
  void Add(const TrajectorySummary& t);
  // "" when every block ended normally, else a one-line description of what did not.
  std::string Abnormal() const;
};

// Where a start came from: P&T's own initialization, or a benchmark's optimized design.
enum class StartKind { kOwn, kBenchmark };
std::string StartKindName(StartKind k);  // "own", "benchmark"

// One start of a plan and how its BCD run ended.
struct StartRecord {
  std::string name;
  StartKind kind = StartKind::kOwn;
  double ee_bound_bits_per_j = 0.0;
  double ee_exact_bits_per_j = 0.0;
  int iterations = 0;
  Termination termination = Termination::kFailed;
  std::string termination_message;
};

struct PlanSummary {
  int iterations = 0;  // BCD iterations of the kept start
  // How the kept start's BCD ended; `converged` is true only for Termination::kConverged.
  Termination termination = Termination::kFailed;
  std::string termination_message;  // one line, e.g. what cap was reached or which block failed
  bool converged = false;
  std::string start;                          // which start was kept (the best final bound EE)
  std::vector<double> ee_history_bits_per_j;  // bound EE (9) before and after every iteration
  int jamming_sca_iterations = 0;
  int dinkelbach_iterations = 0;
  int penalty_stages = 0;
  int ceres_iterations = 0;
  BlockDiagnostics diagnostics;     // of the kept start
  std::vector<StartRecord> starts;  // every start the plan ran, in the order they were made
  // Wall time of the whole plan (all starts), plus the recorded solve times of the designs it
  // started from (AlgorithmInfo::starts_from): the time to plan it alone.
  double solve_time_s = 0.0;
  // With eve_radius_m > 0: the design's guaranteed worst case over E's disc and the dense
  // search's worst position (AssessEveDisc), whatever the algorithm's EveUncertaintyHandling.
  std::optional<EveDiscReport> eve_disc;
  // The best bound EE over the starts of one kind (0 when there is none).
  double BestStartEe(StartKind kind) const;
  // The winning start's record (the one named `start`).
  const StartRecord& Winner() const;
};

struct PlanResult {
  Design design;
  PlanSummary summary;
};

// Plans already made for one scenario with one set of planner options, by algorithm.
using PlannedDesigns = std::map<Algorithm, PlanResult>;

// What an algorithm's planning function (AlgorithmInfo::plan) is given.
struct PlanRequest {
  const Scenario& scenario;
  const AlgorithmInfo& algorithm;
  const PlannerOptions& options;  // valid
  // Plans of the same scenario with the same options: the designs of algorithm.starts_from that
  // are there are taken from it, the others planned.
  const PlannedDesigns& planned;
};

// The planning functions of the registry's rows (Algorithms()), each for its kind of algorithm:
// BCD over the row's blocks from every start, the best final bound EE kept, the starts being the
// algorithm's own and (PlannerOptions::start_from_benchmarks) the designs of its starts_from.
// P&T's own starts: PlannerOptions::pt_own_starts (the straight line with mean and with zero
// jamming at the minimum flight time).
PlanResult PlanFromPowerAndTrajectoryStarts(const PlanRequest& r);
// NJ/T's and NP/T's: PlannerOptions::starts at the mean powers (the straight line at the
// minimum flight time).
PlanResult PlanFromMeanPowerStarts(const PlanRequest& r);
// P/BET's: the best-effort path with mean and with zero jamming.
PlanResult PlanFromBestEffortPath(const PlanRequest& r);
// P&T-exact's: BCD on the exact ergodic EE (RefineExact) from the design of its one starts_from;
// the refined plan lists that plan's starts first and converges only if that plan did.
PlanResult RefineExactly(const PlanRequest& r);

// Throws InputError where `algorithm` cannot plan scenario `s` (with eve_radius_m > 0, an
// algorithm of EveUncertaintyHandling::kRefused); campaigns check every job before any work.
void RequirePlannable(const Scenario& s, Algorithm algorithm);

// Plans with every start and keeps the best. The designs the algorithm starts from
// (AlgorithmInfo::starts_from) are taken from `planned`, which must hold plans of the same
// scenario with the same options (progress and the testing hook aside); those missing are
// planned here. The returned design is checked against constraints (1)-(4) (CheckFeasibility,
// 1e-9 relative); a violation is a planner bug and throws std::logic_error naming the constraint
// and slot. With eve_radius_m > 0 an algorithm of EveUncertaintyHandling::kRefused throws
// InputError, and the design's guarantee is checked by a dense search of the disc
// (AssessEveDisc, PlanSummary::eve_disc; a contradiction is a bug: std::logic_error).
PlanResult Plan(const Scenario& s, Algorithm algorithm, const PlannerOptions& options = {},
                const PlannedDesigns& planned = {});

// Plans each of `algorithms` once, in PlanningOrder, each from the plans before it: the same
// designs as planning each alone, without planning any twice.
PlannedDesigns PlanEach(const Scenario& s, const std::vector<Algorithm>& algorithms,
                        const PlannerOptions& options = {});

// The bookkeeping of BCD iteration k of any start: records `next_ee` in the history, reports
// progress and decides whether BCD stops, setting the summary's termination: kFailed for a
// non-finite EE, kStalled when the EE fell below *ee by more than rounding (1e-12 relative; *ee
// then stays the best value), kConverged when the fractional increase is below epsilon,
// kMaxIterations at k = max_iterations. Returns true when BCD stops; *ee becomes next_ee unless
// it stalled. The caller keeps the best iterate and calls FinishBcdRun at the end.
bool FinishBcdIteration(int k, double next_ee, double epsilon, const std::string& start,
                        const PlannerOptions& options, std::chrono::steady_clock::time_point t0,
                        double* ee, PlanSummary* summary);
// Ends a BCD run: a convergence with abnormal block diagnostics becomes kStalled (kFailed for a
// Ceres failure), and `converged` is set from the termination.
void FinishBcdRun(PlanSummary* summary);

// Objective (9) in physical bits per joule for a design.
double BoundEnergyEfficiency(const Scenario& s, const Design& d);
// The objective BCD maximizes: (9), or with eve_radius_m > 0 its safe worst case over E's disc
// (WorstCaseBoundEnergyEfficiency).
double PlanningEnergyEfficiency(const Scenario& s, const Design& d);

}  // namespace uavsec

#endif  // UAVSEC_PLAN_PLANNER_H_
