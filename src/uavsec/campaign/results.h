#ifndef UAVSEC_CAMPAIGN_RESULTS_H_
#define UAVSEC_CAMPAIGN_RESULTS_H_

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "uavsec/io/hdf5_interface.h"

namespace uavsec {

inline constexpr const char* kCampaignFormat = "uavsec-campaign";
inline constexpr std::int64_t kCampaignFormatVersion = 1;

// What the merge and the comparison need of one job, read from a job file or a merged job group.
struct JobRecord {
  int id = -1, point = -1, replication = -1;
  std::string algorithm, status, failure_reason, campaign_hash;
  std::vector<double> sweep;  // values of the campaign's sweep keys at the point
  bool evaluated = false;
  double ee_bound = 0, ee_exact = 0, ee_ergodic = 0, ee_ergodic_stderr = 0, energy_j = 0;
  double min_z_u = 0, min_z_e = 0, max_gap_u = 0, max_gap_e = 0;
  int slots = 0, slots_violating = 0, converged = 0;
  Eigen::VectorXd ee_chunks;  // batch means for paired comparisons
  // P&T: whether its own start or a benchmark design as a start won ("own", "benchmark"; empty
  // for other algorithms), and the best own start's bound EE over the design's.
  std::string winning_start_kind;
  double own_start_over_best = std::numeric_limits<double>::quiet_NaN();
};
JobRecord ReadJobRecord(const h5::Object& obj, const std::vector<std::string>& sweep_keys);

struct MergeReport {
  int expected = 0, merged = 0, failed = 0, duplicates = 0;
  std::vector<int> missing;
  std::vector<std::string> notes;  // one line each: duplicates and failures
};

// Combines the job files of one or more campaign directories (shards) into `out`, in job-id
// order: per-job groups jobs/job-NNNNNN (copies of the job files), summary/ columns and the
// comparison/ tables. Refuses directories of different campaigns, job files that do not open
// (truncated, corrupted) and duplicates that differ; reports missing jobs. The result does not
// depend on the order of `dirs` or on how the jobs were sharded.
MergeReport MergeCampaign(const std::vector<std::string>& dirs, const std::string& out);

// One row of the statistical comparison: P&T (or the reference) against a benchmark at a point.
struct ComparisonRow {
  int point = 0;
  std::vector<double> sweep;
  std::string reference, benchmark;
  int replications = 0;
  double ee_reference = 0, ee_reference_ci = 0;  // mean over replications, 95% half-width
  double ee_benchmark = 0, ee_benchmark_ci = 0;
  double diff = 0, diff_ci = 0;  // paired (common random numbers)
  double gain_rel = 0, gain_rel_ci = 0;
  bool significant = false;  // the CI of the difference excludes 0
  double ee_reference_sd_seeds = 0, ee_benchmark_sd_seeds = 0;  // spread over replications
  // Which start won the reference's plan: "own", "benchmark" or "mixed" over replications (empty
  // when not recorded), and the smallest best-own-start / kept bound EE over replications.
  std::string reference_winning_start;
  double reference_own_over_best = std::numeric_limits<double>::quiet_NaN();
};

struct AuditSummary {
  int designs = 0, designs_bound_below_truth = 0, slots = 0, slots_violating = 0;
  double min_z_u = 0, min_z_e = 0, max_gap_u = 0, max_gap_e = 0, min_truth_over_bound = 0;
};

struct Comparison {
  std::vector<std::string> sweep_keys;
  std::vector<ComparisonRow> rows;
  AuditSummary audit;
  std::string Table() const;  // aligned text
  std::string Csv() const;
};

// Compares every reference algorithm (P&T, P&T-exact) against the others, point by point, from
// the jobs of a merged file.
Comparison CompareJobs(const std::vector<JobRecord>& jobs,
                       const std::vector<std::string>& sweep_keys);
Comparison CompareMergedFile(const std::string& path);
void WriteComparison(const h5::Object& parent, const Comparison& c);

}  // namespace uavsec

#endif  // UAVSEC_CAMPAIGN_RESULTS_H_
