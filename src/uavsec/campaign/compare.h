#ifndef UAVSEC_CAMPAIGN_COMPARE_H_
#define UAVSEC_CAMPAIGN_COMPARE_H_

#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "uavsec/io/comparison_file.h"
#include "uavsec/io/job_file.h"

namespace uavsec {

// Default practical-equivalence margin, relative to the benchmark's EE: ten times the planner's
// stopping threshold epsilon = 1e-4 on the fractional EE increase, i.e. differences the planner
// itself does not resolve (different starts move a design's EE by more than this).
inline constexpr double kDefaultEquivalenceRel = 1e-3;

struct Comparison {
  std::vector<std::string> sweep_keys;
  double equivalence_rel = kDefaultEquivalenceRel;
  std::vector<ComparisonRow> rows;
  AuditSummary audit;                   // designs evaluated under the paper's model
  std::vector<TruthFindings> findings;  // per truth model, in job order (none without)
  std::vector<int> jobs_not_compared;   // failed or not evaluated: in no row
  // SelectRows kept some rows: `findings` are those of the kept rows' truth models (each still
  // over every design of the file under it), `audit` is the whole file's.
  bool selected = false;
  bool truth_models = false;  // some job is under a truth model (findings may be filtered away)
  // Presentation (report.cc): aligned text, CSV, and one line per scenario point and reference
  // (each benchmark's gain with its 95% CI and the verdict). A truth key the row's truth model
  // leaves absent (the paper's model: NaN in `sweep`) is an empty cell in the text and the CSV
  // (null in the JSON of `campaign compare --json`), never "nan". Not 0 for truth_eve_radius_m:
  // a union truth sweep has both the model without the key and the one with radius 0 (runs
  // apart, the same numbers), and the rows must stay distinct.
  std::string Table() const;
  std::string Csv() const;
  std::string Summary() const;
};

// The rows that satisfy every `KEY=VALUE` of `where` (all of them when it is empty): KEY is a
// sweep key (VALUE a number, matched to 1e-9 relative, or `paper` for a truth key a model leaves
// absent, NaN in the rows) or `algorithm` (VALUE an algorithm name,
// matching rows where it is the reference or the benchmark). An unknown key, a malformed term or
// a value that matches no row is an InputError naming the allowed keys or values.
Comparison SelectRows(const Comparison& c, const std::vector<std::string>& where);

// The registry's reference algorithms (P&T, P&T-exact), and whether `reference` is compared
// against `benchmark` (AlgorithmInfo::compared_with: P&T against the benchmarks, P&T-exact
// against P&T only; compared_with_imported: P&T against a campaign's imported designs, the names
// the registry does not hold).
std::vector<std::string> ReferenceAlgorithms();
bool IsComparedPair(const std::string& reference, const std::string& benchmark);

// Compares every reference algorithm against the others it is paired with, point by point, from
// the jobs of a merged file: every replication that has both algorithms evaluated counts.
// `equivalence_rel` >= 0 sets the practical-equivalence margin of the verdicts.
Comparison CompareJobs(const std::vector<JobRecord>& jobs,
                       const std::vector<std::string>& sweep_keys,
                       double equivalence_rel = kDefaultEquivalenceRel);
Comparison CompareMergedFile(const std::string& path,
                             double equivalence_rel = kDefaultEquivalenceRel);

}  // namespace uavsec

#endif  // UAVSEC_CAMPAIGN_COMPARE_H_
