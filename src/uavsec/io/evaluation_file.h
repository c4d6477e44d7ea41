#ifndef UAVSEC_IO_EVALUATION_FILE_H_
#define UAVSEC_IO_EVALUATION_FILE_H_

#include <string>

#include "uavsec/io/hdf5_interface.h"
#include "uavsec/sample/evaluate.h"

namespace uavsec {

// 2: batch means (ee_batch_bits_per_j, batch_samples) replace the per-chunk ee_chunk_bits_per_j;
// the audit counts deterministic slots apart and records whether it was applicable.
inline constexpr std::int64_t kEvaluationFormatVersion = 2;

// Writes `ev` as the group "evaluation" under `parent` (replacing one that exists).
void WriteEvaluationGroup(const h5::Object& parent, const Evaluation& ev,
                          const EvaluationOptions& options);

// Adds (or replaces) the "evaluation" group of the design file at `path`, atomically: the file is
// copied to a temporary, the group written there, and the copy renamed over the original. A
// killed evaluation leaves the design file exactly as it was.
void AddEvaluationToDesignFile(const std::string& path, const Evaluation& ev,
                               const EvaluationOptions& options);

}  // namespace uavsec

#endif  // UAVSEC_IO_EVALUATION_FILE_H_
