#include "uavsec/io/hdf5_interface.h"

#include <dirent.h>
#include <fcntl.h>
#include <hdf5.h>
#include <hdf5_hl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <optional>
#include <random>

#include "uavsec/error.h"
#include "uavsec/text.h"

namespace uavsec::h5 {
namespace {

namespace fs = std::filesystem;

// Set when a file could not be closed (a full disk): libhdf5 1.10 then keeps a half-closed file
// in its table, and its shutdown dereferences it (SIGSEGV in H5F__close_cb).
std::atomic<bool> g_close_failed{false};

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

// A thread-safe HDF5 keeps the error-printing setting per thread: every thread that opens or
// creates a file (campaign jobs run on OpenMP threads) switches it off for itself first.
void SilenceThisThread() {
  (void)kSilenced;
  thread_local const bool silenced = H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr) >= 0;
  (void)silenced;
}

std::string Lowercase(std::string s) {
  if (!s.empty()) s[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(s[0])));
  return s;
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
  const auto message = innermost.find("error message = '");
  std::string reason = innermost;
  if (message != std::string::npos) {
    const auto begin = message + 17;
    const auto close = innermost.find('\'', begin);
    const std::string system = innermost.substr(begin, close - begin);
    std::string what = innermost.substr(0, innermost.find_first_of(",:"));
    reason = what + ": " + Lowercase(system);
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

// Closes an HDF5 identifier with its own close function when it goes out of scope.
struct ScopedId {
  hid_t id;
  herr_t (*close)(hid_t);
  ~ScopedId() {
    if (id >= 0) close(id);
  }
};

hid_t MakeSpace(const std::vector<std::uint64_t>& dims) {
  if (dims.empty()) return H5Screate(H5S_SCALAR);
  std::vector<hsize_t> d(dims.begin(), dims.end());
  return H5Screate_simple(static_cast<int>(d.size()), d.data(), nullptr);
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

void WriteAttributeRaw(const Object& obj, const std::string& name, hid_t mem_type, hid_t file_type,
                       const void* value) {
  if (H5Aexists(obj.id(), name.c_str()) > 0) {
    Check(H5Adelete(obj.id(), name.c_str()),
          "cannot replace attribute '" + name + "' of " + obj.path());
  }
  const ScopedId space{H5Screate(H5S_SCALAR), H5Sclose};
  const ScopedId attr{
      Check(H5Acreate2(obj.id(), name.c_str(), file_type, space.id, H5P_DEFAULT, H5P_DEFAULT),
            "cannot create attribute '" + name + "' on " + obj.path()),
      H5Aclose};
  Check(H5Awrite(attr.id, mem_type, value),
        "cannot write attribute '" + name + "' of " + obj.path());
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

// Opens a scalar attribute (one element: reading more would overrun the caller's buffer).
ScopedId OpenAttribute(const Object& obj, const std::string& name) {
  const htri_t exists = H5Aexists(obj.id(), name.c_str());
  if (exists < 0) FailCall("cannot look up attribute '" + name + "' of " + obj.path());
  if (exists == 0) Fail(obj.path() + " has no attribute '" + name + "'");
  ScopedId attr{Check(H5Aopen(obj.id(), name.c_str(), H5P_DEFAULT),
                      "cannot open attribute '" + name + "' of " + obj.path()),
                H5Aclose};
  const ScopedId space{Check(H5Aget_space(attr.id), "cannot read attribute '" + name + "'"),
                       H5Sclose};
  if (H5Sget_simple_extent_npoints(space.id) != 1) {
    Fail("attribute '" + name + "' of " + obj.path() + " is not a single value");
  }
  return attr;
}

// One chunk holding the whole dataset (rows capped so a chunk stays below 8 MiB), with the
// Fletcher32 checksum. Empty datasets stay contiguous: a chunk cannot have size 0.
ScopedId DatasetCreation(const std::vector<std::uint64_t>& dims, size_t element_bytes) {
  const ScopedId dcpl_owner{H5Pcreate(H5P_DATASET_CREATE), H5Pclose};
  H5Pset_attr_phase_change(dcpl_owner.id, 65535, 0);  // see KeepCompact
  std::uint64_t count = 1;
  for (auto d : dims) count *= d;
  if (!dims.empty() && count > 0) {
    std::vector<hsize_t> chunk(dims.begin(), dims.end());
    const std::uint64_t row_bytes = count / dims[0] * element_bytes;
    chunk[0] = std::max<hsize_t>(1, std::min<hsize_t>(dims[0], (8u << 20) / row_bytes));
    Check(H5Pset_chunk(dcpl_owner.id, static_cast<int>(chunk.size()), chunk.data()),
          "cannot set chunking");
    Check(H5Pset_fletcher32(dcpl_owner.id), "cannot set the Fletcher32 filter");
  }
  const hid_t copy = H5Pcopy(dcpl_owner.id);
  return ScopedId{copy, H5Pclose};
}

void WriteUnits(const Object& parent, const std::string& name, const std::string& units) {
  if (units.empty()) return;
  const Object handle(Check(H5Oopen(parent.id(), name.c_str(), H5P_DEFAULT),
                            "cannot open dataset '" + name + "' in " + parent.path()),
                      parent.path() + "/" + name);
  WriteAttribute(handle, "units", units);
}

template <typename T>
void WriteNumericDataset(const Object& parent, const std::string& name, const std::vector<T>& data,
                         const std::vector<std::uint64_t>& dims, const std::string& units,
                         hid_t type) {
  std::uint64_t count = 1;
  for (auto d : dims) count *= d;
  if (count != data.size()) Fail("dataset '" + name + "': shape does not match data size");
  if (Exists(parent, name)) DeleteLink(parent, name);
  const ScopedId space{MakeSpace(dims), H5Sclose};
  const ScopedId dcpl = DatasetCreation(dims, sizeof(T));
  {
    const ScopedId set{Check(H5Dcreate2(parent.id(), name.c_str(), type, space.id, H5P_DEFAULT,
                                        dcpl.id, H5P_DEFAULT),
                             "cannot create dataset '" + name + "' in " + parent.path()),
                       H5Dclose};
    if (count > 0) {
      Check(H5Dwrite(set.id, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()),
            "cannot write dataset '" + name + "' in " + parent.path());
    }
  }
  WriteUnits(parent, name, units);
}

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

}  // namespace

Object::Object(Object&& other) noexcept : id_(other.id_), path_(std::move(other.path_)) {
  other.id_ = -1;
}

Object& Object::operator=(Object&& other) noexcept {
  if (this != &other) {
    Close();
    id_ = other.id_;
    path_ = std::move(other.path_);
    other.id_ = -1;
  }
  return *this;
}

Object::~Object() { Close(); }

void Object::Close() {
  if (id_ < 0) return;
  if (H5Iget_type(id_) == H5I_FILE) {
    if (H5Fclose(id_) < 0) g_close_failed.store(true);
  } else {
    H5Oclose(id_);
  }
  id_ = -1;
}

namespace {

// The 1.10 format: checksummed metadata, single-chunk and fixed-array chunk indices (no v1
// B-trees, which have no checksum).
ScopedId FileAccess() {
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_libver_bounds(fapl, H5F_LIBVER_V110, H5F_LIBVER_LATEST);
  return ScopedId{fapl, H5Pclose};
}

std::string SystemReason(int error) { return Lowercase(std::strerror(error)); }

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

}  // namespace

Object CreateFile(const std::string& path) {
  SilenceThisThread();
  const ScopedId fapl = FileAccess(), fcpl = FileCreation();
  return Object(Check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl.id, fapl.id),
                      "cannot create file '" + path + "'"),
                path);
}

Object OpenFile(const std::string& path, bool writable, const std::string& shown_as) {
  SilenceThisThread();
  const std::string name = shown_as.empty() ? path : shown_as;
  {
    // O_NONBLOCK: opening a FIFO must not wait for a writer; it is refused below.
    const int fd = ::open(path.c_str(), (writable ? O_RDWR : O_RDONLY) | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
      const int error = errno;
      if (error == ENOENT) throw FileError("no such file '" + name + "'");
      RequireFreeDescriptor("cannot open '" + name + "'");
      throw FileError("cannot open '" + name + "': " + SystemReason(error));
    }
    struct stat st {};
    const bool regular = ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode);
    ::close(fd);
    if (!regular) {
      throw FileError("cannot open '" + name +
                      "': it is not a regular file (a directory, device, FIFO or socket)");
    }
  }
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    RequireFreeDescriptor("cannot open '" + name + "'");
    H5Eclear2(H5E_DEFAULT);
    throw FileError("'" + name + "' is not an HDF5 file (or it is truncated or corrupted)");
  }
  // Objects added to a file opened for writing get the checksummed format too.
  const ScopedId fapl = FileAccess();
  const hid_t id = H5Fopen(path.c_str(), writable ? H5F_ACC_RDWR : H5F_ACC_RDONLY,
                           writable ? fapl.id : H5P_DEFAULT);
  if (id < 0) {
    const std::string reason = LibraryReason();
    throw FileError("cannot open '" + name +
                    "': " + (reason.empty() ? "truncated or corrupted HDF5 file?" : reason));
  }
  return Object(id, name);
}

void FlushFile(const Object& file) {
  Check(H5Fflush(file.id(), H5F_SCOPE_GLOBAL), "cannot write " + file.path());
}

void CloseFile(Object& file) {
  if (file.id() < 0) return;
  const std::string path = file.path();
  if (H5Fclose(file.Release()) < 0) {
    g_close_failed.store(true);
    FailCall("cannot write " + path);
  }
}

bool LibraryIsThreadSafe() {
  hbool_t safe = false;
  return H5is_library_threadsafe(&safe) >= 0 && safe;
}

Object CreateGroup(const Object& parent, const std::string& name) {
  const ScopedId gcpl{H5Pcreate(H5P_GROUP_CREATE), H5Pclose};
  KeepCompact(gcpl.id);
  return Object(Check(H5Gcreate2(parent.id(), name.c_str(), H5P_DEFAULT, gcpl.id, H5P_DEFAULT),
                      "cannot create group '" + name + "' in " + parent.path()),
                parent.path() + "/" + name);
}

Object OpenGroup(const Object& parent, const std::string& name) {
  if (!Exists(parent, name)) Fail(parent.path() + " has no group '" + name + "'");
  return Object(Check(H5Gopen2(parent.id(), name.c_str(), H5P_DEFAULT),
                      "cannot open group '" + name + "' in " + parent.path()),
                parent.path() + "/" + name);
}

bool Exists(const Object& parent, const std::string& name) {
  const htri_t exists = H5Lexists(parent.id(), name.c_str(), H5P_DEFAULT);
  if (exists < 0) FailCall("cannot look up '" + name + "' in " + parent.path());
  if (exists > 0) RequireLinkInFile(parent, name);
  return exists > 0;
}

void DeleteLink(const Object& parent, const std::string& name) {
  Check(H5Ldelete(parent.id(), name.c_str(), H5P_DEFAULT),
        "cannot delete '" + name + "' in " + parent.path());
}

std::vector<std::string> ListChildren(const Object& parent) {
  std::vector<std::string> names;
  auto visit = [](hid_t, const char* name, const H5L_info_t*, void* out) -> herr_t {
    static_cast<std::vector<std::string>*>(out)->emplace_back(name);
    return 0;
  };
  Check(H5Literate(parent.id(), H5_INDEX_NAME, H5_ITER_INC, nullptr, visit, &names),
        "cannot list " + parent.path());
  return names;
}

void CopyObject(const Object& source, const std::string& name, const Object& destination,
                const std::string& new_name) {
  Check(H5Ocopy(source.id(), name.c_str(), destination.id(), new_name.c_str(), H5P_DEFAULT,
                H5P_DEFAULT),
        "cannot copy '" + name + "' of " + source.path() + " to " + destination.path());
}

void WriteAttribute(const Object& obj, const std::string& name, double value) {
  WriteAttributeRaw(obj, name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, &value);
}

void WriteAttribute(const Object& obj, const std::string& name, std::int64_t value) {
  WriteAttributeRaw(obj, name, H5T_NATIVE_INT64, H5T_STD_I64LE, &value);
}

void WriteAttribute(const Object& obj, const std::string& name, std::uint64_t value) {
  WriteAttributeRaw(obj, name, H5T_NATIVE_UINT64, H5T_STD_U64LE, &value);
}

void WriteAttribute(const Object& obj, const std::string& name, const std::string& value) {
  const ScopedId type = FixedStringType(value.size());
  std::string buffer = value;
  buffer.resize(std::max<size_t>(value.size(), 1), '\0');
  WriteAttributeRaw(obj, name, type.id, type.id, buffer.data());
}

bool HasAttribute(const Object& obj, const std::string& name) {
  const htri_t exists = H5Aexists(obj.id(), name.c_str());
  if (exists < 0) FailCall("cannot look up attribute '" + name + "' of " + obj.path());
  return exists > 0;
}

double ReadDoubleAttribute(const Object& obj, const std::string& name) {
  const ScopedId attr = OpenAttribute(obj, name);
  double value = 0.0;
  Check(H5Aread(attr.id, H5T_NATIVE_DOUBLE, &value),
        "attribute '" + name + "' of " + obj.path() + " is not a number");
  return value;
}

std::int64_t ReadIntAttribute(const Object& obj, const std::string& name) {
  const ScopedId attr = OpenAttribute(obj, name);
  std::int64_t value = 0;
  Check(H5Aread(attr.id, H5T_NATIVE_INT64, &value),
        "attribute '" + name + "' of " + obj.path() + " is not an integer");
  return value;
}

std::uint64_t ReadUint64Attribute(const Object& obj, const std::string& name) {
  const ScopedId attr = OpenAttribute(obj, name);
  const ScopedId file_type{H5Aget_type(attr.id), H5Tclose};
  if (H5Tget_class(file_type.id) != H5T_INTEGER) {
    Fail("attribute '" + name + "' of " + obj.path() + " is not an integer");
  }
  std::uint64_t value = 0;
  if (H5Tget_sign(file_type.id) == H5T_SGN_NONE) {
    Check(H5Aread(attr.id, H5T_NATIVE_UINT64, &value), "cannot read attribute '" + name + "'");
  } else {
    std::int64_t bits = 0;
    Check(H5Aread(attr.id, H5T_NATIVE_INT64, &bits), "cannot read attribute '" + name + "'");
    value = static_cast<std::uint64_t>(bits);
  }
  return value;
}

std::string ReadStringAttribute(const Object& obj, const std::string& name) {
  const ScopedId attr = OpenAttribute(obj, name);
  const ScopedId file_type{
      Check(H5Aget_type(attr.id), "cannot read attribute '" + name + "' of " + obj.path()),
      H5Tclose};
  if (H5Tget_class(file_type.id) != H5T_STRING) {
    Fail("attribute '" + name + "' of " + obj.path() + " is not a string");
  }
  if (H5Tis_variable_str(file_type.id) > 0) {  // files of format version 1
    const ScopedId type = VariableStringType();
    char* c = nullptr;
    Check(H5Aread(attr.id, type.id, &c), "cannot read attribute '" + name + "' of " + obj.path());
    std::string value = c ? c : "";
    H5free_memory(c);
    return value;
  }
  const size_t size = H5Tget_size(file_type.id);
  if (size == 0 || size > FileSizeOf(obj)) {
    Fail("attribute '" + name + "' of " + obj.path() + " claims " + std::to_string(size) +
         " bytes, more than the file holds: it is corrupted");
  }
  const ScopedId type = FixedStringType(size);
  std::string value(size, '\0');
  Check(H5Aread(attr.id, type.id, value.data()),
        "cannot read attribute '" + name + "' of " + obj.path());
  value.resize(value.find('\0') == std::string::npos ? size : value.find('\0'));
  return value;
}

std::vector<std::string> ListAttributes(const Object& obj) {
  std::vector<std::string> names;
  auto visit = [](hid_t, const char* name, const H5A_info_t*, void* out) -> herr_t {
    static_cast<std::vector<std::string>*>(out)->emplace_back(name);
    return 0;
  };
  Check(H5Aiterate2(obj.id(), H5_INDEX_NAME, H5_ITER_INC, nullptr, visit, &names),
        "cannot list attributes of " + obj.path());
  return names;
}

void WriteDataset(const Object& parent, const std::string& name, const std::vector<double>& data,
                  const std::vector<std::uint64_t>& dims, const std::string& units) {
  WriteNumericDataset(parent, name, data, dims, units, H5T_NATIVE_DOUBLE);
}

void WriteDataset(const Object& parent, const std::string& name,
                  const std::vector<std::int64_t>& data, const std::vector<std::uint64_t>& dims,
                  const std::string& units) {
  WriteNumericDataset(parent, name, data, dims, units, H5T_NATIVE_INT64);
}

void WriteStringDataset(const Object& parent, const std::string& name,
                        const std::vector<std::string>& data) {
  if (Exists(parent, name)) DeleteLink(parent, name);
  size_t width = 1;
  for (const auto& s : data) width = std::max(width, s.size());
  const ScopedId type = FixedStringType(width);
  const ScopedId space{MakeSpace({data.size()}), H5Sclose};
  const ScopedId dcpl = DatasetCreation({data.size()}, width);
  const ScopedId set{Check(H5Dcreate2(parent.id(), name.c_str(), type.id, space.id, H5P_DEFAULT,
                                      dcpl.id, H5P_DEFAULT),
                           "cannot create dataset '" + name + "' in " + parent.path()),
                     H5Dclose};
  std::string packed(width * data.size(), '\0');
  for (size_t i = 0; i < data.size(); ++i) packed.replace(i * width, data[i].size(), data[i]);
  if (!data.empty()) {
    Check(H5Dwrite(set.id, type.id, H5S_ALL, H5S_ALL, H5P_DEFAULT, packed.data()),
          "cannot write dataset '" + name + "' in " + parent.path());
  }
}

void AttachDimensionScale(const Object& group, const std::string& scale) {
  const ScopedId scale_set = OpenDataset(group, scale);
  const std::vector<std::uint64_t> length = DatasetDims(scale_set.id, "'" + scale + "'");
  if (length.size() != 1) Fail("'" + scale + "' of " + group.path() + " is not 1-D");
  Check(H5DSset_scale(scale_set.id, scale.c_str()),
        "cannot make '" + scale + "' of " + group.path() + " a dimension scale");
  for (const std::string& name : ListChildren(group)) {
    if (name == scale) continue;
    const ScopedId set = OpenDataset(group, name);
    if (DatasetDims(set.id, "'" + name + "'") != length) {
      Fail("'" + name + "' of " + group.path() + " does not have the length of its scale '" +
           scale + "'");
    }
    Check(H5DSattach_scale(set.id, scale_set.id, 0),
          "cannot attach '" + scale + "' to '" + name + "' of " + group.path());
  }
}

void WriteVector(const Object& parent, const std::string& name, std::span<const double> v,
                 const std::string& units) {
  WriteDataset(parent, name, std::vector<double>(v.begin(), v.end()), {v.size()}, units);
}

void WriteMatrix(const Object& parent, const std::string& name,
                 const Eigen::Ref<const Eigen::MatrixXd>& m, const std::string& units) {
  std::vector<double> row_major(static_cast<size_t>(m.size()));
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    for (Eigen::Index j = 0; j < m.cols(); ++j) row_major[i * m.cols() + j] = m(i, j);
  }
  WriteDataset(parent, name, row_major,
               {static_cast<std::uint64_t>(m.rows()), static_cast<std::uint64_t>(m.cols())}, units);
}

namespace {

std::string ShapeText(const std::vector<std::uint64_t>& dims) {
  std::string out;
  for (size_t i = 0; i < dims.size(); ++i) out += (i ? " x " : "") + std::to_string(dims[i]);
  return out.empty() ? "scalar" : out;
}

}  // namespace

Eigen::VectorXd ReadVector(const Object& parent, const std::string& name, std::int64_t size) {
  const DoubleArray a = ReadDoubleDataset(parent, name);
  if (a.dims.size() != 1 || (size >= 0 && a.dims[0] != static_cast<std::uint64_t>(size))) {
    Fail("dataset '" + name + "' of " + parent.path() + " is " + ShapeText(a.dims) + ", expected " +
         (size >= 0 ? std::to_string(size) : std::string("one-dimensional")));
  }
  return Eigen::Map<const Eigen::VectorXd>(a.data.data(), static_cast<Eigen::Index>(a.data.size()));
}

Eigen::MatrixXd ReadMatrix(const Object& parent, const std::string& name, std::int64_t rows,
                           std::int64_t cols) {
  const DoubleArray a = ReadDoubleDataset(parent, name);
  if (a.dims.size() != 2 || (rows >= 0 && a.dims[0] != static_cast<std::uint64_t>(rows)) ||
      a.dims[1] != static_cast<std::uint64_t>(cols)) {
    Fail("dataset '" + name + "' of " + parent.path() + " is " + ShapeText(a.dims) + ", expected " +
         (rows >= 0 ? std::to_string(rows) : std::string("any")) + " x " + std::to_string(cols));
  }
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  return Eigen::Map<const RowMajor>(a.data.data(), static_cast<Eigen::Index>(a.dims[0]),
                                    static_cast<Eigen::Index>(a.dims[1]));
}

namespace {

TypeClass ClassOf(hid_t type) {
  switch (H5Tget_class(type)) {
    case H5T_FLOAT:
      return TypeClass::kFloat;
    case H5T_INTEGER:
      return H5Tget_sign(type) == H5T_SGN_NONE ? TypeClass::kUnsigned : TypeClass::kSigned;
    case H5T_STRING:
      return TypeClass::kString;
    default:
      return TypeClass::kOther;
  }
}

}  // namespace

const char* TypeName(TypeClass t) {
  switch (t) {
    case TypeClass::kNone:
      return "";
    case TypeClass::kFloat:
      return "double";
    case TypeClass::kSigned:
      return "int64";
    case TypeClass::kUnsigned:
      return "uint64";
    case TypeClass::kString:
      return "string";
    case TypeClass::kOther:
      break;
  }
  return "other";
}

ChildInfo DescribeChild(const Object& parent, const std::string& name) {
  RequireLinkInFile(parent, name);
  H5O_info_t info;
  Check(H5Oget_info_by_name2(parent.id(), name.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT),
        "cannot read '" + name + "' in " + parent.path());
  ChildInfo out;
  if (info.type == H5O_TYPE_GROUP) {
    out.is_group = true;
    return out;
  }
  if (info.type != H5O_TYPE_DATASET) {
    Fail("'" + name + "' in " + parent.path() + " is neither a group nor a dataset");
  }
  const ScopedId set = OpenDataset(parent, name);
  const ScopedId type{
      Check(H5Dget_type(set.id), "cannot read dataset '" + name + "' of " + parent.path()),
      H5Tclose};
  out.type = ClassOf(type.id);
  out.dims = DatasetDims(set.id, "dataset '" + name + "' of " + parent.path());
  return out;
}

Object OpenObject(const Object& parent, const std::string& name) {
  RequireLinkInFile(parent, name);
  return Object(Check(H5Oopen(parent.id(), name.c_str(), H5P_DEFAULT),
                      "cannot open '" + name + "' in " + parent.path()),
                parent.path() + "/" + name);
}

TypeClass AttributeType(const Object& obj, const std::string& name, bool scalar) {
  const ScopedId attr =
      scalar ? OpenAttribute(obj, name)
             : ScopedId{Check(H5Aopen(obj.id(), name.c_str(), H5P_DEFAULT),
                              "cannot open attribute '" + name + "' of " + obj.path()),
                        H5Aclose};
  const ScopedId type{
      Check(H5Aget_type(attr.id), "cannot read attribute '" + name + "' of " + obj.path()),
      H5Tclose};
  return ClassOf(type.id);
}

DoubleArray ReadDoubleDataset(const Object& parent, const std::string& name) {
  const ScopedId set = OpenDataset(parent, name);
  const ScopedId type{
      Check(H5Dget_type(set.id), "cannot read dataset '" + name + "' of " + parent.path()),
      H5Tclose};
  if (H5Tget_class(type.id) != H5T_FLOAT && H5Tget_class(type.id) != H5T_INTEGER) {
    Fail("dataset '" + name + "' in " + parent.path() + " is not numeric");
  }
  DoubleArray out;
  const std::uint64_t count = DatasetCount(parent, set.id, H5Tget_size(type.id), name);
  out.dims = DatasetDims(set.id, "dataset '" + name + "' of " + parent.path());
  out.data.resize(count);
  if (count > 0) ReadAll(parent, set.id, H5T_NATIVE_DOUBLE, out.data.data(), name);
  return out;
}

std::vector<std::int64_t> ReadIntDataset(const Object& parent, const std::string& name) {
  const ScopedId set = OpenDataset(parent, name);
  const ScopedId type{
      Check(H5Dget_type(set.id), "cannot read dataset '" + name + "' of " + parent.path()),
      H5Tclose};
  if (H5Tget_class(type.id) != H5T_INTEGER) {
    Fail("dataset '" + name + "' in " + parent.path() + " is not integer");
  }
  const std::uint64_t count = DatasetCount(parent, set.id, H5Tget_size(type.id), name);
  std::vector<std::int64_t> out(count);
  if (count > 0) ReadAll(parent, set.id, H5T_NATIVE_INT64, out.data(), name);
  return out;
}

std::vector<std::string> ReadStringDataset(const Object& parent, const std::string& name) {
  const ScopedId set = OpenDataset(parent, name);
  const ScopedId file_type{
      Check(H5Dget_type(set.id), "cannot read dataset '" + name + "' of " + parent.path()),
      H5Tclose};
  if (H5Tget_class(file_type.id) != H5T_STRING) {
    Fail("dataset '" + name + "' in " + parent.path() + " is not a string dataset");
  }
  std::vector<std::string> out;
  if (H5Tis_variable_str(file_type.id) > 0) {  // files of format version 1
    const std::uint64_t count = DatasetCount(parent, set.id, sizeof(char*), name);
    const ScopedId type = VariableStringType();
    std::vector<char*> pointers(count, nullptr);
    if (count > 0) ReadAll(parent, set.id, type.id, pointers.data(), name);
    for (char* p : pointers) {
      out.emplace_back(p ? p : "");
      H5free_memory(p);
    }
    return out;
  }
  const size_t width = H5Tget_size(file_type.id);
  if (width == 0 || width > FileSizeOf(parent)) {
    Fail("dataset '" + name + "' in " + parent.path() + " claims strings of " +
         std::to_string(width) + " bytes, more than the file holds: it is corrupted");
  }
  const std::uint64_t count = DatasetCount(parent, set.id, width, name);
  const ScopedId type = FixedStringType(width);
  std::string packed(count * width, '\0');
  if (count > 0) ReadAll(parent, set.id, type.id, packed.data(), name);
  for (std::uint64_t i = 0; i < count; ++i) {
    std::string s = packed.substr(i * width, width);
    s.resize(std::min(s.find('\0'), s.size()));
    out.push_back(std::move(s));
  }
  return out;
}

namespace {

// A variable-length sequence of object references (a DIMENSION_LIST's type).
bool IsObjectReferenceList(hid_t type) {
  if (H5Tget_class(type) != H5T_VLEN) return false;
  const hid_t base = H5Tget_super(type);
  if (base < 0) return false;
  const bool out = H5Tget_class(base) == H5T_REFERENCE && H5Tget_size(base) == sizeof(hobj_ref_t);
  H5Tclose(base);
  return out;
}

// Whether every object reference of a read DIMENSION_LIST (`hvl_t` elements) leads to a
// dimension scale: a flipped address does not.
bool ReferencesResolve(const Object& obj, const std::vector<char>& buffer) {
  const size_t n = buffer.size() / sizeof(hvl_t);
  for (size_t i = 0; i < n; ++i) {
    hvl_t sequence;
    std::memcpy(&sequence, buffer.data() + i * sizeof(hvl_t), sizeof(hvl_t));
    for (size_t j = 0; j < sequence.len; ++j) {
      hobj_ref_t ref;
      std::memcpy(&ref, static_cast<const char*>(sequence.p) + j * sizeof(ref), sizeof(ref));
      const hid_t target = H5Rdereference2(obj.id(), H5P_DEFAULT, H5R_OBJECT, &ref);
      if (target < 0) return false;
      const htri_t is_scale = H5Aexists(target, "CLASS");
      H5Oclose(target);
      if (is_scale <= 0) return false;
    }
  }
  return true;
}

// HDF5 1.10 neither checksums global heap collections ("GCOL": the variable-length data of
// DIMENSION_LIST attributes, of version-1 strings) nor bounds their objects when it reads them: a
// corrupted object size makes it read out of bounds or loop forever. So every collection in the
// file is walked first as the library walks it, and refused unless its objects tile it.
void CheckGlobalHeaps(const Object& root) {
  const hid_t file = H5Iget_file_id(root.id());
  if (file < 0) FailCall("cannot find the file of " + root.path());
  const ScopedId closer{file, H5Fclose};
  const ssize_t name_length = H5Fget_name(file, nullptr, 0);
  if (name_length < 0) FailCall("cannot find the file of " + root.path());
  std::string path(static_cast<size_t>(name_length) + 1, '\0');
  Check(H5Fget_name(file, path.data(), path.size()), "cannot find the file of " + root.path());
  path.resize(static_cast<size_t>(name_length));
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) {
    RequireFreeDescriptor("cannot read " + path);
    Fail("cannot read " + path);
  }
  const auto file_size = static_cast<std::uint64_t>(in.tellg());
  const std::string corrupted = path + ": a global heap collection is corrupted";
  auto read_at = [&](std::uint64_t at, std::uint64_t n) {
    std::string b(n, '\0');
    in.clear();
    in.seekg(static_cast<std::streamoff>(at));
    in.read(b.data(), static_cast<std::streamsize>(n));
    if (static_cast<std::uint64_t>(in.gcount()) != n) Fail(corrupted);
    return b;
  };
  auto le = [](const std::string& b, std::uint64_t at, int width) {
    std::uint64_t v = 0;
    for (int k = width - 1; k >= 0; --k) v = v << 8 | static_cast<unsigned char>(b[at + k]);
    return v;
  };
  constexpr std::string_view kSignature("GCOL\x01\0\0\0", 8);
  constexpr std::uint64_t kHeader = 16, kObjectHeader = 16, kMinimumSize = 4096;
  auto check_collection = [&](std::uint64_t at) {
    if (file_size - at < kHeader) Fail(corrupted);
    const std::uint64_t size = le(read_at(at, kHeader), 8, 8);
    // Past the end: not a collection (data that looks like a signature), or one the library
    // refuses itself, as it reads only below the end of the file.
    if (size > file_size - at) return;
    if (size < kMinimumSize) Fail(corrupted);
    const std::string heap = read_at(at, size);
    for (std::uint64_t p = kHeader; p + kObjectHeader <= size;) {
      const std::uint64_t index = le(heap, p, 2), object = le(heap, p + 8, 8);
      if (object > size) Fail(corrupted);
      const std::uint64_t need = index > 0 ? kObjectHeader + (object + 7) / 8 * 8 : object;
      if (need == 0 || need > size - p) Fail(corrupted);
      p += need;
    }
  };
  // In chunks overlapping by a signature's length less one, so that none is missed or seen twice.
  constexpr std::uint64_t kChunk = std::uint64_t{1} << 20;
  for (std::uint64_t at = 0; at < file_size; at += kChunk) {
    const std::string chunk =
        read_at(at, std::min<std::uint64_t>(kChunk + kSignature.size() - 1, file_size - at));
    for (size_t hit = chunk.find(kSignature); hit != std::string::npos && hit < kChunk;
         hit = chunk.find(kSignature, hit + 1)) {
      check_collection(at + hit);
    }
  }
}

// Reads all attributes of `obj` as raw bytes of their own type (no conversion can fail on data
// that passed the checksums, so any failure is corruption).
void VerifyAttributes(const Object& obj) {
  for (const std::string& name : ListAttributes(obj)) {
    const ScopedId attr{Check(H5Aopen(obj.id(), name.c_str(), H5P_DEFAULT),
                              "cannot open attribute '" + name + "' of " + obj.path()),
                        H5Aclose};
    const ScopedId type{
        Check(H5Aget_type(attr.id), "cannot read attribute '" + name + "' of " + obj.path()),
        H5Tclose};
    const ScopedId space{
        Check(H5Aget_space(attr.id), "cannot read attribute '" + name + "' of " + obj.path()),
        H5Sclose};
    if (H5Tis_variable_str(type.id) > 0) {
      ReadStringAttribute(obj, name);
      continue;
    }
    const size_t size = H5Tget_size(type.id);
    const std::uint64_t count = BoundedCount(obj, space.id, size, "attribute '" + name + "'");
    std::vector<char> buffer(count * size);
    if (count > 0) {
      Check(H5Aread(attr.id, type.id, buffer.data()),
            "cannot read attribute '" + name + "' of " + obj.path());
      // Variable-length data (a dimension scale's DIMENSION_LIST) is allocated by the read.
      if (H5Tdetect_class(type.id, H5T_VLEN) > 0) {
        const bool dangling = IsObjectReferenceList(type.id) && !ReferencesResolve(obj, buffer);
#if H5_VERSION_GE(1, 12, 0)
        H5Treclaim(type.id, space.id, H5P_DEFAULT, buffer.data());
#else
        H5Dvlen_reclaim(type.id, space.id, H5P_DEFAULT, buffer.data());
#endif
        if (dangling) {
          Fail("attribute '" + name + "' of " + obj.path() +
               " refers to no dimension scale: the file is corrupted");
        }
      }
    }
  }
}

void VerifyDataset(const Object& parent, const std::string& name) {
  const ScopedId set = OpenDataset(parent, name);
  const ScopedId type{
      Check(H5Dget_type(set.id), "cannot read dataset '" + name + "' of " + parent.path()),
      H5Tclose};
  if (H5Tis_variable_str(type.id) > 0) {
    ReadStringDataset(parent, name);
    return;
  }
  const size_t size = H5Tget_size(type.id);
  const std::uint64_t count = DatasetCount(parent, set.id, size, name);
  std::vector<char> buffer(count * size);
  if (count > 0) ReadAll(parent, set.id, type.id, buffer.data(), name);
}

void VerifyGroup(const Object& group, int depth) {
  if (depth > 16) Fail(group.path() + " is nested too deeply: the file is corrupted");
  VerifyAttributes(group);
  for (const std::string& child : ListChildren(group)) {
    RequireLinkInFile(group, child);
    H5O_info_t info;
    Check(H5Oget_info_by_name2(group.id(), child.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT),
          "cannot read '" + child + "' in " + group.path());
    if (info.type == H5O_TYPE_GROUP) {
      VerifyGroup(OpenGroup(group, child), depth + 1);
    } else if (info.type == H5O_TYPE_DATASET) {
      VerifyDataset(group, child);
      const Object set(Check(H5Oopen(group.id(), child.c_str(), H5P_DEFAULT),
                             "cannot open '" + child + "' in " + group.path()),
                       group.path() + "/" + child);
      VerifyAttributes(set);
    } else {
      Fail("'" + child + "' in " + group.path() + " is neither a group nor a dataset");
    }
  }
}

}  // namespace

void VerifyContents(const Object& root) {
  CheckGlobalHeaps(root);
  VerifyGroup(root, 0);
}

// ---------------------------------------------------------------------------------------------
// Files on disk: temporaries, publishing, signals.

void SyncPath(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) throw FileError("cannot open '" + path + "' to sync it: " + SystemReason(errno));
  const int rc = ::fsync(fd);
  const int error = errno;
  ::close(fd);
  if (rc != 0) throw FileError("cannot write '" + path + "' (fsync): " + SystemReason(error));
}

void SyncDirectoryOf(const std::string& path) {
  fs::path dir = fs::path(path).parent_path();
  if (dir.empty()) dir = ".";
  SyncPath(dir.string());
}

namespace {

// The file a symbolic link `path` points to (relative targets resolved against its directory);
// `path` itself when it is not a link. A link to a missing file is refused: writing through it
// would create a file the user did not name.
std::string ResolveOutput(const std::string& path) {
  std::error_code ec;
  if (!fs::is_symlink(fs::symlink_status(path, ec))) return path;
  const fs::path target = fs::canonical(path, ec);
  if (ec) {
    throw FileError("cannot write '" + path +
                    "': it is a symbolic link to a missing file (remove the link or create "
                    "its target)");
  }
  return target.string();
}

// ".<host>-<pid>-<18 digits>.partial": the longest suffix a temporary adds to the output's name.
constexpr int kTempRandomDigits = 18;
constexpr size_t kTempSuffixMaxLength = 1 + 8 + 1 + 10 + 1 + kTempRandomDigits + 8;

// Temporaries registered for removal by the signal handler: fixed buffers, no allocation.
constexpr int kMaxTemps = 64;
char g_temp_paths[kMaxTemps][PATH_MAX];
std::atomic<int> g_temp_used[kMaxTemps];

extern "C" void RemoveTempsAndDie(int sig) {
  for (int i = 0; i < kMaxTemps; ++i) {
    if (g_temp_used[i].load() == 1) ::unlink(g_temp_paths[i]);
  }
  if (sig == SIGXCPU) {  // the environment's limit, not a kill: a file error's exit, one line
    static const char kMessage[] = "uavsec: error: the CPU time limit (ulimit -t) was reached\n";
    [[maybe_unused]] const ssize_t n = ::write(2, kMessage, sizeof kMessage - 1);
    ::_exit(kExitFile);
  }
  std::signal(sig, SIG_DFL);  // re-raised with the default action: the status says "killed"
  ::raise(sig);
}

int RegisterTemp(const std::string& path) {
  InstallSignalHandlers();
  if (path.size() >= PATH_MAX) return -1;
  for (int i = 0; i < kMaxTemps; ++i) {
    int expected = 0;
    if (g_temp_used[i].compare_exchange_strong(expected, 2)) {  // 2: being written
      std::memcpy(g_temp_paths[i], path.c_str(), path.size() + 1);
      g_temp_used[i].store(1);
      return i;
    }
  }
  return -1;  // table full: this temporary is not removed on a signal (never with uavsec's use)
}

void UnregisterTemp(int slot) {
  if (slot >= 0) g_temp_used[slot].store(0);
}

// Removes `<output>.<this host>-<pid>-<random>.partial` whose process is gone (a killed run).
void RemoveStaleTemps(const std::string& final_path) {
  fs::path dir = fs::path(final_path).parent_path();
  if (dir.empty()) dir = ".";
  const std::string output = fs::path(final_path).filename().string();
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (DeadLocalTemporaryOf(it->path().filename().string()) == output) {
      std::error_code ignored;
      fs::remove(it->path(), ignored);
    }
  }
}

}  // namespace

void InstallSignalHandlers() {
  static const bool installed = [] {
    // Every signal whose default action ends the process and that a user or a batch system
    // sends (SIGKILL cannot be caught: a killed run's temporary is removed by the next run).
    for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGUSR1, SIGUSR2, SIGALRM, SIGVTALRM, SIGPROF,
                    SIGXCPU}) {
      struct sigaction old = {};
      sigaction(sig, nullptr, &old);
      if (old.sa_handler == SIG_IGN) continue;  // e.g. nohup: keep ignoring
      struct sigaction action = {};
      action.sa_handler = RemoveTempsAndDie;
      sigemptyset(&action.sa_mask);
      sigaction(sig, &action, nullptr);
    }
    return true;
  }();
  (void)installed;
}

std::string HostTag() {
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  std::uint32_t h = 2166136261u;  // FNV-1a of the host name
  for (const char* c = host; *c; ++c) h = (h ^ static_cast<unsigned char>(*c)) * 16777619u;
  char tag[16];
  std::snprintf(tag, sizeof tag, "%08x", h);
  return tag;
}

std::optional<TemporaryInfo> ParseTemporaryName(const std::string& name) {
  // <output>.<8 hex host tag>-<pid>-<random>.partial, read from the end: the tag and the numbers
  // hold no '.' or '-', so the split is unique.
  std::string_view rest = name;
  if (!rest.ends_with(kTempSuffix)) return std::nullopt;
  rest.remove_suffix(std::string_view(kTempSuffix).size());
  const std::size_t counter_dash = rest.rfind('-');
  if (counter_dash == std::string_view::npos) return std::nullopt;
  std::string_view counter = rest.substr(counter_dash + 1);
  if (!text::ConsumeDigits(counter, 1, kTempRandomDigits) || !counter.empty()) return std::nullopt;
  rest = rest.substr(0, counter_dash);
  const std::size_t pid_dash = rest.rfind('-');
  if (pid_dash == std::string_view::npos) return std::nullopt;
  std::string_view pid_text = rest.substr(pid_dash + 1);
  const std::optional<std::int64_t> pid = text::ConsumeDigits(pid_text, 1, 10);
  if (!pid || !pid_text.empty()) return std::nullopt;
  rest = rest.substr(0, pid_dash);
  // (.+) then "." and the 8 lower-case hex digits of the host tag.
  if (rest.size() < 10 || rest[rest.size() - 9] != '.') return std::nullopt;
  const std::string_view tag = rest.substr(rest.size() - 8);
  if (!std::all_of(tag.begin(), tag.end(),
                   [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); })) {
    return std::nullopt;
  }
  TemporaryInfo t;
  t.output = std::string(rest.substr(0, rest.size() - 9));
  t.host_tag = std::string(tag);
  t.pid = static_cast<long>(*pid);
  t.local = t.host_tag == HostTag();
  // A PID no process can have is not taken for a dead writer's: its temporary is never removed.
  if (t.local && t.pid > 0 && t.pid <= std::numeric_limits<pid_t>::max()) {
    t.alive = ::kill(static_cast<pid_t>(t.pid), 0) == 0 || errno != ESRCH;
  }
  return t;
}

std::optional<std::string> DeadLocalTemporaryOf(const std::string& name) {
  const std::optional<TemporaryInfo> t = ParseTemporaryName(name);
  if (!t || !t->local || t->alive || t->pid == ::getpid()) return std::nullopt;
  return t->output;
}

namespace {

// The absolute path with symlinks and "..", "." resolved as far as it exists.
fs::path Resolved(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (ec) p = fs::absolute(path, ec).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();  // a trailing separator
  return p;
}

bool IsWithin(const fs::path& inner, const fs::path& outer) {
  return std::mismatch(outer.begin(), outer.end(), inner.begin(), inner.end()).first == outer.end();
}

}  // namespace

void CheckOutputOutsideInputs(const std::string& option, const std::string& out,
                              const std::vector<std::string>& inputs) {
  const fs::path target = Resolved(out);
  for (const std::string& input : inputs) {
    const fs::path source = Resolved(input);
    if (IsWithin(target, source)) {
      throw InputError(option + " '" + out + "' " + (target == source ? "is" : "lies inside") +
                       " the input '" + input + "' and would overwrite it: write elsewhere");
    }
  }
}

void Exit(int status) {
  if (g_close_failed.load()) {
    std::fflush(nullptr);
    ::_exit(status);
  }
  std::exit(status);
}

void RequireFreeSpace(const std::string& path, std::uint64_t bytes) {
  struct rlimit file_size = {};
  if (::getrlimit(RLIMIT_FSIZE, &file_size) == 0 && file_size.rlim_cur != RLIM_INFINITY &&
      file_size.rlim_cur < bytes) {
    throw FileError("cannot write '" + path + "': file too large (it needs about " +
                    std::to_string(bytes / 1024) + " KiB; the file size limit, ulimit -f, is " +
                    std::to_string(file_size.rlim_cur / 1024) + " KiB)");
  }
  fs::path dir = fs::path(ResolveOutput(path)).parent_path();
  if (dir.empty()) dir = ".";
  struct statvfs st = {};
  if (::statvfs(dir.c_str(), &st) != 0) return;  // unknown: the writes themselves will tell
  const std::uint64_t available = st.f_bavail * st.f_frsize;
  if (available < bytes) {
    throw FileError("cannot write '" + path + "': no space left on device (it needs about " +
                    std::to_string(bytes / 1024) + " KiB, " + std::to_string(available / 1024) +
                    " KiB are free in '" + dir.string() + "')");
  }
}

void CheckWritableDestination(const std::string& path) {
  if (path.empty()) throw InputError("an output file name is empty");
  const std::string target = ResolveOutput(path);
  fs::path dir = fs::path(target).parent_path();
  if (dir.empty()) dir = ".";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw FileError("cannot write '" + path + "': directory '" + dir.string() + "' does not exist");
  }
  if (::access(dir.c_str(), W_OK) != 0) {
    throw FileError("cannot write '" + path + "': directory '" + dir.string() +
                    "' is not writable: " + SystemReason(errno));
  }
  if (fs::is_directory(target, ec)) {
    throw FileError("cannot write '" + path + "': it is a directory");
  }
  struct stat st = {};
  // Publishing renames a temporary over the target: a device, FIFO or socket would be replaced
  // by a regular file (as root, /dev/null itself).
  if (::stat(target.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    throw InputError("cannot write '" + path +
                     "': it is not a regular file (a device, FIFO or socket); write to a file");
  }
  if (::stat(target.c_str(), &st) == 0 && (st.st_mode & 0222) == 0) {
    throw FileError("cannot write '" + path + "': permission denied (the file is read-only)");
  }
  const long name_max = ::pathconf(dir.c_str(), _PC_NAME_MAX);
  const size_t limit = name_max > 0 ? static_cast<size_t>(name_max) : NAME_MAX;
  const size_t length = fs::path(target).filename().string().size();
  if (length + kTempSuffixMaxLength > limit) {
    throw FileError("cannot write '" + path + "': its name has " + std::to_string(length) +
                    " characters; with the temporary suffix it would exceed the file system's "
                    "limit of " +
                    std::to_string(limit) + " (use at most " +
                    std::to_string(limit - kTempSuffixMaxLength) + ")");
  }
}

TempPath::TempPath(const std::string& final_path)
    : shown_as_(final_path), final_path_(ResolveOutput(final_path)) {
  CheckWritableDestination(final_path);
  RemoveStaleTemps(final_path_);
  TakeNewName();
}

// About 60 random bits: a name nobody can plant a file or symbolic link at in advance.
void TempPath::TakeNewName() {
  UnregisterTemp(slot_);
  std::random_device device;
  const std::uint64_t random =
      ((std::uint64_t{device()} << 32) ^ device()) % 1'000'000'000'000'000'000ull;
  temp_path_ = final_path_ + "." + HostTag() + "-" + std::to_string(::getpid()) + "-" +
               std::to_string(random) + kTempSuffix;
  slot_ = RegisterTemp(temp_path_);
}

void TempPath::AvoidTakenName() {
  struct stat st = {};
  for (int attempt = 1; ::lstat(temp_path_.c_str(), &st) == 0; ++attempt) {
    if (attempt == kNameAttempts) {
      throw FileError("cannot write '" + shown_as_ + "': " + std::to_string(kNameAttempts) +
                      " random temporary names beside it are taken");
    }
    TakeNewName();
  }
}

int TempPath::OpenExclusive() {
  for (int attempt = 1;; ++attempt) {
    const int fd =
        ::open(temp_path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd >= 0) return fd;
    const int error = errno;
    if (error != EEXIST || attempt == kNameAttempts) {
      throw FileError("cannot write '" + shown_as_ + "': " + SystemReason(error));
    }
    TakeNewName();
  }
}

TempPath::~TempPath() {
  UnregisterTemp(slot_);
  if (published_) return;
  ::unlink(temp_path_.c_str());
}

void TempPath::Publish() {
  SyncPath(temp_path_);
  MaybeInjectFault("before-rename");
  if (::rename(temp_path_.c_str(), final_path_.c_str()) != 0) {
    throw FileError("cannot write '" + shown_as_ +
                    "' (rename of its temporary): " + SystemReason(errno));
  }
  published_ = true;
  UnregisterTemp(slot_);
  slot_ = -1;
  SyncDirectoryOf(final_path_);
}

bool TempPath::PublishIfAbsent() {
  SyncPath(temp_path_);
  if (::link(temp_path_.c_str(), final_path_.c_str()) != 0) {
    const int error = errno;
    if (error == EEXIST) return false;  // the destructor removes the temporary
    if (error != EPERM && error != ENOTSUP && error != EXDEV) {
      throw FileError("cannot write '" + shown_as_ +
                      "' (link of its temporary): " + SystemReason(error));
    }
    Publish();  // a file system without hard links: rename, the last writer wins
    return true;
  }
  // Published under its final name; the temporary name goes (a failure leaves only a stale
  // temporary that the next writer of this output removes).
  ::unlink(temp_path_.c_str());
  published_ = true;
  UnregisterTemp(slot_);
  slot_ = -1;
  SyncDirectoryOf(final_path_);
  return true;
}

Object CreateExclusively(TempPath& temp) {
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

// Fault injection for the durability tests: UAVSEC_FAULT_KILL_AT=<point>:<k> kills the process
// with SIGKILL at <point> ("before-flush": datasets written but not flushed; "before-rename":
// the temporary complete and synced, not yet published) of the k-th commit of this process.
void MaybeInjectFault(const char* point) {
  static std::atomic<int> commits{0};
  static const char* spec = std::getenv("UAVSEC_FAULT_KILL_AT");
  if (!spec) return;
  if (std::string(point) == "before-flush") ++commits;  // every commit passes here first
  const std::string s(spec);
  const auto colon = s.find(':');
  if (colon == std::string::npos || s.substr(0, colon) != point) return;
  if (commits.load() == std::atoi(s.c_str() + colon + 1)) ::raise(SIGKILL);
}

void AtomicFile::Commit() {
  MaybeInjectFault("before-flush");
  FlushFile(file_);
  CloseFile(file_);
  temp_.Publish();
}

namespace {

void WriteAllTo(int fd, const char* data, size_t size, const std::string& shown_as) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int error = errno;
      ::close(fd);
      throw FileError("cannot write '" + shown_as + "': " + SystemReason(error));
    }
    data += n, size -= static_cast<size_t>(n);
  }
}

void CloseChecked(int fd, const std::string& shown_as) {
  if (::fsync(fd) != 0) {
    const int error = errno;
    ::close(fd);
    throw FileError("cannot write '" + shown_as + "' (fsync): " + SystemReason(error));
  }
  if (::close(fd) != 0) {
    throw FileError("cannot write '" + shown_as + "' (close): " + SystemReason(errno));
  }
}

std::uint64_t Fnv1a(std::uint64_t h, const char* data, size_t size) {
  for (size_t i = 0; i < size; ++i) {
    h = (h ^ static_cast<unsigned char>(data[i])) * 1099511628211ull;
  }
  return h;
}

constexpr std::uint64_t kFnvBasis = 14695981039346656037ull;

FileIdentity IdentityOfOpen(int fd) {
  struct stat st = {};
  ::fstat(fd, &st);
  FileIdentity id;
  id.device = st.st_dev;
  id.inode = st.st_ino;
  id.size = static_cast<std::uint64_t>(st.st_size);
  id.mtime_ns = static_cast<std::uint64_t>(st.st_mtim.tv_sec) * 1'000'000'000ull +
                static_cast<std::uint64_t>(st.st_mtim.tv_nsec);
  return id;
}

}  // namespace

void WriteTextFileAtomically(const std::string& path, const std::string& text) {
  TempPath temp(path);
  const int fd = temp.OpenExclusive();
  WriteAllTo(fd, text.data(), text.size(), path);
  CloseChecked(fd, path);
  temp.Publish();
}

std::string ReadTextFile(const std::string& path, const std::string& what,
                         std::uint64_t max_bytes) {
  struct stat st = {};
  if (::stat(path.c_str(), &st) != 0) {
    throw FileError("cannot read " + what + " '" + path + "': " + SystemReason(errno));
  }
  if (!S_ISREG(st.st_mode)) {
    throw FileError("cannot read " + what + " '" + path + "': not a regular file");
  }
  if (static_cast<std::uint64_t>(st.st_size) > max_bytes) {
    throw FileError("cannot read " + what + " '" + path + "': " + std::to_string(st.st_size) +
                    " bytes, more than the " + std::to_string(max_bytes) + " such a file may have");
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw FileError("cannot read " + what + " '" + path + "': " + SystemReason(errno));
  std::string text;
  char buffer[1 << 14];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int error = errno;
      ::close(fd);
      throw FileError("cannot read " + what + " '" + path + "': " + SystemReason(error));
    }
    if (n == 0) break;
    text.append(buffer, static_cast<size_t>(n));
    if (text.size() > max_bytes) {  // it grew while being read
      ::close(fd);
      throw FileError("cannot read " + what + " '" + path + "': more than " +
                      std::to_string(max_bytes) + " bytes");
    }
  }
  ::close(fd);
  return text;
}

bool WriteTextFileIfAbsent(const std::string& path, const std::string& text) {
  TempPath temp(path);
  const int fd = temp.OpenExclusive();
  WriteAllTo(fd, text.data(), text.size(), path);
  CloseChecked(fd, path);
  return temp.PublishIfAbsent();
}

FileIdentity CopyFileContents(const std::string& source, TempPath& temp) {
  const int in = ::open(source.c_str(), O_RDONLY | O_CLOEXEC);
  if (in < 0) {
    throw FileError(errno == ENOENT ? "no such file '" + source + "'"
                                    : "cannot read '" + source + "': " + SystemReason(errno));
  }
  FileIdentity id = IdentityOfOpen(in);
  int out = -1;
  try {
    out = temp.OpenExclusive();
  } catch (...) {
    ::close(in);
    throw;
  }
  std::uint64_t hash = kFnvBasis;
  std::vector<char> buffer(1 << 16);
  for (;;) {
    const ssize_t n = ::read(in, buffer.data(), buffer.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int error = errno;
      ::close(in), ::close(out);
      throw FileError("cannot read '" + source + "': " + SystemReason(error));
    }
    if (n == 0) break;
    hash = Fnv1a(hash, buffer.data(), static_cast<size_t>(n));
    try {
      WriteAllTo(out, buffer.data(), static_cast<size_t>(n), source);
    } catch (...) {
      ::close(in);
      throw;
    }
  }
  ::close(in);
  CloseChecked(out, source);
  id.content_hash = hash;
  return id;
}

FileIdentity IdentityOf(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return {};
  FileIdentity id = IdentityOfOpen(fd);
  std::uint64_t hash = kFnvBasis;
  std::vector<char> buffer(1 << 16);
  for (ssize_t n; (n = ::read(fd, buffer.data(), buffer.size())) > 0;) {
    hash = Fnv1a(hash, buffer.data(), static_cast<size_t>(n));
  }
  ::close(fd);
  id.content_hash = hash;
  return id;
}

}  // namespace uavsec::h5
