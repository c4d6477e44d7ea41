#ifndef UAVSEC_CAMPAIGN_MERGE_H_
#define UAVSEC_CAMPAIGN_MERGE_H_

#include <cstdint>
#include <string>
#include <vector>

namespace uavsec {

inline constexpr const char* kCampaignFormat = "uavsec-campaign";
inline constexpr std::int64_t kCampaignFormatVersion = 2;

struct MergeReport {
  int expected = 0, merged = 0, failed = 0, duplicates = 0;
  std::vector<int> missing;
  std::vector<std::string> notes;  // one line each: duplicates and failures
  // One line each: jobs from more than one uavsec build (version or commit), also recorded in
  // the merged file's `provenance_warning`.
  std::vector<std::string> warnings;
};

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
