#ifndef UAVSEC_H5_VERIFY_H_
#define UAVSEC_H5_VERIFY_H_

// The integrity walker: HDF5 checks its checksums only on what is read, so a reader that trusts a
// file reads all of it first. Refuses what would take a read outside the file (external links,
// external storage, virtual datasets) and what libhdf5 1.10 itself would misread (unchecked global
// heap collections, dangling dimension-scale references).

#include "uavsec/h5/hdf5_interface.h"

namespace uavsec::h5 {

// Reads every attribute and every dataset below `root` (its whole file when `root` is a file):
// throws FileError at the first checksum mismatch, unreadable object or size the file cannot
// hold. What a reader that trusts a file calls first.
void VerifyContents(const Object& root);

}  // namespace uavsec::h5

#endif  // UAVSEC_H5_VERIFY_H_
