#ifndef UAVSEC_CAMPAIGN_RESULTS_H_
#define UAVSEC_CAMPAIGN_RESULTS_H_

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "uavsec/io/hdf5_interface.h"

namespace uavsec {

inline constexpr const char* kCampaignFormat = "uavsec-campaign";
inline constexpr std::int64_t kCampaignFormatVersion = 2;

// What the merge and the comparison need of one job, read from a job file or a merged job group.
struct JobRecord {
  int id = -1, point = -1, replication = -1;
  std::string algorithm, status, failure_reason, campaign_hash;
  std::vector<double> sweep;  // values of the campaign's sweep keys at the point
  bool evaluated = false;
  double ee_bound = 0, ee_exact = 0, ee_ergodic = 0, ee_ergodic_stderr = 0, energy_j = 0;
  double min_z_u = 0, min_z_e = 0, max_gap_u = 0, max_gap_e = 0;
  int slots = 0, slots_violating = 0, converged = 0;
  // Batch means for paired comparisons and the samples per slot of each batch (evaluate.h); an
  // evaluation of format 1 stores one batch per full chunk.
  Eigen::VectorXd ee_batches, batch_samples;
  int deterministic_slots_u = 0, deterministic_slots_e = 0;
  double max_deterministic_residual = 0;  // over both links
  bool audit_applicable = true;
  // P&T: whether its own start or a benchmark design as a start won ("own", "benchmark"; empty
  // for other algorithms), and the best own start's bound EE over the design's.
  std::string winning_start_kind;
  double own_start_over_best = std::numeric_limits<double>::quiet_NaN();
};
// Throws FileError unless a job file's contents are what its writer made: a feasible design whose
// stored EEs and energy follow from it, an evaluation group for a job with status ok, and an
// ergodic EE that follows from its per-slot rates. Catches edits that keep the checksums.
void CheckJobContents(const h5::Object& f, const std::string& path);
JobRecord ReadJobRecord(const h5::Object& obj, const std::vector<std::string>& sweep_keys);

struct MergeReport {
  int expected = 0, merged = 0, failed = 0, duplicates = 0;
  std::vector<int> missing;
  std::vector<std::string> notes;  // one line each: duplicates and failures
};

// Combines the job files of one or more campaign directories (shards) into `out`, in job-id
// order: per-job groups jobs/job-NNNNNN (copies of the job files), summary/ columns and the
// comparison/ tables. Refuses (InputError) an `out` inside a directory, directories of different
// campaigns and duplicates that differ; refuses (FileError) a damaged identity file, a missing
// jobs/ directory and job files that do not open (truncated, corrupted), belong to another
// campaign or hold another job; reports missing jobs. The result does not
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
  // How diff_ci was obtained: "batch means" (one replication, paired through common random
  // numbers, Student t with diff_dof = batches - 1), "independent" (one replication whose designs
  // lack a common batch layout: the two EE stderrs combined as if independent, which is
  // conservative under common random numbers), or "replications" (Student t across seeds,
  // diff_dof = replications - 1).
  std::string diff_method;
  double diff_dof = 0;
  bool significant = false;  // Monte Carlo only: the CI of the difference excludes 0
  // Practical equivalence (statistics.h, Classify): margin = equivalence_rel x |ee_benchmark|.
  double margin = 0;
  std::string verdict;  // better, worse, equivalent or inconclusive
  double ee_reference_sd_seeds = 0, ee_benchmark_sd_seeds = 0;  // spread over replications
  // Which start won the reference's plan: "own", "benchmark" or "mixed" over replications (empty
  // when not recorded), and the smallest best-own-start / kept bound EE over replications.
  std::string reference_winning_start;
  double reference_own_over_best = std::numeric_limits<double>::quiet_NaN();
};

// The bound audit over all evaluated designs. min_z_u, min_z_e are over the slots whose rates are
// random, of the designs whose audit applied (+inf if none); the deterministic slots are counted
// apart with their largest relative rounding residual |MC - bound| / |bound|.
struct AuditSummary {
  int designs = 0, designs_bound_below_truth = 0, slots = 0, slots_violating = 0;
  double min_z_u = 0, min_z_e = 0, max_gap_u = 0, max_gap_e = 0, min_truth_over_bound = 0;
  int deterministic_slots_u = 0, deterministic_slots_e = 0;
  double max_deterministic_residual = 0;
  int designs_audit_not_applicable = 0;  // too few samples for the z test (evaluate.h)
};

// Default practical-equivalence margin, relative to the benchmark's EE: ten times the planner's
// stopping threshold epsilon = 1e-4 on the fractional EE increase, i.e. differences the planner
// itself does not resolve (different starts move a design's EE by more than this).
inline constexpr double kDefaultEquivalenceRel = 1e-3;

struct Comparison {
  std::vector<std::string> sweep_keys;
  double equivalence_rel = kDefaultEquivalenceRel;
  std::vector<ComparisonRow> rows;
  AuditSummary audit;
  std::vector<int> jobs_not_compared;  // failed or not evaluated: in no row
  std::string Table() const;           // aligned text
  std::string Csv() const;
};

// Compares every reference algorithm (P&T, P&T-exact) against the others, point by point, from
// the jobs of a merged file: every replication that has both algorithms evaluated counts.
// `equivalence_rel` >= 0 sets the practical-equivalence margin of the verdicts.
Comparison CompareJobs(const std::vector<JobRecord>& jobs,
                       const std::vector<std::string>& sweep_keys,
                       double equivalence_rel = kDefaultEquivalenceRel);
Comparison CompareMergedFile(const std::string& path,
                             double equivalence_rel = kDefaultEquivalenceRel);
void WriteComparison(const h5::Object& parent, const Comparison& c);

}  // namespace uavsec

#endif  // UAVSEC_CAMPAIGN_RESULTS_H_
