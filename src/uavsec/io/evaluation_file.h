#ifndef UAVSEC_IO_EVALUATION_FILE_H_
#define UAVSEC_IO_EVALUATION_FILE_H_

#include <string>

#include "uavsec/io/hdf5_interface.h"
#include "uavsec/model/feasibility.h"
#include "uavsec/sample/evaluate.h"

namespace uavsec {

inline constexpr std::int64_t kEvaluationFormatVersion = 1;

// Writes `ev` as the group "evaluation" under `parent` (replacing one that exists), with
// `design_feasible` (1/0) and, for an infeasible design (evaluate --allow-infeasible), its
// violations as columns violation_constraint, violation_slot, violation_value, violation_limit.
void WriteEvaluationGroup(const h5::Object& parent, const Evaluation& ev,
                          const EvaluationOptions& options, const FeasibilityReport& feasibility);

// Adds (or replaces) the "evaluation" group of the design file at `path`, atomically: the file is
// copied to a temporary, the group written there, and the copy renamed over the original. A
// killed evaluation leaves the design file exactly as it was.
void AddEvaluationToDesignFile(const std::string& path, const Evaluation& ev,
                               const EvaluationOptions& options,
                               const FeasibilityReport& feasibility);

}  // namespace uavsec

#endif  // UAVSEC_IO_EVALUATION_FILE_H_
