#ifndef UAVSEC_CAMPAIGN_MERGE_H_
#define UAVSEC_CAMPAIGN_MERGE_H_

#include <cstdint>
#include <string>
#include <vector>

#include "uavsec/campaign/runner.h"
#include "uavsec/h5/hdf5_interface.h"

namespace uavsec {

inline constexpr const char* kCampaignFormat = "uavsec-campaign";
inline constexpr std::int64_t kCampaignFormatVersion = 3;

struct MergeReport {
  int expected = 0, merged = 0, failed = 0, duplicates = 0;
  std::vector<int> missing;
  std::vector<std::string> notes;  // one line each: duplicates and failures
  // One line each: jobs from more than one uavsec build (version or commit), also recorded in
  // the merged file's `provenance_warning`.
  std::vector<std::string> warnings;
};

// Throws FileError unless `job` (a job file's root, or a merged file's job group, already
// verified: h5::VerifyContents; `where` names it in messages) is job `name` ("job-000001") of
// campaign `identity` as the campaign wrote it: of its hash, holding the job id its name gives,
// with contents that follow from its design (CheckJobContents), evaluated with its replication's
// seed, its scenario point's stream, the campaign's sample count and its own truth model. What
// merge checks of every job file and compare of every job of a merged file.
void CheckCampaignJob(const h5::Object& job, const std::string& where,
                      const CampaignIdentity& identity, const std::string& name);

// Combines the job files of one or more campaign directories (shards) into `out`, in job-id
// order: per-job groups jobs/job-NNNNNN (copies of the job files), summary/ columns and the
// comparison/ tables. Refuses (InputError) an `out` inside a directory, directories of different
// campaigns and duplicates that differ; refuses (FileError) a damaged identity file, a missing
// jobs/ directory and job files that do not open (truncated, corrupted), belong to another
// campaign or hold another job; reports missing jobs. The result does not
// depend on the order of `dirs` or on how the jobs were sharded.
MergeReport MergeCampaign(const std::vector<std::string>& dirs, const std::string& out);

}  // namespace uavsec

#endif  // UAVSEC_CAMPAIGN_MERGE_H_
