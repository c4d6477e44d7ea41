#ifndef UAVSEC_H5_ATOMIC_FILE_H_
#define UAVSEC_H5_ATOMIC_FILE_H_

// HDF5 files published whole: durable::TempPath's temporary, created as an HDF5 file.

#include <string>

#include "uavsec/durable/temporary.h"
#include "uavsec/h5/hdf5_interface.h"

namespace uavsec::h5 {

// Creates the HDF5 file at `temp`'s name exclusively (H5F_ACC_EXCL), taking new names while
// something holds it (durable::TempPath::AvoidTakenName); the Object is named temp.shown_as().
Object CreateExclusively(durable::TempPath& temp);

// Writes a file under a temporary name in the same directory and publishes it with
// fsync + rename + fsync(directory): readers see either no file or the complete one, and a
// process killed before Commit() leaves only the temporary, never `final_path`.
class AtomicFile {
 public:
  explicit AtomicFile(const std::string& final_path);
  ~AtomicFile();  // removes the temporary unless committed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  const Object& root() const { return file_; }
  const std::string& temp_path() const { return temp_.path(); }
  void Commit();

 private:
  durable::TempPath temp_;
  Object file_;
};

}  // namespace uavsec::h5

#endif  // UAVSEC_H5_ATOMIC_FILE_H_
