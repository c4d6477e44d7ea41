#ifndef UAVSEC_PLAN_PLANNER_H_
#define UAVSEC_PLAN_PLANNER_H_

#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "uavsec/model/design.h"
#include "uavsec/model/scenario.h"
#include "uavsec/plan/trajectory.h"

namespace uavsec {

enum class Algorithm {
  kPowerAndTrajectory,       // "P&T": BCD over source power, jamming power and trajectory
  kNoJamming,                // "NJ/T": P&T with p_U = 0
  kNoPowerControl,           // "NP/T": mean powers, trajectory only
  kPowerBestEffort,          // "P/BET": best-effort trajectory, then powers by (10) and (14)
  kPowerAndTrajectoryExact,  // "P&T-exact": from the P&T design, BCD on the exact ergodic EE
};

// "P&T", "NJ/T", "NP/T", "P/BET", "P&T-exact"; ParseAlgorithm throws InputError otherwise.
std::string AlgorithmName(Algorithm a);
Algorithm ParseAlgorithm(const std::string& name);
// The paper's four algorithms (the default of campaigns).
std::vector<Algorithm> AllAlgorithms();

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
  // BCD iteration cap per start; reaching it is reported as not converged.
  int max_iterations = 100;
  // Starts tried by the trajectory-optimizing algorithms; the best final EE is kept. Each start
  // costs a full BCD run; they run in parallel over `threads`.
  std::vector<InitialTrajectory> starts = {InitialTrajectory::kStraightLine,
                                           InitialTrajectory::kLoiterAtSource};
  // P&T starts from the NJ/T, NP/T and P/BET designs, which guarantees P&T >= every benchmark.
  // Its own starts from `starts` with mean powers are tried only with `pt_own_starts`: over the
  // paper grid they never won, and at LIL -70 dBm they stall at a 30x worse local optimum (the
  // source step silences the slots that mean jamming spoils, and BCD cannot leave).
  bool start_from_benchmarks = true;
  bool pt_own_starts = false;
  int threads = 1;  // results do not depend on it
  TrajectoryOptions trajectory;
  std::function<void(const PlannerProgress&)> progress;  // called after every BCD iteration

  bool IsValid(std::string* error) const;
};

struct PlanSummary {
  int iterations = 0;      // BCD iterations of the kept start
  bool converged = false;  // fractional EE increase fell below epsilon before the cap
  std::string start;       // which initial trajectory was kept
  std::vector<double> ee_history_bits_per_j;  // bound EE (9) before and after every iteration
  int jamming_sca_iterations = 0;
  int dinkelbach_iterations = 0;
  int penalty_stages = 0;
  int ceres_iterations = 0;
  double solve_time_s = 0.0;  // wall time of the whole plan (all starts)
};

struct PlanResult {
  Design design;
  PlanSummary summary;
};

PlanResult Plan(const Scenario& s, Algorithm algorithm, const PlannerOptions& options = {});

// The bookkeeping of BCD iteration k of any start: records `next_ee` in the history, reports
// progress, and returns true (marking the summary converged) when the fractional increase over
// *ee falls below epsilon; *ee becomes next_ee.
bool FinishBcdIteration(int k, double next_ee, double epsilon, const std::string& start,
                        const PlannerOptions& options, std::chrono::steady_clock::time_point t0,
                        double* ee, PlanSummary* summary);

// Objective (9) in physical bits per joule for a design.
double BoundEnergyEfficiency(const Scenario& s, const Design& d);

}  // namespace uavsec

#endif  // UAVSEC_PLAN_PLANNER_H_
