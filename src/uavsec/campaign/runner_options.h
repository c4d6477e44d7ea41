#ifndef UAVSEC_CAMPAIGN_RUNNER_OPTIONS_H_
#define UAVSEC_CAMPAIGN_RUNNER_OPTIONS_H_

#include "uavsec/campaign/runner.h"
#include "uavsec/options.h"

namespace uavsec {

// The flags of `uavsec campaign run` that set RunOptions (besides --shard, which has its own
// K/M syntax); the defaults are RunOptions' own.
inline constexpr OptionTable<RunOptions, 2> kRunKeys{{
    {.name = "threads",
     .flag = "threads",
     .member = &RunOptions::threads,
     .range = {1, kMaxThreads},
     .help = "scenario points run in parallel (results do not depend on it)"},
    {.name = "dry_run",
     .flag = "dry-run",
     .member = &RunOptions::dry_run,
     .help = "validate everything, print the job count and an estimate, do no work"},
}};

}  // namespace uavsec

#endif  // UAVSEC_CAMPAIGN_RUNNER_OPTIONS_H_
