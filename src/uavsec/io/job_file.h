#ifndef UAVSEC_IO_JOB_FILE_H_
#define UAVSEC_IO_JOB_FILE_H_

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "uavsec/h5/hdf5_interface.h"
#include "uavsec/io/design_file.h"
#include "uavsec/io/formats.h"
#include "uavsec/model/design.h"

namespace uavsec {

// What the merge and the comparison need of one job, read from a job file or a merged job group.
struct JobRecord {
  int id = -1, point = -1, replication = -1;
  std::string algorithm, status, failure_reason, campaign_hash;
  std::vector<double> sweep;  // values of the campaign's sweep keys at the point
  bool evaluated = false;
  double ee_bound = 0, ee_exact = 0, ee_ergodic = 0, ee_ergodic_stderr = 0, energy_j = 0;
  // Degrees of freedom of ee_ergodic_stderr (ErgodicEeDof of evaluation/samples).
  double ee_ergodic_dof = std::numeric_limits<double>::infinity();
  // The evaluation's 95% CI of the ergodic EE as it recorded it (NaN: not evaluated).
  double ee_ergodic_ci95_low = std::numeric_limits<double>::quiet_NaN();
  double ee_ergodic_ci95_high = std::numeric_limits<double>::quiet_NaN();
  double solve_time_s = std::numeric_limits<double>::quiet_NaN();  // NaN: not planned
  double max_gap_u = 0, max_gap_e = 0;
  int slots = 0, converged = 0;
  int iterations = -1;      // BCD iterations of the kept start (-1: no plan)
  std::string termination;  // of the plan (empty: no plan)
  // Batch means for paired comparisons and the samples per slot of each batch (evaluate.h); an
  // evaluation of format 1 stores one batch per full chunk.
  Eigen::VectorXd ee_batches, batch_samples;
  // P&T: whether its own start or a benchmark design as a start won ("own", "benchmark"; empty
  // for other algorithms), and the best own start's bound EE over the design's.
  std::string winning_start_kind;
  double own_start_over_best = std::numeric_limits<double>::quiet_NaN();
  // The truth model evaluated under (evaluation/truth_model; "paper" when absent) and, under any
  // other, the audit's findings: the number of finding slots of bound (5) and (6), and by how
  // much the bound EE overstates the true EE (evaluate.h).
  std::string truth_model = "paper";
  int finding_slots_u = 0, finding_slots_e = 0;
  double ee_bound_excess = 0;
  // E's position uncertain (truth_eve_radius_m > 0): ee_ergodic is at E's nominal position; the
  // EE over E's positions is evaluation/eve_ee_*: E's drawn positions and the EE conditional on
  // each (empty otherwise).
  bool eve_uncertain = false;
  Eigen::VectorXd eve_x_m, eve_y_m, eve_ee;
  // The Monte Carlo error the positions' EEs share: 0 where they are exact (files with
  // eve_ee_worst_bits_per_j), else that at E's nominal position (ee_ergodic_stderr, older files).
  double eve_ee_shared_stderr = 0;
  // The evaluation group's attributes (format::kEvaluationFormat); empty: not evaluated. The
  // summary columns and the bound audit that take an evaluation's value name it in their tables.
  format::Values evaluation;
  bool IsTruthModel() const { return truth_model != "paper"; }
};
// Throws FileError unless a job's contents (a job file's root or a merged file's job group,
// already verified: h5::VerifyContents) are what its writer made: the job format and its known
// versions (of the job and its evaluation), CheckDesignAttributes, the shapes of CheckJobShapes,
// a feasible design whose stored EEs and energy follow from it, a design and an evaluation group
// for a job with status ok, an ergodic EE, its stderr and CI that follow from the per-slot rates
// and stderrs, a fixed count's samples and batch layout, and audit summaries that follow from the
// per-slot z scores. Catches edits that keep the checksums.
// `where` names the job in messages ("job file 'jobs/job-000001.h5'").
void CheckJobContents(const h5::Object& job, const std::string& where);
// Throws FileError unless the EEs and energy `obj` (a design's or job's root) stores beside its
// design follow from it to rounding (those present, unless `required`); returns them recomputed.
DesignMetrics CheckStoredDesignMetrics(const h5::Object& obj, const DesignFile& design,
                                       const std::string& where, bool required);
// Throws FileError unless the enumerated attributes of a design or job hold values its writer
// writes: a registered algorithm, a termination name, converged 0 or 1 (the last two if present).
void CheckDesignAttributes(const h5::Object& obj, const std::string& where);
// Shapes of a job's datasets against its own n_slots (a job that failed before planning has
// none): q_m N+1 x 2, every per-slot dataset N. Throws FileError.
void CheckJobShapes(const h5::Object& job);
JobRecord ReadJobRecord(const h5::Object& obj, const std::vector<std::string>& sweep_keys);

namespace format {
// The columns of a merged file's summary/, one row per merged job.
extern const std::span<const Column<JobRecord>> kSummaryColumns;
}  // namespace format

}  // namespace uavsec

#endif  // UAVSEC_IO_JOB_FILE_H_
