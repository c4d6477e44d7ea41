#ifndef UAVSEC_IO_HDF5_INTERFACE_H_
#define UAVSEC_IO_HDF5_INTERFACE_H_

// The only code in uavsec that talks to the HDF5 C API. Everything else reads and writes through
// these few functions; errors come back as FileError with the file and object named.

#include <cstdint>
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

 private:
  std::int64_t id_ = -1;
  std::string path_;
};

Object CreateFile(const std::string& path);  // truncates
Object OpenFile(const std::string& path, bool writable);
void FlushFile(const Object& file);

Object CreateGroup(const Object& parent, const std::string& name);
Object OpenGroup(const Object& parent, const std::string& name);
bool Exists(const Object& parent, const std::string& name);  // a link (group or dataset)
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
// A 1-D dataset of variable-length strings.
void WriteStringDataset(const Object& parent, const std::string& name,
                        const std::vector<std::string>& data);

struct DoubleArray {
  std::vector<double> data;
  std::vector<std::uint64_t> dims;
};
DoubleArray ReadDoubleDataset(const Object& parent, const std::string& name);
std::vector<std::int64_t> ReadIntDataset(const Object& parent, const std::string& name);
std::vector<std::string> ReadStringDataset(const Object& parent, const std::string& name);

// Writes a file under a temporary name in the same directory and publishes it with
// fsync + rename + fsync(directory): readers see either no file or the complete one, and a
// process killed before Commit() leaves only the temporary, never `final_path`.
class AtomicFile {
 public:
  explicit AtomicFile(std::string final_path);
  ~AtomicFile();  // removes the temporary unless committed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  const Object& root() const { return file_; }
  // Replaces the fresh temporary by what `fill(temp_path)` writes there (e.g. a copy of an
  // existing file) and opens it for writing: the way to modify a file atomically.
  template <typename Fill>
  void Reopen(Fill fill) {
    file_.Close();
    fill(temp_path_);
    file_ = OpenFile(temp_path_, /*writable=*/true);
  }
  const std::string& temp_path() const { return temp_path_; }
  void Commit();

 private:
  std::string final_path_;
  std::string temp_path_;
  Object file_;
  bool committed_ = false;
};

// The suffix every temporary file carries; a campaign discards these on resume.
inline constexpr const char* kTempSuffix = ".partial";

// Throws FileError unless `path`'s directory exists and is writable: checked before any work,
// so a run that could not publish its result fails at once.
void CheckWritableDestination(const std::string& path);

// fsync of a file and of a directory (used by AtomicFile and by the campaign's publishing).
void SyncPath(const std::string& path);
void SyncDirectoryOf(const std::string& path);

}  // namespace uavsec::h5

#endif  // UAVSEC_IO_HDF5_INTERFACE_H_
