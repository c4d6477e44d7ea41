#ifndef UAVSEC_IO_COMPARISON_FILE_H_
#define UAVSEC_IO_COMPARISON_FILE_H_

#include <limits>
#include <span>
#include <string>
#include <vector>

#include "uavsec/io/formats.h"
#include "uavsec/io/job_file.h"

// The records of a merged file's comparison/ group (campaign/compare.h computes them) and their
// declared columns: the HDF5 group, the CSV and the JSON of `campaign compare` follow them.
namespace uavsec {

// One row of the statistical comparison: P&T (or the reference) against a benchmark at a point.
struct ComparisonRow {
  int point = 0;
  std::vector<double> sweep;
  std::string reference, benchmark;
  int replications = 0;
  // Mean over replications, 95% half-width. Under an uncertain E (truth_eve_radius_m > 0): the
  // mean over replications and E's drawn positions of the EE conditional on each position
  // (evaluation/eve_ee_bits_per_j), not ee_ergodic at E's nominal position.
  double ee_reference = 0, ee_reference_ci = 0;
  double ee_benchmark = 0, ee_benchmark_ci = 0;
  double diff = 0, diff_ci = 0;  // paired (common random numbers)
  double gain_rel = 0, gain_rel_ci = 0;
  // How diff_ci was obtained, PairedMethodName (statistics.h): "batch means" (one replication,
  // diff_dof = batches - 1), "independent" (one replication without a common batch layout) or
  // "replications" (diff_dof = replications - 1) or, under an uncertain E, "positions": paired
  // position by position (every algorithm's job of a point, truth model and replication draws the
  // same positions) with one replication: over the positions plus the Monte Carlo error they
  // share (Welch-Satterthwaite diff_dof); with more, "replications" over their position means.
  std::string diff_method;
  double diff_dof = 0;
  bool significant = false;  // the CI of the difference excludes 0
  // Practical equivalence (statistics.h, Classify): margin = equivalence_rel x |ee_benchmark|.
  double margin = 0;
  std::string verdict;  // better, worse, equivalent or inconclusive
  double ee_reference_sd_seeds = 0, ee_benchmark_sd_seeds = 0;  // spread over replications
  // Which start won the reference's plan: "own", "benchmark" or "mixed" over replications (empty
  // when not recorded), and the smallest best-own-start / kept bound EE over replications.
  std::string reference_winning_start;
  double reference_own_over_best = std::numeric_limits<double>::quiet_NaN();
  std::string truth_model;     // Truth::Describe() of the row's jobs ("paper": the paper's model)
  double equivalence_rel = 0;  // the comparison's margin relative to |ee_benchmark| (CSV column)
};

// The rows of the bound audit (format::kAuditAttributes), in its order: what the text of
// `campaign compare` prints by name. A row only in the file and the JSON needs no name here.
enum class AuditRow {
  kDesigns,
  kDesignsBoundBelowTruth,
  kSlots,
  kSlotsViolating,
  kMinZU,
  kMinZE,
  kMaxGapU,
  kMaxGapE,
  kMinTruthOverBound,
  kDeterministicSlotsU,
  kDeterministicSlotsE,
  kMaxDeterministicResidual,
  kDesignsNotApplicable,
};

// The bound audit over the designs evaluated under the paper's model: one value per row of
// format::kAuditAttributes. With no such design (designs = 0) its extremes (the rows of a
// minimum or maximum) are NaN (null in JSON).
struct AuditSummary {
  std::vector<double> values;
  double operator[](AuditRow row) const { return values.at(static_cast<size_t>(row)); }
  int Count(AuditRow row) const { return static_cast<int>((*this)[row]); }
};

// The audit's findings under one truth model (evaluation/truth_model), over its designs: under a
// truth model a failing bound is a finding about the paper's model, never a bug (AuditSummary
// counts the paper's model's designs only).
struct TruthFindings {
  std::string truth_model;  // Truth::Describe()
  int designs = 0, designs_with_findings = 0, slots = 0;
  int finding_slots_u = 0, finding_slots_e = 0;  // bound (5) above, (6) below the truth
  double mean_ee_bound_excess = 0;               // bit/J, ee_bound - ee_ergodic over designs
  double max_ee_bound_excess = 0;
  // E's position uncertain: the rows' EEs are over E's positions, the findings above at E's
  // nominal position (job_record.h); over E's drawn positions of those designs, how many have an
  // EE (conditional on the position) below the design's bound EE (9) (by more than kAuditSigmas x
  // JobRecord::eve_ee_shared_stderr, 0 for exact EEs): there the objective the planner maximized
  // overstates the truth.
  bool eve_uncertain = false;
  int positions = 0, positions_below_bound = 0;
};

namespace format {
// The datasets of comparison/ (and, by `csv` position, the CSV's and JSON's row columns).
extern const std::span<const Column<ComparisonRow>> kComparisonColumns;
// The datasets of comparison/truth_findings/, one row per truth model.
extern const std::span<const Column<TruthFindings>> kTruthFindingsColumns;
// How a row of the bound audit combines the values of the designs.
enum class Over { kSum, kMin, kMax };
// A row of the bound audit: an attribute of comparison/ and a member of the JSON's `audit`
// object (named without the `audit_` prefix, or `json`).
struct AuditColumn {
  FormatEntry entry;
  double (*of)(const JobRecord&);  // the design's value (a minimum's: +inf where it has none)
  Over over;
  std::string_view json = "";
};
extern const std::span<const AuditColumn> kAuditAttributes;
// The value of row `row` of `audit` as the row's declared type.
Cell AuditCell(const AuditSummary& audit, size_t row);
// Every row of `audit` as an attribute of `group`.
void WriteAudit(const h5::Object& group, const AuditSummary& audit);
}  // namespace format

}  // namespace uavsec

#endif  // UAVSEC_IO_COMPARISON_FILE_H_
