#include "uavsec/io/evaluation_file.h"

#include <filesystem>

#include "uavsec/durable/fault_injection.h"
#include "uavsec/durable/files.h"
#include "uavsec/durable/temporary.h"
#include "uavsec/error.h"
#include "uavsec/h5/hdf5_interface.h"
#include "uavsec/h5/seal.h"

namespace uavsec {
void WriteEvaluationGroup(const h5::Object& parent, const Evaluation& ev,
                          const EvaluationOptions& options, const FeasibilityReport& feasibility,
                          const std::vector<std::string>& defaulted_scenario_keys) {
  if (h5::Exists(parent, "evaluation")) h5::DeleteLink(parent, "evaluation");
  const h5::Object g = h5::CreateGroup(parent, "evaluation");
  EvaluationRecord record{ev, options, feasibility, ""};
  for (const std::string& key : defaulted_scenario_keys) {
    record.defaulted_scenario_keys += (record.defaulted_scenario_keys.empty() ? "" : " ") + key;
  }
  format::WriteFields(g, format::kEvaluationFields, record);
  // The truth model: nothing under the paper's model (absent = the paper's; such files stay as
  // they were before truth models), else its keys (kTruthKeys' names) beside its findings.
  for (const auto& [key, value] : ev.truth_values) h5::WriteAttribute(g, key, value);
}

struct DesignEvaluationUpdate::Copy {
  explicit Copy(const std::string& path)
      : temp(path), copied(durable::CopyFileContents(temp.final_path(), temp)) {}
  durable::TempPath temp;
  durable::FileIdentity copied;
};

DesignEvaluationUpdate::DesignEvaluationUpdate(const std::string& path)
    : copy_(std::make_unique<Copy>(path)) {}

DesignEvaluationUpdate::~DesignEvaluationUpdate() = default;

const std::string& DesignEvaluationUpdate::copy_path() const { return copy_->temp.path(); }

void DesignEvaluationUpdate::Commit(const Evaluation& ev, const EvaluationOptions& options,
                                    const FeasibilityReport& feasibility,
                                    const std::vector<std::string>& defaulted_scenario_keys) {
  durable::MaybeInjectFault("before-flush");
  {
    h5::Object root = h5::OpenFile(copy_->temp.path(), /*writable=*/true, copy_->temp.shown_as());
    WriteEvaluationGroup(root, ev, options, feasibility, defaulted_scenario_keys);
    seal::SealFile(root);
    h5::FlushFile(root);
    h5::CloseFile(root);
  }
  // A script that re-planned under the same name meanwhile: its design must not receive this
  // evaluation, and must not be replaced by the old one.
  if (!(durable::IdentityOf(copy_->temp.final_path()) == copy_->copied)) {
    throw FileError("'" + copy_->temp.shown_as() +
                    "' changed while it was being evaluated; it is left "
                    "as it is now (evaluate it again)");
  }
  copy_->temp.Publish();
}

}  // namespace uavsec
