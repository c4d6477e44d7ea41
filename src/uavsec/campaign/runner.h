#ifndef UAVSEC_CAMPAIGN_RUNNER_H_
#define UAVSEC_CAMPAIGN_RUNNER_H_

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "uavsec/campaign/campaign.h"

namespace uavsec {

// A fixed slice of the job list: job j belongs to shard K of M when j mod M == K - 1.
struct Shard {
  int index = 1;  // K, 1-based
  int count = 1;  // M
  bool Owns(int job_id) const { return job_id % count == index - 1; }
};
// "K/M" with 1 <= K <= M; throws InputError otherwise.
Shard ParseShard(const std::string& text);
// From SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_MIN and SLURM_ARRAY_TASK_COUNT when set (so arrays
// numbered from 0 or 1 both work), else 1/1. Throws InputError for inconsistent values.
Shard ShardFromEnvironment();

struct RunProgress {
  int done, total;      // jobs of this shard finished (run or skipped) and in all
  std::string current;  // the job just finished
  double elapsed_s;
};

struct RunOptions {
  Shard shard;
  int threads = 1;       // jobs run in parallel, one thread each; results do not depend on it
  bool dry_run = false;  // validate and estimate only
  std::function<void(const RunProgress&)> progress;
};

struct RunReport {
  int total_jobs = 0;  // in the campaign
  int shard_jobs = 0;  // in this shard
  int skipped = 0;     // already published
  int ran = 0;
  int failed = 0;  // of those run or found published: status "failed"
  int discarded_temporaries = 0;
  double estimate_s = 0;              // dry run: predicted wall time of this shard
  std::vector<std::string> failures;  // "job N: reason"
  double wall_s = 0;
};

// The name of job `id`'s file under DIR/jobs.
std::string JobFileName(int id);

// Runs (or, with dry_run, validates and estimates) this shard's jobs into `dir`. Creates `dir`
// with its identity file on first use and refuses a `dir` made by a different campaign. Skips
// published jobs and discards this shard's temporaries, so re-running resumes. Each job is
// published atomically; a failing job is published with status "failed" and its reason, and the
// campaign goes on.
RunReport RunCampaign(const Campaign& c, const std::string& dir, const RunOptions& options);

// The identity file DIR/campaign.txt: `key = value` lines.
std::map<std::string, std::string> ReadCampaignIdentity(const std::string& dir);

}  // namespace uavsec

#endif  // UAVSEC_CAMPAIGN_RUNNER_H_
