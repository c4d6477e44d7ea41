#ifndef UAVSEC_H5_CONTENTS_H_
#define UAVSEC_H5_CONTENTS_H_

// Values as the content seal (h5/seal.h) sees them, read through the storage layer.

#include <cstdint>
#include <string>
#include <vector>

#include "uavsec/h5/hdf5_interface.h"

namespace uavsec::h5 {

// An attribute's or a dataset's type class, shape (empty: scalar) and elements: numbers as
// little-endian 64-bit words (IEEE double, int64 or uint64 by class) in row-major order, strings
// (fixed-length) without their trailing NUL padding; kOther holds none.
struct RawContents {
  TypeClass type = TypeClass::kNone;
  std::vector<std::uint64_t> dims;
  std::string numbers;
  std::vector<std::string> strings;
};
RawContents ReadAttributeContents(const Object& obj, const std::string& name);
RawContents ReadDatasetContents(const Object& parent, const std::string& name);

// Whether dataset `name` of `parent` is a dimension scale, and the link names of the scales
// attached to each of its dimensions (HDF5 DS API).
struct DimensionScales {
  bool is_scale = false;
  std::vector<std::vector<std::string>> attached;
};
DimensionScales DescribeDimensionScales(const Object& parent, const std::string& name);

}  // namespace uavsec::h5

#endif  // UAVSEC_H5_CONTENTS_H_
