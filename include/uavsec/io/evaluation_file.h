#ifndef UAVSEC_IO_EVALUATION_FILE_H_
#define UAVSEC_IO_EVALUATION_FILE_H_

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "uavsec/h5/hdf5_interface.h"
#include "uavsec/io/formats.h"
#include "uavsec/model/feasibility.h"
#include "uavsec/sample/evaluate.h"

namespace uavsec {

// 2: checksummed HDF5 1.10 format with Fletcher32 datasets and fixed-length strings; batch means
// (ee_batch_bits_per_j, batch_samples) replace the per-chunk ee_chunk_bits_per_j; the audit
// counts deterministic slots apart and records whether it was applicable.
inline constexpr std::int64_t kEvaluationFormatVersion = 3;

// What the evaluation/ group holds: the evaluation, its settings, the design's feasibility and
// the scenario keys the design file did not set (space-separated).
struct EvaluationRecord {
  const Evaluation& ev;
  const EvaluationOptions& options;
  const FeasibilityReport& feasibility;
  std::string defaulted_scenario_keys;
};

namespace format {
// The objects of the evaluation/ group.
extern const std::span<const Field<EvaluationRecord>> kEvaluationFields;
}  // namespace format

// Writes `ev` as the group "evaluation" under `parent` (replacing one that exists), with
// `design_feasible` (1/0) and, for an infeasible design (evaluate --allow-infeasible), its
// violations as columns violation_constraint, violation_slot, violation_value, violation_limit.
// `defaulted_scenario_keys`: keys the design file did not set, which took their defaults; stored
// space-separated as the attribute of that name (empty when none).
void WriteEvaluationGroup(const h5::Object& parent, const Evaluation& ev,
                          const EvaluationOptions& options, const FeasibilityReport& feasibility,
                          const std::vector<std::string>& defaulted_scenario_keys = {});

// Adds (or replaces) the "evaluation" group of the design file at `path`, atomically and with
// exactly the design it was computed from: the file is copied to a temporary first and the
// design is read from that copy (copy_path()); Commit() writes the group into the copy and
// renames it over the original only if the original is still the file that was copied (same
// device, inode, size, modification time and content), else it removes the copy and throws
// FileError "... changed while it was being evaluated". A killed evaluation leaves the design
// file exactly as it was.
class DesignEvaluationUpdate {
 public:
  explicit DesignEvaluationUpdate(const std::string& path);
  ~DesignEvaluationUpdate();
  const std::string& copy_path() const;
  void Commit(const Evaluation& ev, const EvaluationOptions& options,
              const FeasibilityReport& feasibility,
              const std::vector<std::string>& defaulted_scenario_keys = {});

 private:
  // The temporary copy and the identity of what was copied, behind a pointer: they are
  // durable/'s types, which are not installed.
  struct Copy;
  std::unique_ptr<Copy> copy_;
};

}  // namespace uavsec

#endif  // UAVSEC_IO_EVALUATION_FILE_H_
