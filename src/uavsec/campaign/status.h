#ifndef UAVSEC_CAMPAIGN_STATUS_H_
#define UAVSEC_CAMPAIGN_STATUS_H_

#include <string>
#include <vector>

#include "uavsec/campaign/runner.h"

namespace uavsec {

// The state of one job of a campaign directory, as its files show it:
//   done       published with status "ok"
//   failed     published with status "failed" (reason: the job file's failure_reason)
//   damaged    a file under the job's name that does not open or is not this job's (reason why)
//   in_flight  unpublished, with a temporary whose writer is alive (or of another host, whose
//              PID cannot be checked)
//   abandoned  unpublished, with only temporaries of dead writers (a killed run)
//   missing    no file and no temporary
struct JobState {
  int id = 0;
  std::string algorithm, state, reason;
  long pid = 0;  // in_flight, abandoned: the writer's
};

struct ShardStatus {
  Shard shard;
  int jobs = 0, done = 0, failed = 0, damaged = 0, in_flight = 0, abandoned = 0, missing = 0;
  std::string running;  // "process PID on HOST" while a run holds the shard's lock, else ""
  // Wall time during which the shard's published jobs were being worked on (the union of their
  // started..finished intervals, whole seconds), and the ETA of its unpublished jobs at that
  // pace: busy_s / published x unpublished. eta_s < 0: unknown (nothing published yet).
  double busy_s = 0, eta_s = -1;
  int Published() const { return done + failed + damaged; }
};

struct CampaignStatus {
  std::string dir, name, hash;
  int n_jobs = 0;
  std::vector<ShardStatus> shards;  // every sharding K/M a run has used (1/1 if none has)
  ShardStatus total;                // all jobs (shard 1/1)
  std::vector<JobState> not_done;   // jobs not "done", in id order
  int abandoned_temporaries = 0;    // files a resumed run will discard
};

// Reads the state of campaign directory `dir` without changing anything: no file is created,
// written or locked for writing (a shard lock is probed with a shared, non-blocking flock, as
// runs probe each other's). Throws FileError when `dir` is not a readable campaign directory.
CampaignStatus ReadCampaignStatus(const std::string& dir);

}  // namespace uavsec

#endif  // UAVSEC_CAMPAIGN_STATUS_H_
