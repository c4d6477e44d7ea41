#ifndef UAVSEC_H5_HDF5_INTERFACE_H_
#define UAVSEC_H5_HDF5_INTERFACE_H_

// The storage layer: uavsec's wrapper of the HDF5 C API, which only src/uavsec/h5/ includes.
// Files, groups, attributes and datasets, read and written through these few functions; errors
// come back as FileError with the file and object named. It knows HDF5, not uavsec's file kinds
// (io/ builds those on it).

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace uavsec::h5 {

// An open HDF5 object (file or group). Move-only; closes on destruction.
class Object {
 public:
  Object() = default;
  explicit Object(std::int64_t id, std::string path) : id_(id), path_(std::move(path)) {}
  Object(Object&& other) noexcept;
  Object& operator=(Object&& other) noexcept;
  Object(const Object&) = delete;
  Object& operator=(const Object&) = delete;
  ~Object();
  std::int64_t id() const { return id_; }
  const std::string& path() const { return path_; }  // file path + object name, for messages
  void Close();
  // Gives up ownership: returns the id without closing it.
  std::int64_t Release() {
    const std::int64_t id = id_;
    id_ = -1;
    return id;
  }

 private:
  std::int64_t id_ = -1;
  std::string path_;
};

// Files are written in the HDF5 1.10 format, whose metadata (superblock, object headers, heaps,
// indices) carries checksums; every non-empty dataset is chunked with the Fletcher32 filter, so
// corrupted data or metadata is an error, never a value. Files of older formats are still read.
Object CreateFile(const std::string& path);  // truncates
// `shown_as` names the file in messages (default: `path`).
Object OpenFile(const std::string& path, bool writable, const std::string& shown_as = "");
void FlushFile(const Object& file);
// Closes `file` and throws FileError if HDF5 could not write it out.
void CloseFile(Object& file);

Object CreateGroup(const Object& parent, const std::string& name);
Object OpenGroup(const Object& parent, const std::string& name);
bool Exists(const Object& parent, const std::string& name);  // a link (group or dataset)
// Whether the link `name` (Exists) leads to an object: false for a dangling soft link.
bool LinkResolves(const Object& parent, const std::string& name);
void DeleteLink(const Object& parent, const std::string& name);
std::vector<std::string> ListChildren(const Object& parent);

// Copies object `name` of `source` (a group with everything below it; "." for the root) to
// `destination`/`new_name`.
void CopyObject(const Object& source, const std::string& name, const Object& destination,
                const std::string& new_name);

// Attributes: scalars and strings on a file or group.
void WriteAttribute(const Object& obj, const std::string& name, double value);
void WriteAttribute(const Object& obj, const std::string& name, std::int64_t value);
void WriteAttribute(const Object& obj, const std::string& name, std::uint64_t value);
void WriteAttribute(const Object& obj, const std::string& name, const std::string& value);
bool HasAttribute(const Object& obj, const std::string& name);
double ReadDoubleAttribute(const Object& obj, const std::string& name);
std::int64_t ReadIntAttribute(const Object& obj, const std::string& name);
// An unsigned 64-bit integer attribute (seeds). A signed 64-bit one is read as its bits: files
// that stored seeds as int64 hold the seeds >= 2^63 as negative numbers.
std::uint64_t ReadUint64Attribute(const Object& obj, const std::string& name);
std::string ReadStringAttribute(const Object& obj, const std::string& name);
std::vector<std::string> ListAttributes(const Object& obj);

// Datasets of doubles (row-major, `dims` = rows [, cols]) and of 64-bit integers.
// `units` is stored as the dataset's "units" attribute when non-empty.
void WriteDataset(const Object& parent, const std::string& name, const std::vector<double>& data,
                  const std::vector<std::uint64_t>& dims, const std::string& units);
void WriteDataset(const Object& parent, const std::string& name,
                  const std::vector<std::int64_t>& data, const std::vector<std::uint64_t>& dims,
                  const std::string& units);
// Typed datasets of doubles, shapes checked. A vector is stored as N; a matrix as rows x cols,
// row-major on disk whatever Eigen's (column-major) layout. ReadVector throws FileError unless
// the dataset is 1-D with `size` entries (-1: any), ReadMatrix unless it is rows x cols (rows -1:
// any).
void WriteVector(const Object& parent, const std::string& name, std::span<const double> v,
                 const std::string& units);
inline void WriteVector(const Object& parent, const std::string& name, const Eigen::VectorXd& v,
                        const std::string& units) {
  WriteVector(parent, name, std::span<const double>(v.data(), static_cast<size_t>(v.size())),
              units);
}
void WriteMatrix(const Object& parent, const std::string& name,
                 const Eigen::Ref<const Eigen::MatrixXd>& m, const std::string& units);
Eigen::VectorXd ReadVector(const Object& parent, const std::string& name, std::int64_t size = -1);
Eigen::MatrixXd ReadMatrix(const Object& parent, const std::string& name, std::int64_t rows,
                           std::int64_t cols);

// A 1-D dataset of fixed-length strings (as long as the longest; variable-length ones are read).
void WriteStringDataset(const Object& parent, const std::string& name,
                        const std::vector<std::string>& data);

// Makes the 1-D dataset `scale` of `group` its dimension scale (HDF5 DS API) and attaches it to
// dimension 0 of every other dataset there, so that netCDF readers (xarray with h5netcdf) see
// one named dimension; every other dataset must be 1-D of the scale's length.
void AttachDimensionScale(const Object& group, const std::string& scale);

struct DoubleArray {
  std::vector<double> data;
  std::vector<std::uint64_t> dims;
};
DoubleArray ReadDoubleDataset(const Object& parent, const std::string& name);
std::vector<std::int64_t> ReadIntDataset(const Object& parent, const std::string& name);
std::vector<std::string> ReadStringDataset(const Object& parent, const std::string& name);

// What a child link or an attribute holds, for listings and format checks (no data is read).
enum class TypeClass { kNone, kFloat, kSigned, kUnsigned, kString, kOther };
const char* TypeName(TypeClass t);  // "", "double", "int64", "uint64", "string", "other"
struct ChildInfo {
  bool is_group = false;
  TypeClass type = TypeClass::kNone;  // of a dataset's elements
  std::vector<std::uint64_t> dims;    // of a dataset
};
ChildInfo DescribeChild(const Object& parent, const std::string& name);
// `scalar`: the attribute must hold one value (an error otherwise).
TypeClass AttributeType(const Object& obj, const std::string& name, bool scalar = true);
// A group or dataset, for reading its attributes.
Object OpenObject(const Object& parent, const std::string& name);

}  // namespace uavsec::h5

#endif  // UAVSEC_H5_HDF5_INTERFACE_H_
