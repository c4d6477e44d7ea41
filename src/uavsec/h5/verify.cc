#include "uavsec/h5/verify.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <string_view>

#include "uavsec/h5/internal.h"
#include "uavsec/h5/seal.h"

namespace uavsec::h5 {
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
  seal::VerifySeals(root);
}

}  // namespace uavsec::h5
