#ifndef UAVSEC_H5_INTERNAL_H_
#define UAVSEC_H5_INTERNAL_H_

// What the storage layer's own files share (hdf5_interface.cc, dataset.cc, verify.cc,
// atomic_file.cc): HDF5's errors as FileError, scoped identifiers, the property lists of the
// checksummed format, and the checks that keep every read inside the file and within its size.
// It includes hdf5.h: nothing outside src/uavsec/h5/ includes it.

#include <hdf5.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "uavsec/h5/hdf5_interface.h"

namespace uavsec::h5 {

// Set when a file could not be closed (see internal.cc); Exit() then skips libhdf5's shutdown.
extern std::atomic<bool> g_close_failed;

// Switches HDF5's printing of its error stack off for the calling thread.
void SilenceThisThread();

// Errors: Fail throws FileError("HDF5: " + what); FailCall adds HDF5's own reason (LibraryReason)
// and throws ResourceError when the open-file limit is the cause (RequireFreeDescriptor); Check
// calls FailCall for a negative identifier or status.
std::string LibraryReason();
[[noreturn]] void Fail(const std::string& what);
void RequireFreeDescriptor(const std::string& what);
[[noreturn]] void FailCall(const std::string& what);
hid_t Check(hid_t id, const std::string& what);
void Check(herr_t status, const std::string& what);

// Closes an HDF5 identifier with its own close function when it goes out of scope.
struct ScopedId {
  hid_t id;
  herr_t (*close)(hid_t);
  ~ScopedId() {
    if (id >= 0) close(id);
  }
};

// String types of attributes and datasets.
// What the type of an attribute or dataset holds (TypeClass).
TypeClass ClassOf(hid_t type);
ScopedId FixedStringType(size_t size);
ScopedId VariableStringType();

// Bounds: the file's size, and a dataspace's element count refused beyond it.
std::uint64_t FileSizeOf(const Object& obj);
std::uint64_t BoundedCount(const Object& obj, hid_t space, size_t element_bytes,
                           const std::string& what);

// Objects inside the file: links that stay in it, datasets whose values it holds.
void RequireLinkInFile(const Object& parent, const std::string& name);
ScopedId OpenDataset(const Object& parent, const std::string& name);
std::vector<std::uint64_t> DatasetDims(hid_t set, const std::string& what);
std::uint64_t DatasetCount(const Object& parent, hid_t set, size_t element_bytes,
                           const std::string& name);
void ReadAll(const Object& parent, hid_t set, hid_t mem_type, void* out, const std::string& name);

// Property lists: the 1.10 file format, links and attributes kept in the object header.
ScopedId FileAccess();
void KeepCompact(hid_t plist);
ScopedId FileCreation();

}  // namespace uavsec::h5

#endif  // UAVSEC_H5_INTERNAL_H_
