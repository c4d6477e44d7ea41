#ifndef UAVSEC_CAMPAIGN_RUNNER_H_
#define UAVSEC_CAMPAIGN_RUNNER_H_

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "uavsec/campaign/campaign.h"

namespace uavsec {

// A fixed slice of the scenario points: scenario point p, with all its jobs (every truth model,
// algorithm and replication, so that each design is planned once), belongs to shard K of M when
// p mod M == K - 1.
struct Shard {
  int index = 1;  // K, 1-based
  int count = 1;  // M
  bool Owns(int point) const { return point % count == index - 1; }
};
// "K/M" with 1 <= K <= M; throws InputError otherwise.
Shard ParseShard(const std::string& text);
// From a Slurm job array when SLURM_ARRAY_TASK_ID is set, else 1/1: task MIN + (K-1) STEP runs
// shard K of COUNT (SLURM_ARRAY_TASK_MIN, _STEP (default 1), _COUNT, checked against _MAX when
// set), so arrays numbered from 0 or 1 and stepped arrays (--array=1-5:2) all work. Throws
// InputError when COUNT or MIN is missing, the array is not a regular range (a list such as
// --array=1,4,6) or the task is not in it.
Shard ShardFromEnvironment();

struct RunProgress {
  int done, total;      // jobs of this shard finished (run or skipped) and in all
  std::string current;  // the job just finished
  double elapsed_s;
};

struct RunOptions {
  Shard shard;
  // Scenario points run in parallel, one thread each (a lone point's planner starts and jobs
  // instead); results do not depend on it.
  int threads = 1;
  bool dry_run = false;  // validate and estimate only
  std::function<void(const RunProgress&)> progress;
};

struct RunReport {
  int total_jobs = 0;  // in the campaign
  int shard_jobs = 0;  // in this shard
  int skipped = 0;     // already published
  int ran = 0;
  int failed = 0;                     // of those run or found published: status "failed"
  int discarded_temporaries = 0;      // of dead processes (a live process's are kept)
  int threads = 1;                    // threads used (1 without a thread-safe HDF5)
  std::vector<std::string> warnings;  // one line each: a fallback taken (no lock, one thread)
  double estimate_s = 0;              // dry run: predicted wall time of this shard
  std::vector<std::string> failures;  // "job N: reason"
  double wall_s = 0;
};

// The name of job `id`'s file under DIR/jobs.
std::string JobFileName(int id);
// The shard whose lock file is `name` (shard-K-of-M.lock, K and M of 1 to 7 digits), or nullopt.
std::optional<Shard> ShardOfLockName(std::string_view name);

// Runs (or, with dry_run, validates and estimates) this shard's jobs into `dir`. Creates `dir`
// with its identity file on first use and refuses (InputError) a `dir` made by a different
// campaign. One writer per job: the shard is locked (flock on DIR/shard-K-of-M.lock, held until
// return), and a FileError names the process holding this shard or one that shares jobs with it
// (another K'/M'). Skips published jobs, refusing (FileError) one that does not open or belongs
// to another campaign or job, and discards this shard's temporaries of processes no longer
// alive, so re-running resumes. Each point's designs are planned once (PlanEach's order, P&T from
// the point's benchmark designs) and serve its jobs of every replication. Each job is published
// atomically; a failing job is published with status "failed" and its reason, and the campaign
// goes on. Runs one job at a time, with a
// warning, when options.threads > 1 and the HDF5 library is not thread-safe.
RunReport RunCampaign(const Campaign& c, const std::string& dir, const RunOptions& options);

// The identity file DIR/campaign.txt: `hash`, `name` and `n_jobs` lines and the canonical text
// as `# ` lines. Throws FileError when it is missing, or damaged or edited (a missing line, a hash
// that is not its text's, a job count or name that its text contradicts).
struct CampaignIdentity {
  std::string hash, name;
  int n_jobs = 0;
  std::vector<std::string> sweep_keys;  // in file order
  // The values of each scenario sweep (the first sweep_values.size() of sweep_keys; the truth
  // keys follow them), in file order: the job list's scenario points are their product.
  std::vector<std::vector<double>> sweep_values;
  std::vector<std::string> algorithms;  // in file order (the fastest index of the job list)
  // The base scenario (the `base` line: KEY=VALUE, 17 significant digits), in file order; each
  // job's scenario is it with the job's sweep values.
  std::vector<std::pair<std::string, double>> base_scenario;
  int replications = 0;
  std::optional<std::uint64_t> seed;  // the campaign seed (ReplicationSeed), if stated
  std::int64_t samples_per_slot = 0;  // of every job's evaluation (0 if not stated)
  // The other evaluation settings of every job (unset if not stated); kernel_isa is "auto"
  // unless the campaign pins one.
  std::optional<double> rel_stderr;
  std::optional<std::int64_t> max_samples_per_slot, flights;
  std::string kernel_isa = "auto";
  int truth_models = 1;  // per scenario point (Campaign::NumTruthModels())
  std::string text;      // the whole file
};
CampaignIdentity ReadCampaignIdentity(const std::string& dir);
// The same from the identity's text (a merged file's campaign_identity); `shown_as` names it in
// messages ("'results.h5' (campaign_identity)").
CampaignIdentity ParseCampaignIdentity(const std::string& text, const std::string& shown_as);

}  // namespace uavsec

#endif  // UAVSEC_CAMPAIGN_RUNNER_H_
