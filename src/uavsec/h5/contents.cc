#include "uavsec/h5/contents.h"

#include <hdf5.h>
#include <hdf5_hl.h>

#include <algorithm>
#include <string_view>

#include "uavsec/h5/internal.h"

namespace uavsec::h5 {

namespace {

// The elements of an attribute or dataset of file type `type` read by `read(memory_type, out)`:
// numbers converted to their class's little-endian 64-bit type, strings without their trailing
// NUL padding (every byte before it counts: "P&T\0X" is not "P&T").
template <typename Read>
RawContents ReadContents(const Object& obj, hid_t type, std::vector<std::uint64_t> dims,
                         std::uint64_t count, const std::string& what, Read read) {
  RawContents out{ClassOf(type), std::move(dims), {}, {}};
  if (out.type == TypeClass::kFloat || out.type == TypeClass::kSigned ||
      out.type == TypeClass::kUnsigned) {
    const hid_t memory = out.type == TypeClass::kFloat    ? H5T_IEEE_F64LE
                         : out.type == TypeClass::kSigned ? H5T_STD_I64LE
                                                          : H5T_STD_U64LE;
    out.numbers.resize(count * 8);
    if (count > 0) read(memory, out.numbers.data());
  } else if (out.type == TypeClass::kString && H5Tis_variable_str(type) > 0) {
    // uavsec writes fixed-length strings only; a variable-length one ends at its first NUL for
    // this reader, so it is sealed as `other` and matches no seal uavsec wrote.
    out.type = TypeClass::kOther;
  } else if (out.type == TypeClass::kString) {
    const size_t width = H5Tget_size(type);
    if (width == 0 || width > FileSizeOf(obj)) {
      Fail(what + " of " + obj.path() + " claims strings of " + std::to_string(width) +
           " bytes, more than the file holds: it is corrupted");
    }
    const ScopedId memory{H5Tcopy(type), H5Tclose};
    H5Tset_strpad(memory.id, H5T_STR_NULLPAD);
    std::string packed(count * width, '\0');
    if (count > 0) read(memory.id, packed.data());
    for (std::uint64_t i = 0; i < count; ++i) {
      const std::string_view s(packed.data() + i * width, width);
      const size_t last = s.find_last_not_of('\0');
      out.strings.emplace_back(last == std::string_view::npos ? std::string_view()
                                                              : s.substr(0, last + 1));
    }
  }
  return out;
}

// Bytes per element a read of `type` allocates (a bound on the element count, as VerifyContents).
size_t ElementBytes(hid_t type) {
  return H5Tis_variable_str(type) > 0 ? sizeof(char*) : std::max<size_t>(H5Tget_size(type), 1);
}

}  // namespace

RawContents ReadAttributeContents(const Object& obj, const std::string& name) {
  const std::string what = "attribute '" + name + "'";
  const ScopedId attr{Check(H5Aopen(obj.id(), name.c_str(), H5P_DEFAULT),
                            "cannot open " + what + " of " + obj.path()),
                      H5Aclose};
  const ScopedId type{Check(H5Aget_type(attr.id), "cannot read " + what + " of " + obj.path()),
                      H5Tclose};
  const ScopedId space{Check(H5Aget_space(attr.id), "cannot read " + what + " of " + obj.path()),
                       H5Sclose};
  const int rank = H5Sget_simple_extent_ndims(space.id);
  if (rank < 0 || rank > H5S_MAX_RANK) FailCall("cannot read the shape of " + what);
  std::vector<hsize_t> d(rank);
  if (rank > 0) H5Sget_simple_extent_dims(space.id, d.data(), nullptr);
  const std::uint64_t count = BoundedCount(obj, space.id, ElementBytes(type.id), what);
  return ReadContents(
      obj, type.id, {d.begin(), d.end()}, count, what, [&](hid_t memory, void* out) {
        Check(H5Aread(attr.id, memory, out), "cannot read " + what + " of " + obj.path());
      });
}

RawContents ReadDatasetContents(const Object& parent, const std::string& name) {
  const ScopedId set = OpenDataset(parent, name);
  const ScopedId type{
      Check(H5Dget_type(set.id), "cannot read dataset '" + name + "' of " + parent.path()),
      H5Tclose};
  const std::uint64_t count = DatasetCount(parent, set.id, ElementBytes(type.id), name);
  return ReadContents(parent, type.id, DatasetDims(set.id, "dataset '" + name + "'"), count,
                      "dataset '" + name + "'",
                      [&](hid_t memory, void* out) { ReadAll(parent, set.id, memory, out, name); });
}

DimensionScales DescribeDimensionScales(const Object& parent, const std::string& name) {
  const ScopedId set = OpenDataset(parent, name);
  DimensionScales out;
  out.is_scale = H5DSis_scale(set.id) > 0;
  const size_t rank = DatasetDims(set.id, "dataset '" + name + "'").size();
  for (size_t dim = 0; dim < rank; ++dim) {
    std::vector<std::string>& names = out.attached.emplace_back();
    if (H5DSget_num_scales(set.id, static_cast<unsigned>(dim)) <= 0) continue;
    auto visit = [](hid_t, unsigned, hid_t scale, void* data) -> herr_t {
      const ssize_t length = H5Iget_name(scale, nullptr, 0);
      if (length < 0) return -1;
      std::string path(static_cast<size_t>(length) + 1, '\0');
      H5Iget_name(scale, path.data(), path.size());
      path.resize(static_cast<size_t>(length));
      static_cast<std::vector<std::string>*>(data)->push_back(path.substr(path.rfind('/') + 1));
      return 0;
    };
    Check(H5DSiterate_scales(set.id, static_cast<unsigned>(dim), nullptr, visit, &names),
          "cannot read the dimension scales of dataset '" + name + "' of " + parent.path());
  }
  return out;
}

}  // namespace uavsec::h5
