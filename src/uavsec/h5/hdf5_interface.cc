#include "uavsec/h5/hdf5_interface.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>

#include "uavsec/durable/temporary.h"
#include "uavsec/error.h"
#include "uavsec/h5/internal.h"
#include "uavsec/h5/library.h"

namespace uavsec::h5 {
namespace {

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

}  // namespace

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
      throw FileError("cannot open '" + name + "': " + durable::SystemReason(error));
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

void Exit(int status) {
  if (g_close_failed.load()) {
    std::fflush(nullptr);
    ::_exit(status);
  }
  std::exit(status);
}

}  // namespace uavsec::h5
