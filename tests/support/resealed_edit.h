#ifndef UAVSEC_TESTS_SUPPORT_RESEALED_EDIT_H_
#define UAVSEC_TESTS_SUPPORT_RESEALED_EDIT_H_

#include <string>

#include "uavsec/h5/hdf5_interface.h"
#include "uavsec/h5/seal.h"

namespace uavsec::testing {

// A uavsec file opened for an edit that a reader's own checks must catch, behind the content
// seal: resealed when it goes out of scope, as a forger who recomputes the seal would (it is no
// signature). Converts to the file's root object.
class ResealedEdit {
 public:
  explicit ResealedEdit(const std::string& path) : file_(h5::OpenFile(path, /*writable=*/true)) {}
  ~ResealedEdit() { seal::SealFile(file_); }
  ResealedEdit(const ResealedEdit&) = delete;
  ResealedEdit& operator=(const ResealedEdit&) = delete;
  operator const h5::Object&() const { return file_; }  // NOLINT: used as the file it edits
  const h5::Object& root() const { return file_; }

 private:
  h5::Object file_;
};

}  // namespace uavsec::testing

#endif  // UAVSEC_TESTS_SUPPORT_RESEALED_EDIT_H_
