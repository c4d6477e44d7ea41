#ifndef UAVSEC_PLAN_PLANNER_OPTIONS_H_
#define UAVSEC_PLAN_PLANNER_OPTIONS_H_

#include "uavsec/options.h"
#include "uavsec/plan/planner.h"

namespace uavsec {

// The options of PlannerOptions a user sets: flags of `uavsec plan`, keys of a campaign file's
// [campaign] section (campaigns plan each job on one thread, with benchmark starts), ranges and
// help. The defaults are PlannerOptions' own; the start lists are set in code only.
inline constexpr OptionTable<PlannerOptions, 3> kPlannerKeys{{
    {.name = "max_iterations",
     .flag = "max-iterations",
     .key = "max_iterations",
     .member = &PlannerOptions::max_iterations,
     .range = {1, 100000},
     .help = "cap on BCD iterations per start"},
    {.name = "threads",
     .flag = "threads",
     .member = &PlannerOptions::threads,
     .range = {1, kMaxThreads},
     .help = "threads (results do not depend on it)"},
    {.name = "start_from_benchmarks",
     .flag = "no-benchmark-starts",
     .member = &PlannerOptions::start_from_benchmarks,
     .help = "P&T: do not also start from the benchmark designs"},
}};

}  // namespace uavsec

#endif  // UAVSEC_PLAN_PLANNER_OPTIONS_H_
