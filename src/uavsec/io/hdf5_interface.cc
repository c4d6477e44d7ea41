#include "uavsec/io/hdf5_interface.h"

#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <random>

#include "uavsec/error.h"

namespace uavsec::h5 {
namespace {

// HDF5 prints its error stack to stderr by default; uavsec reports errors itself.
const bool kSilenced = [] {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  return true;
}();

[[noreturn]] void Fail(const std::string& what) { throw FileError("HDF5: " + what); }

hid_t Check(hid_t id, const std::string& what) {
  if (id < 0) Fail(what);
  return id;
}

void Check(herr_t status, const std::string& what) {
  if (status < 0) Fail(what);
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

ScopedId StringType() {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  return ScopedId{type, H5Tclose};
}

void WriteAttributeRaw(const Object& obj, const std::string& name, hid_t mem_type, hid_t file_type,
                       const void* value) {
  if (H5Aexists(obj.id(), name.c_str()) > 0) H5Adelete(obj.id(), name.c_str());
  const ScopedId space{H5Screate(H5S_SCALAR), H5Sclose};
  const ScopedId attr{
      Check(H5Acreate2(obj.id(), name.c_str(), file_type, space.id, H5P_DEFAULT, H5P_DEFAULT),
            "cannot create attribute '" + name + "' on " + obj.path()),
      H5Aclose};
  Check(H5Awrite(attr.id, mem_type, value), "cannot write attribute '" + name + "'");
}

ScopedId OpenAttribute(const Object& obj, const std::string& name) {
  if (H5Aexists(obj.id(), name.c_str()) <= 0) {
    Fail(obj.path() + " has no attribute '" + name + "'");
  }
  return ScopedId{Check(H5Aopen(obj.id(), name.c_str(), H5P_DEFAULT),
                        "cannot open attribute '" + name + "' of " + obj.path()),
                  H5Aclose};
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
  const ScopedId set{Check(H5Dcreate2(parent.id(), name.c_str(), type, space.id, H5P_DEFAULT,
                                      H5P_DEFAULT, H5P_DEFAULT),
                           "cannot create dataset '" + name + "' in " + parent.path()),
                     H5Dclose};
  if (count > 0) {
    Check(H5Dwrite(set.id, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()),
          "cannot write dataset '" + name + "'");
  }
  if (!units.empty()) {
    const Object handle(H5Oopen(parent.id(), name.c_str(), H5P_DEFAULT),
                        parent.path() + "/" + name);
    WriteAttribute(handle, "units", units);
  }
}

ScopedId OpenDataset(const Object& parent, const std::string& name) {
  if (!Exists(parent, name)) Fail(parent.path() + " has no dataset '" + name + "'");
  return ScopedId{Check(H5Dopen2(parent.id(), name.c_str(), H5P_DEFAULT),
                        "cannot open dataset '" + name + "' in " + parent.path()),
                  H5Dclose};
}

std::vector<std::uint64_t> DatasetDims(hid_t set) {
  const ScopedId space{H5Dget_space(set), H5Sclose};
  const int rank = H5Sget_simple_extent_ndims(space.id);
  std::vector<hsize_t> d(rank > 0 ? rank : 0);
  if (rank > 0) H5Sget_simple_extent_dims(space.id, d.data(), nullptr);
  return {d.begin(), d.end()};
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
    H5Fclose(id_);
  } else {
    H5Oclose(id_);
  }
  id_ = -1;
}

Object CreateFile(const std::string& path) {
  (void)kSilenced;
  return Object(Check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
                      "cannot create file '" + path + "'"),
                path);
}

Object OpenFile(const std::string& path, bool writable) {
  (void)kSilenced;
  if (!std::filesystem::exists(path)) throw FileError("no such file '" + path + "'");
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    throw FileError("'" + path + "' is not an HDF5 file (or it is truncated or corrupted)");
  }
  const hid_t id = H5Fopen(path.c_str(), writable ? H5F_ACC_RDWR : H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) throw FileError("cannot open '" + path + "' (truncated or corrupted HDF5 file?)");
  return Object(id, path);
}

void FlushFile(const Object& file) {
  Check(H5Fflush(file.id(), H5F_SCOPE_GLOBAL), "cannot flush " + file.path());
}

Object CreateGroup(const Object& parent, const std::string& name) {
  return Object(Check(H5Gcreate2(parent.id(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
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
  return H5Lexists(parent.id(), name.c_str(), H5P_DEFAULT) > 0;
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
  const ScopedId type = StringType();
  const char* c = value.c_str();
  WriteAttributeRaw(obj, name, type.id, type.id, &c);
}

bool HasAttribute(const Object& obj, const std::string& name) {
  return H5Aexists(obj.id(), name.c_str()) > 0;
}

double ReadDoubleAttribute(const Object& obj, const std::string& name) {
  const ScopedId attr = OpenAttribute(obj, name);
  double value = 0.0;
  Check(H5Aread(attr.id, H5T_NATIVE_DOUBLE, &value), "attribute '" + name + "' is not a number");
  return value;
}

std::int64_t ReadIntAttribute(const Object& obj, const std::string& name) {
  const ScopedId attr = OpenAttribute(obj, name);
  std::int64_t value = 0;
  Check(H5Aread(attr.id, H5T_NATIVE_INT64, &value), "attribute '" + name + "' is not an integer");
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
  const ScopedId file_type{H5Aget_type(attr.id), H5Tclose};
  if (H5Tget_class(file_type.id) != H5T_STRING) {
    Fail("attribute '" + name + "' of " + obj.path() + " is not a string");
  }
  if (H5Tis_variable_str(file_type.id) > 0) {
    const ScopedId type = StringType();
    char* c = nullptr;
    Check(H5Aread(attr.id, type.id, &c), "cannot read attribute '" + name + "'");
    std::string value = c ? c : "";
    H5free_memory(c);
    return value;
  }
  const size_t size = H5Tget_size(file_type.id);
  std::string value(size, '\0');
  Check(H5Aread(attr.id, file_type.id, value.data()), "cannot read attribute '" + name + "'");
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
  const ScopedId type = StringType();
  const ScopedId space{MakeSpace({data.size()}), H5Sclose};
  const ScopedId set{Check(H5Dcreate2(parent.id(), name.c_str(), type.id, space.id, H5P_DEFAULT,
                                      H5P_DEFAULT, H5P_DEFAULT),
                           "cannot create dataset '" + name + "'"),
                     H5Dclose};
  std::vector<const char*> pointers;
  for (const auto& s : data) pointers.push_back(s.c_str());
  if (!data.empty()) {
    Check(H5Dwrite(set.id, type.id, H5S_ALL, H5S_ALL, H5P_DEFAULT, pointers.data()),
          "cannot write dataset '" + name + "'");
  }
}

DoubleArray ReadDoubleDataset(const Object& parent, const std::string& name) {
  const ScopedId set = OpenDataset(parent, name);
  const ScopedId type{H5Dget_type(set.id), H5Tclose};
  if (H5Tget_class(type.id) != H5T_FLOAT && H5Tget_class(type.id) != H5T_INTEGER) {
    Fail("dataset '" + name + "' in " + parent.path() + " is not numeric");
  }
  DoubleArray out;
  out.dims = DatasetDims(set.id);
  std::uint64_t count = 1;
  for (auto d : out.dims) count *= d;
  out.data.resize(count);
  if (count > 0) {
    Check(H5Dread(set.id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data.data()),
          "cannot read dataset '" + name + "' in " + parent.path());
  }
  return out;
}

std::vector<std::int64_t> ReadIntDataset(const Object& parent, const std::string& name) {
  const ScopedId set = OpenDataset(parent, name);
  std::uint64_t count = 1;
  for (auto d : DatasetDims(set.id)) count *= d;
  std::vector<std::int64_t> out(count);
  if (count > 0) {
    Check(H5Dread(set.id, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()),
          "cannot read dataset '" + name + "' in " + parent.path());
  }
  return out;
}

std::vector<std::string> ReadStringDataset(const Object& parent, const std::string& name) {
  const ScopedId set = OpenDataset(parent, name);
  std::uint64_t count = 1;
  for (auto d : DatasetDims(set.id)) count *= d;
  const ScopedId type = StringType();
  std::vector<char*> pointers(count, nullptr);
  if (count > 0) {
    Check(H5Dread(set.id, type.id, H5S_ALL, H5S_ALL, H5P_DEFAULT, pointers.data()),
          "cannot read dataset '" + name + "'");
  }
  std::vector<std::string> out;
  for (char* p : pointers) {
    out.emplace_back(p ? p : "");
    H5free_memory(p);
  }
  return out;
}

void SyncPath(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) throw FileError("cannot open '" + path + "' to sync it");
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) throw FileError("fsync failed for '" + path + "'");
}

void SyncDirectoryOf(const std::string& path) {
  std::filesystem::path dir = std::filesystem::path(path).parent_path();
  if (dir.empty()) dir = ".";
  SyncPath(dir.string());
}

void CheckWritableDestination(const std::string& path) {
  std::filesystem::path dir = std::filesystem::path(path).parent_path();
  if (dir.empty()) dir = ".";
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    throw FileError("cannot write '" + path + "': directory '" + dir.string() + "' does not exist");
  }
  if (::access(dir.c_str(), W_OK) != 0) {
    throw FileError("cannot write '" + path + "': directory '" + dir.string() +
                    "' is not writable");
  }
  if (std::filesystem::is_directory(path, ec)) {
    throw FileError("cannot write '" + path + "': it is a directory");
  }
}

AtomicFile::AtomicFile(std::string final_path) : final_path_(std::move(final_path)) {
  CheckWritableDestination(final_path_);
  std::random_device device;
  temp_path_ = final_path_ + "." + std::to_string(::getpid()) + "-" +
               std::to_string(device() % 1000000) + kTempSuffix;
  file_ = CreateFile(temp_path_);
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  file_.Close();
  std::error_code ignored;
  std::filesystem::remove(temp_path_, ignored);
}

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
  file_.Close();
  SyncPath(temp_path_);
  MaybeInjectFault("before-rename");
  std::error_code ec;
  std::filesystem::rename(temp_path_, final_path_, ec);
  if (ec)
    throw FileError("cannot rename '" + temp_path_ + "' to '" + final_path_ + "': " + ec.message());
  SyncDirectoryOf(final_path_);
  committed_ = true;
}

}  // namespace uavsec::h5
