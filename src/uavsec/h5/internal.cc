#include "uavsec/h5/internal.h"

#include <fcntl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>

#include "uavsec/error.h"
#include "uavsec/text.h"

namespace uavsec::h5 {

// Set when a file could not be closed (a full disk): libhdf5 1.10 then keeps a half-closed file
// in its table, and its shutdown dereferences it (SIGSEGV in H5F__close_cb).
std::atomic<bool> g_close_failed{false};

namespace {

// HDF5 prints its error stack to stderr by default; uavsec reports errors itself. The library's
// own at-exit shutdown is replaced by one that is skipped after a failed close (the process is
// exiting; there is nothing left to write).
const bool kSilenced = [] {
  H5dont_atexit();
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  std::atexit([] {
    if (!g_close_failed.load()) H5close();
  });
  return true;
}();

}  // namespace

// A thread-safe HDF5 keeps the error-printing setting per thread: every thread that opens or
// creates a file (campaign jobs run on OpenMP threads) switches it off for itself first.
void SilenceThisThread() {
  (void)kSilenced;
  thread_local const bool silenced = H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr) >= 0;
  (void)silenced;
}

// The innermost description on HDF5's error stack (where the failure was detected), with the
// system's reason when HDF5 gives one: "file write failed: no space left on device".
std::string LibraryReason() {
  std::string innermost;
  auto visit = [](unsigned n, const H5E_error2_t* e, void* out) -> herr_t {
    if (n == 0 && e->desc) *static_cast<std::string*>(out) = e->desc;
    return 0;
  };
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, visit, &innermost);
  H5Eclear2(H5E_DEFAULT);
  if (innermost.empty()) return "";
  if (innermost.empty()) return "";
  const auto message = innermost.find("error message = '");
  std::string reason = innermost;
  if (message != std::string::npos) {
    const auto begin = message + 17;
    const auto close = innermost.find('\'', begin);
    const std::string system = innermost.substr(begin, close - begin);
    std::string what = innermost.substr(0, innermost.find_first_of(",:"));
    reason = what + ": " + text::LowercaseFirst(system);
  }
  if (innermost.starts_with("truncated file")) {
    // "truncated file: eof = ..., sblock->base_addr = ...": "sblock" is no lock.
    return "the file is truncated (" + innermost + ")";
  }
  if (innermost.find("lock") != std::string::npos) {
    reason +=
        " (on NFS or Lustre, where file locking may be unsupported, set "
        "HDF5_USE_FILE_LOCKING=FALSE)";
  }
  if (innermost.find("Fletcher32") != std::string::npos ||
      innermost.find("checksum") != std::string::npos) {
    reason = "checksum mismatch: the file is corrupted (" + innermost + ")";
  }
  return reason;
}

[[noreturn]] void Fail(const std::string& what) { throw FileError("HDF5: " + what); }

// Throws ResourceError when the process cannot open one more file (ulimit -n): an HDF5 call that
// failed for it would otherwise read as a damaged file, which a user might delete.
void RequireFreeDescriptor(const std::string& what) {
  const int fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  if (fd >= 0) {
    ::close(fd);
    return;
  }
  if (errno != EMFILE) return;
  H5Eclear2(H5E_DEFAULT);
  struct rlimit limit = {};
  ::getrlimit(RLIMIT_NOFILE, &limit);
  throw ResourceError(what + ": too many open files (the open-file limit, ulimit -n, is " +
                      std::to_string(limit.rlim_cur) + ")");
}

// A failed HDF5 call: the message plus HDF5's own reason.
[[noreturn]] void FailCall(const std::string& what) {
  RequireFreeDescriptor(what);
  const std::string reason = LibraryReason();
  Fail(reason.empty() ? what : what + ": " + reason);
}

hid_t Check(hid_t id, const std::string& what) {
  if (id < 0) FailCall(what);
  return id;
}

void Check(herr_t status, const std::string& what) {
  if (status < 0) FailCall(what);
}

// Fixed-length strings: variable-length ones live in the global heap, whose corruption makes
// libhdf5 1.10 loop forever.
ScopedId FixedStringType(size_t size) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, std::max<size_t>(size, 1));
  H5Tset_strpad(type, H5T_STR_NULLPAD);
  H5Tset_cset(type, H5T_CSET_UTF8);
  return ScopedId{type, H5Tclose};
}

ScopedId VariableStringType() {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  return ScopedId{type, H5Tclose};
}

// The file's size in bytes: no object of an uncompressed file can hold more.
std::uint64_t FileSizeOf(const Object& obj) {
  const hid_t file = H5Iget_file_id(obj.id());
  if (file < 0) FailCall("cannot find the file of " + obj.path());
  const ScopedId closer{file, H5Fclose};
  hsize_t size = 0;
  Check(H5Fget_filesize(file, &size), "cannot get the size of " + obj.path());
  return size;
}

// Number of elements of a dataspace, refused when it could not fit in the file.
std::uint64_t BoundedCount(const Object& obj, hid_t space, size_t element_bytes,
                           const std::string& what) {
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  if (n < 0) FailCall("cannot read the shape of " + what + " of " + obj.path());
  const auto count = static_cast<std::uint64_t>(n);
  if (element_bytes == 0 || count > FileSizeOf(obj) / std::max<size_t>(element_bytes, 1) + 1) {
    Fail(what + " of " + obj.path() + " claims " + std::to_string(count) + " elements of " +
         std::to_string(element_bytes) + " bytes, more than the file holds: it is corrupted");
  }
  return count;
}

// An external (or user-defined) link leads into another file, which could change while uavsec
// reads it and which evaluate's copy of the file does not hold; hard and soft links stay inside.
void RequireLinkInFile(const Object& parent, const std::string& name) {
  if (name == ".") return;
  H5L_info_t info;
  Check(H5Lget_info(parent.id(), name.c_str(), &info, H5P_DEFAULT),
        "cannot look up '" + name + "' in " + parent.path());
  if (info.type != H5L_TYPE_HARD && info.type != H5L_TYPE_SOFT) {
    Fail("'" + name + "' in " + parent.path() +
         " is a link to another file: uavsec reads only objects the file itself holds");
  }
}

namespace {

// A dataset whose values live in another file (external storage, a virtual dataset) could
// change while uavsec reads it, unseen by the checksums and by evaluate's copy of the file.
void RequireDataInFile(const Object& parent, const std::string& name, hid_t set) {
  const ScopedId dcpl{
      Check(H5Dget_create_plist(set), "cannot read dataset '" + name + "' of " + parent.path()),
      H5Pclose};
  const char* kind = H5Pget_layout(dcpl.id) == H5D_VIRTUAL ? "a virtual dataset"
                     : H5Pget_external_count(dcpl.id) != 0 ? "external storage"
                                                           : nullptr;
  if (kind) {
    Fail("dataset '" + name + "' of " + parent.path() + " keeps its values in another file (" +
         kind + "): uavsec reads only data the file itself holds");
  }
}

}  // namespace

ScopedId OpenDataset(const Object& parent, const std::string& name) {
  if (!Exists(parent, name)) Fail(parent.path() + " has no dataset '" + name + "'");
  ScopedId set{Check(H5Dopen2(parent.id(), name.c_str(), H5P_DEFAULT),
                     "cannot open dataset '" + name + "' in " + parent.path()),
               H5Dclose};
  RequireDataInFile(parent, name, set.id);
  return set;
}

std::vector<std::uint64_t> DatasetDims(hid_t set, const std::string& what) {
  const ScopedId space{Check(H5Dget_space(set), "cannot read the shape of " + what), H5Sclose};
  const int rank = H5Sget_simple_extent_ndims(space.id);
  if (rank < 0 || rank > H5S_MAX_RANK) FailCall("cannot read the shape of " + what);
  std::vector<hsize_t> d(rank);
  if (rank > 0 && H5Sget_simple_extent_dims(space.id, d.data(), nullptr) < 0) {
    FailCall("cannot read the shape of " + what);
  }
  return {d.begin(), d.end()};
}

// Element count of a dataset, checked against the file's size before anything is allocated.
std::uint64_t DatasetCount(const Object& parent, hid_t set, size_t element_bytes,
                           const std::string& name) {
  const ScopedId space{Check(H5Dget_space(set),
                             "cannot read the shape of dataset '" + name + "' in " + parent.path()),
                       H5Sclose};
  return BoundedCount(parent, space.id, element_bytes, "dataset '" + name + "'");
}

// Reads a dataset, naming a checksum mismatch as such.
void ReadAll(const Object& parent, hid_t set, hid_t mem_type, void* out, const std::string& name) {
  Check(H5Dread(set, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out),
        "cannot read dataset '" + name + "' of " + parent.path());
}

// The 1.10 format: checksummed metadata, single-chunk and fixed-array chunk indices (no v1
// B-trees, which have no checksum).
ScopedId FileAccess() {
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_libver_bounds(fapl, H5F_LIBVER_V110, H5F_LIBVER_LATEST);
  return ScopedId{fapl, H5Pclose};
}

// Links and attributes stay in the (checksummed) object header: libhdf5 1.10 stores more than 8
// of them in a fractal heap whose blocks carry no checksum, and crashes on a corrupted one.
// Creating a link in a compact group costs O(links), so groups of more than 1000 children
// (merged campaigns of more than 1000 jobs) fall back to the heap: 1000 cost 0.3 s, 3000 8 s.
// Attributes larger than 64 KiB go to the heap too (HDF5 requires it).
constexpr unsigned kMaxCompactLinks = 1000, kMaxCompactAttributes = 65535;

void KeepCompact(hid_t plist) {
  H5Pset_link_phase_change(plist, kMaxCompactLinks, 0);
  H5Pset_attr_phase_change(plist, kMaxCompactAttributes, 0);
}

ScopedId FileCreation() {
  const hid_t fcpl = H5Pcreate(H5P_FILE_CREATE);
  KeepCompact(fcpl);
  return ScopedId{fcpl, H5Pclose};
}

}  // namespace uavsec::h5
