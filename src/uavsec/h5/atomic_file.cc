#include "uavsec/h5/atomic_file.h"

#include "uavsec/durable/fault_injection.h"
#include "uavsec/durable/temporary.h"
#include "uavsec/h5/internal.h"
#include "uavsec/h5/seal.h"

namespace uavsec::h5 {

Object CreateExclusively(durable::TempPath& temp) {
  SilenceThisThread();
  const ScopedId fapl = FileAccess(), fcpl = FileCreation();
  // A failed H5Fcreate may leave its file behind, which the TempPath removes: a taken name is
  // therefore avoided beforehand, and H5F_ACC_EXCL (open with O_CREAT | O_EXCL, which never
  // follows a symbolic link) refuses one planted in between.
  temp.AvoidTakenName();
  return Object(Check(H5Fcreate(temp.path().c_str(), H5F_ACC_EXCL, fcpl.id, fapl.id),
                      "cannot create '" + temp.path() + "'"),
                temp.shown_as());
}

AtomicFile::AtomicFile(const std::string& final_path)
    : temp_(final_path), file_(CreateExclusively(temp_)) {}

AtomicFile::~AtomicFile() { file_.Close(); }

void AtomicFile::Commit() {
  seal::SealFile(file_);
  durable::MaybeInjectFault("before-flush");
  FlushFile(file_);
  CloseFile(file_);
  temp_.Publish();
}

}  // namespace uavsec::h5
