// Datasets: numbers, vectors, matrices and strings, written chunked with Fletcher32 and read back
// with their shapes checked; dimension scales.

#include <hdf5_hl.h>

#include <algorithm>

#include "uavsec/h5/hdf5_interface.h"
#include "uavsec/h5/internal.h"

namespace uavsec::h5 {
namespace {

hid_t MakeSpace(const std::vector<std::uint64_t>& dims) {
  if (dims.empty()) return H5Screate(H5S_SCALAR);
  std::vector<hsize_t> d(dims.begin(), dims.end());
  return H5Screate_simple(static_cast<int>(d.size()), d.data(), nullptr);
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

std::string ShapeText(const std::vector<std::uint64_t>& dims) {
  std::string out;
  for (size_t i = 0; i < dims.size(); ++i) out += (i ? " x " : "") + std::to_string(dims[i]);
  return out.empty() ? "scalar" : out;
}

}  // namespace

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
  // HDF5 converts no string between character sets: read an ASCII one (GNU Octave) as ASCII.
  H5Tset_cset(type.id, H5Tget_cset(file_type.id));
  std::string packed(count * width, '\0');
  if (count > 0) ReadAll(parent, set.id, type.id, packed.data(), name);
  for (std::uint64_t i = 0; i < count; ++i) {
    std::string s = packed.substr(i * width, width);
    s.resize(std::min(s.find('\0'), s.size()));
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace uavsec::h5
