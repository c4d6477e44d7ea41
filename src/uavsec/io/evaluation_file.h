#ifndef UAVSEC_IO_EVALUATION_FILE_H_
#define UAVSEC_IO_EVALUATION_FILE_H_

#include <string>
#include <vector>

#include "uavsec/io/hdf5_interface.h"
#include "uavsec/sample/evaluate.h"

namespace uavsec {

inline constexpr std::int64_t kEvaluationFormatVersion = 1;

// Writes `ev` as the group "evaluation" under `parent` (replacing one that exists).
// `defaulted_scenario_keys`: keys the design file did not set, which took their defaults; stored
// space-separated as the attribute of that name (empty when none).
void WriteEvaluationGroup(const h5::Object& parent, const Evaluation& ev,
                          const EvaluationOptions& options,
                          const std::vector<std::string>& defaulted_scenario_keys = {});

// Adds (or replaces) the "evaluation" group of the design file at `path`, atomically: the file is
// copied to a temporary, the group written there, and the copy renamed over the original. A
// killed evaluation leaves the design file exactly as it was.
void AddEvaluationToDesignFile(const std::string& path, const Evaluation& ev,
                               const EvaluationOptions& options,
                               const std::vector<std::string>& defaulted_scenario_keys = {});

}  // namespace uavsec

#endif  // UAVSEC_IO_EVALUATION_FILE_H_
