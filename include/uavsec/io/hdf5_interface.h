#ifndef UAVSEC_IO_HDF5_INTERFACE_H_
#define UAVSEC_IO_HDF5_INTERFACE_H_

// The only code in uavsec that talks to the HDF5 C API. Everything else reads and writes through
// these few functions; errors come back as FileError with the file and object named.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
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

// True when libhdf5 was built thread-safe (H5is_library_threadsafe).
bool LibraryIsThreadSafe();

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

// Reads every attribute and every dataset below `root` (its whole file when `root` is a file):
// throws FileError at the first checksum mismatch, unreadable object or size the file cannot
// hold. What a reader that trusts a file calls first.
void VerifyContents(const Object& root);

// The suffix every temporary file carries; a campaign discards these on resume.
inline constexpr const char* kTempSuffix = ".partial";

// The temporary name beside an output: `final_path` with ".<host>-<pid>-<random>.partial"
// appended, in the directory of the file a symbolic link `final_path` points to (the target is
// written, the link kept). Construction checks the destination (CheckWritableDestination),
// removes stale temporaries of the same output left by dead processes of this host, and
// registers the temporary so that a terminating signal (InstallSignalHandlers) removes it before
// the process dies.
class TempPath {
 public:
  explicit TempPath(const std::string& final_path);
  ~TempPath();  // removes the temporary unless published
  TempPath(const TempPath&) = delete;
  TempPath& operator=(const TempPath&) = delete;
  const std::string& path() const { return temp_path_; }
  const std::string& shown_as() const { return shown_as_; }      // the name the user gave
  const std::string& final_path() const { return final_path_; }  // symbolic links resolved
  // fsync of the temporary, rename over final_path(), fsync of its directory.
  void Publish();
  // Publishes only if nothing exists at final_path() (a hard link; rename where the file system
  // has none); returns whether it did. The temporary is removed either way.
  bool PublishIfAbsent();
  // Creates the temporary (O_CREAT | O_EXCL | O_NOFOLLOW) and returns its descriptor, taking a
  // new name while something holds it (a file, or a symbolic link planted to redirect the
  // write), which is never opened; errors name shown_as().
  int OpenExclusive();
  // Takes new names while something exists at path().
  void AvoidTakenName();
  static constexpr int kNameAttempts = 8;

 private:
  void TakeNewName();
  std::string shown_as_, final_path_, temp_path_;
  int slot_ = -1;  // in the signal handler's table
  bool published_ = false;
};

// Creates the HDF5 file at `temp`'s name exclusively (H5F_ACC_EXCL), taking new names while
// something holds it (TempPath::RetryIfNameTaken); the Object is named temp.shown_as().
Object CreateExclusively(TempPath& temp);

// Installs, once, the handlers that remove the registered temporaries on the terminating signals
// a user or a batch system sends (SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGUSR1/2, SIGALRM,
// SIGVTALRM, SIGPROF), then die of the signal; on SIGXCPU (ulimit -t) they exit 3 with one line.
// Signals the process inherited as ignored stay ignored. The first TempPath calls it too.
void InstallSignalHandlers();

// Writes a file under a temporary name in the same directory and publishes it with
// fsync + rename + fsync(directory): readers see either no file or the complete one, and a
// process killed before Commit() leaves only the temporary, never `final_path`.
class AtomicFile {
 public:
  explicit AtomicFile(const std::string& final_path);
  ~AtomicFile();  // removes the temporary unless committed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  const Object& root() const { return file_; }
  const std::string& temp_path() const { return temp_.path(); }
  void Commit();

 private:
  TempPath temp_;
  Object file_;
};

// Writes `text` to `path` atomically (TempPath); every step (write, fsync, close, rename) is
// checked, and a failure throws FileError naming `path` and the system's reason.
void WriteTextFileAtomically(const std::string& path, const std::string& text);
// The contents of the regular file `path` (scenario, campaign and identity files), at most
// `max_bytes`: a device (/dev/zero), FIFO or oversized file is a FileError naming it, never an
// endless read. `what` names the file's role in messages.
std::string ReadTextFile(const std::string& path, const std::string& what,
                         std::uint64_t max_bytes = 1 << 20);
// The same, but publishes only if `path` does not exist yet (TempPath::PublishIfAbsent);
// returns whether it did.
bool WriteTextFileIfAbsent(const std::string& path, const std::string& text);

// A tag of this host's name (8 hex digits) in temporary names: pids are checked on their host.
std::string HostTag();
// What a temporary's name (TempPath) says of its writer: the output it becomes, the writer's
// host tag and PID, and whether that process is of this host and still alive (a PID of
// another host cannot be checked: `local` is false and `alive` unknown, reported as true).
struct TemporaryInfo {
  std::string output, host_tag;
  long pid = 0;
  bool local = false, alive = true;
};
// nullopt for a name that is not a temporary's.
std::optional<TemporaryInfo> ParseTemporaryName(const std::string& name);
// The output a temporary named `name` (TempPath) belongs to, if its writer was a process of
// this host that is gone; nullopt for any other name.
std::optional<std::string> DeadLocalTemporaryOf(const std::string& name);

// Byte-for-byte copy of `source` to the temporary `temp`, created exclusively (errors name
// `source`); returns the identity of what was copied, for Unchanged().
struct FileIdentity {
  std::uint64_t device = 0, inode = 0, size = 0, mtime_ns = 0, content_hash = 0;
  bool operator==(const FileIdentity&) const = default;
};
FileIdentity CopyFileContents(const std::string& source, TempPath& temp);
// The identity of the file now at `path` (content hash included).
FileIdentity IdentityOf(const std::string& path);

// Fault injection for the durability tests (UAVSEC_FAULT_KILL_AT, see hdf5_interface.cc).
void MaybeInjectFault(const char* point);

// Throws FileError unless `path`'s directory exists and is writable, `path` is not a directory,
// a read-only file, or a dangling symbolic link, and its temporary name fits the file system's
// NAME_MAX: checked before any work, so a run that could not publish its result fails at once.
void CheckWritableDestination(const std::string& path);

// Throws InputError naming `option` when the output path `out` is one of `inputs` (files or
// directories) or lies inside one, symlinks and relative paths resolved: an output never
// overwrites an input.
void CheckOutputOutsideInputs(const std::string& option, const std::string& out,
                              const std::vector<std::string>& inputs);

// Throws FileError "no space left on device" naming `path` unless its file system has at least
// `bytes` available, and "file too large" unless the file size limit (ulimit -f) allows them
// (for writers that cannot survive a failed write midway).
void RequireFreeSpace(const std::string& path, std::uint64_t bytes);

// Ends the process with `status`. After a failed file close libhdf5's own shutdown can crash, so
// it is skipped, and so are the at-exit handlers (leak checkers would report the library state
// that shutdown frees); otherwise the process exits normally.
[[noreturn]] void Exit(int status);

// Whether this HDF5 build may be called from several threads at once (--enable-threadsafe).
bool LibraryIsThreadSafe();

// fsync of a file and of a directory (used by AtomicFile and by the campaign's publishing).
void SyncPath(const std::string& path);
void SyncDirectoryOf(const std::string& path);

}  // namespace uavsec::h5

#endif  // UAVSEC_IO_HDF5_INTERFACE_H_
