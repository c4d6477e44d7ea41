#ifndef UAVSEC_DURABLE_TEMPORARY_H_
#define UAVSEC_DURABLE_TEMPORARY_H_

// Durable outputs, apart from any file format: a file is written under a temporary name beside
// its destination and published by rename, so readers see no file or the whole one, and a killed
// run leaves only a temporary, which the signal handlers, the next writer of the output or a
// resumed campaign remove. These are process and file-system concerns (signals, PIDs, fsync, free
// space, name limits) that HDF5 files (h5::AtomicFile) and text files (files.h) share: they live
// outside namespace h5, so that the storage layer knows HDF5 only and a text file needs no HDF5.

#include <cstdint>
#include <optional>
#include <string>

namespace uavsec::durable {

// The system's reason for `error` (an errno value), lower case, for messages: "no such file or
// directory".
std::string SystemReason(int error);

// fsync of a file and of a directory (used by AtomicFile and by the campaign's publishing).
void SyncPath(const std::string& path);
void SyncDirectoryOf(const std::string& path);

// Throws FileError unless `path`'s directory exists and is writable, `path` is not a directory,
// a read-only file, or a dangling symbolic link, and its temporary name fits the file system's
// NAME_MAX: checked before any work, so a run that could not publish its result fails at once.
void CheckWritableDestination(const std::string& path);

// Throws FileError "no space left on device" naming `path` unless its file system has at least
// `bytes` available, and "file too large" unless the file size limit (ulimit -f) allows them
// (for writers that cannot survive a failed write midway).
void RequireFreeSpace(const std::string& path, std::uint64_t bytes);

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

// Installs, once, the handlers that remove the registered temporaries on the terminating signals
// a user or a batch system sends (SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGUSR1/2, SIGALRM,
// SIGVTALRM, SIGPROF), then die of the signal; on SIGXCPU (ulimit -t) they exit 3 with one line.
// Signals the process inherited as ignored stay ignored. The first TempPath calls it too.
void InstallSignalHandlers();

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

}  // namespace uavsec::durable

#endif  // UAVSEC_DURABLE_TEMPORARY_H_
