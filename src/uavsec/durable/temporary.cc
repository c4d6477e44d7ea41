#include "uavsec/durable/temporary.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>

#include "uavsec/durable/fault_injection.h"
#include "uavsec/error.h"
#include "uavsec/text.h"

namespace uavsec::durable {

namespace fs = std::filesystem;

std::string SystemReason(int error) {
  // A process at its open-file limit sees it everywhere; naming the limit says what to raise.
  if (error == EMFILE) {
    struct rlimit limit = {};
    ::getrlimit(RLIMIT_NOFILE, &limit);
    return "too many open files (the open-file limit, ulimit -n, is " +
           std::to_string(limit.rlim_cur) + ")";
  }
  return text::LowercaseFirst(std::strerror(error));
}

void SyncPath(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) throw FileError("cannot open '" + path + "' to sync it: " + SystemReason(errno));
  const int rc = ::fsync(fd);
  const int error = errno;
  ::close(fd);
  if (rc != 0) throw FileError("cannot write '" + path + "' (fsync): " + SystemReason(error));
}

void SyncDirectoryOf(const std::string& path) {
  fs::path dir = fs::path(path).parent_path();
  if (dir.empty()) dir = ".";
  SyncPath(dir.string());
}

namespace {

// The file a symbolic link `path` points to (relative targets resolved against its directory);
// `path` itself when it is not a link. A link to a missing file is refused: writing through it
// would create a file the user did not name.
std::string ResolveOutput(const std::string& path) {
  std::error_code ec;
  if (!fs::is_symlink(fs::symlink_status(path, ec))) return path;
  const fs::path target = fs::canonical(path, ec);
  if (ec == std::errc::too_many_symbolic_link_levels) {
    throw FileError("cannot write '" + path + "': it is a loop of symbolic links");
  }
  if (ec) {
    throw FileError("cannot write '" + path +
                    "': it is a symbolic link to a missing file (remove the link or create "
                    "its target)");
  }
  return target.string();
}

// ".<host>-<pid>-<18 digits>.partial": the longest suffix a temporary adds to the output's name.
constexpr int kTempRandomDigits = 18;
constexpr size_t kTempSuffixMaxLength = 1 + 8 + 1 + 10 + 1 + kTempRandomDigits + 8;

// Temporaries registered for removal by the signal handler: fixed buffers, no allocation.
constexpr int kMaxTemps = 64;
char g_temp_paths[kMaxTemps][PATH_MAX];
std::atomic<int> g_temp_used[kMaxTemps];

extern "C" void RemoveTempsAndDie(int sig) {
  for (int i = 0; i < kMaxTemps; ++i) {
    if (g_temp_used[i].load() == 1) ::unlink(g_temp_paths[i]);
  }
  if (sig == SIGXCPU) {  // the environment's limit, not a kill: a file error's exit, one line
    static const char kMessage[] = "uavsec: error: the CPU time limit (ulimit -t) was reached\n";
    [[maybe_unused]] const ssize_t n = ::write(2, kMessage, sizeof kMessage - 1);
    ::_exit(kExitFile);
  }
  std::signal(sig, SIG_DFL);  // re-raised with the default action: the status says "killed"
  ::raise(sig);
}

int RegisterTemp(const std::string& path) {
  InstallSignalHandlers();
  if (path.size() >= PATH_MAX) return -1;
  for (int i = 0; i < kMaxTemps; ++i) {
    int expected = 0;
    if (g_temp_used[i].compare_exchange_strong(expected, 2)) {  // 2: being written
      std::memcpy(g_temp_paths[i], path.c_str(), path.size() + 1);
      g_temp_used[i].store(1);
      return i;
    }
  }
  return -1;  // table full: this temporary is not removed on a signal (never with uavsec's use)
}

void UnregisterTemp(int slot) {
  if (slot >= 0) g_temp_used[slot].store(0);
}

// Removes `<output>.<this host>-<pid>-<random>.partial` whose process is gone (a killed run).
void RemoveStaleTemps(const std::string& final_path) {
  fs::path dir = fs::path(final_path).parent_path();
  if (dir.empty()) dir = ".";
  const std::string output = fs::path(final_path).filename().string();
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (DeadLocalTemporaryOf(it->path().filename().string()) == output) {
      std::error_code ignored;
      fs::remove(it->path(), ignored);
    }
  }
}

}  // namespace

void InstallSignalHandlers() {
  static const bool installed = [] {
    // Every signal whose default action ends the process and that a user or a batch system
    // sends (SIGKILL cannot be caught: a killed run's temporary is removed by the next run).
    for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGUSR1, SIGUSR2, SIGALRM, SIGVTALRM, SIGPROF,
                    SIGXCPU}) {
      struct sigaction old = {};
      sigaction(sig, nullptr, &old);
      if (old.sa_handler == SIG_IGN) continue;  // e.g. nohup: keep ignoring
      struct sigaction action = {};
      action.sa_handler = RemoveTempsAndDie;
      sigemptyset(&action.sa_mask);
      sigaction(sig, &action, nullptr);
    }
    return true;
  }();
  (void)installed;
}

std::string HostTag() {
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  std::uint32_t h = 2166136261u;  // FNV-1a of the host name
  for (const char* c = host; *c; ++c) h = (h ^ static_cast<unsigned char>(*c)) * 16777619u;
  char tag[16];
  std::snprintf(tag, sizeof tag, "%08x", h);
  return tag;
}

std::optional<TemporaryInfo> ParseTemporaryName(const std::string& name) {
  // <output>.<8 hex host tag>-<pid>-<random>.partial, read from the end: the tag and the numbers
  // hold no '.' or '-', so the split is unique.
  std::string_view rest = name;
  if (!rest.ends_with(kTempSuffix)) return std::nullopt;
  rest.remove_suffix(std::string_view(kTempSuffix).size());
  const std::size_t counter_dash = rest.rfind('-');
  if (counter_dash == std::string_view::npos) return std::nullopt;
  std::string_view counter = rest.substr(counter_dash + 1);
  if (!text::ConsumeDigits(counter, 1, kTempRandomDigits) || !counter.empty()) return std::nullopt;
  rest = rest.substr(0, counter_dash);
  const std::size_t pid_dash = rest.rfind('-');
  if (pid_dash == std::string_view::npos) return std::nullopt;
  std::string_view pid_text = rest.substr(pid_dash + 1);
  const std::optional<std::int64_t> pid = text::ConsumeDigits(pid_text, 1, 10);
  if (!pid || !pid_text.empty()) return std::nullopt;
  rest = rest.substr(0, pid_dash);
  // (.+) then "." and the 8 lower-case hex digits of the host tag.
  if (rest.size() < 10 || rest[rest.size() - 9] != '.') return std::nullopt;
  const std::string_view tag = rest.substr(rest.size() - 8);
  if (!std::all_of(tag.begin(), tag.end(),
                   [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); })) {
    return std::nullopt;
  }
  TemporaryInfo t;
  t.output = std::string(rest.substr(0, rest.size() - 9));
  t.host_tag = std::string(tag);
  t.pid = static_cast<long>(*pid);
  t.local = t.host_tag == HostTag();
  // A PID no process can have is not taken for a dead writer's: its temporary is never removed.
  if (t.local && t.pid > 0 && t.pid <= std::numeric_limits<pid_t>::max()) {
    t.alive = ::kill(static_cast<pid_t>(t.pid), 0) == 0 || errno != ESRCH;
  }
  return t;
}

std::optional<std::string> DeadLocalTemporaryOf(const std::string& name) {
  const std::optional<TemporaryInfo> t = ParseTemporaryName(name);
  if (!t || !t->local || t->alive || t->pid == ::getpid()) return std::nullopt;
  return t->output;
}

void RequireFreeSpace(const std::string& path, std::uint64_t bytes) {
  struct rlimit file_size = {};
  if (::getrlimit(RLIMIT_FSIZE, &file_size) == 0 && file_size.rlim_cur != RLIM_INFINITY &&
      file_size.rlim_cur < bytes) {
    throw FileError("cannot write '" + path + "': file too large (it needs about " +
                    std::to_string(bytes / 1024) + " KiB; the file size limit, ulimit -f, is " +
                    std::to_string(file_size.rlim_cur / 1024) + " KiB)");
  }
  fs::path dir = fs::path(ResolveOutput(path)).parent_path();
  if (dir.empty()) dir = ".";
  struct statvfs st = {};
  if (::statvfs(dir.c_str(), &st) != 0) return;  // unknown: the writes themselves will tell
  const std::uint64_t available = st.f_bavail * st.f_frsize;
  if (available < bytes) {
    throw FileError("cannot write '" + path + "': no space left on device (it needs about " +
                    std::to_string(bytes / 1024) + " KiB, " + std::to_string(available / 1024) +
                    " KiB are free in '" + dir.string() + "')");
  }
}

void CheckWritableDestination(const std::string& path) {
  if (path.empty()) throw InputError("an output file name is empty");
  const std::string target = ResolveOutput(path);
  fs::path dir = fs::path(target).parent_path();
  if (dir.empty()) dir = ".";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw FileError("cannot write '" + path + "': directory '" + dir.string() + "' does not exist");
  }
  if (::access(dir.c_str(), W_OK) != 0) {
    throw FileError("cannot write '" + path + "': directory '" + dir.string() +
                    "' is not writable: " + SystemReason(errno));
  }
  if (fs::is_directory(target, ec)) {
    throw FileError("cannot write '" + path + "': it is a directory");
  }
  struct stat st = {};
  // Publishing renames a temporary over the target: a device, FIFO or socket would be replaced
  // by a regular file (as root, /dev/null itself).
  if (::stat(target.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    throw InputError("cannot write '" + path +
                     "': it is not a regular file (a device, FIFO or socket); write to a file");
  }
  if (::stat(target.c_str(), &st) == 0 && (st.st_mode & 0222) == 0) {
    throw FileError("cannot write '" + path + "': permission denied (the file is read-only)");
  }
  const long name_max = ::pathconf(dir.c_str(), _PC_NAME_MAX);
  const size_t limit = name_max > 0 ? static_cast<size_t>(name_max) : NAME_MAX;
  const size_t length = fs::path(target).filename().string().size();
  if (length + kTempSuffixMaxLength > limit) {
    throw FileError("cannot write '" + path + "': its name has " + std::to_string(length) +
                    " characters; with the temporary suffix it would exceed the file system's "
                    "limit of " +
                    std::to_string(limit) + " (use at most " +
                    std::to_string(limit - kTempSuffixMaxLength) + ")");
  }
}

TempPath::TempPath(const std::string& final_path)
    : shown_as_(final_path), final_path_(ResolveOutput(final_path)) {
  CheckWritableDestination(final_path);
  RemoveStaleTemps(final_path_);
  TakeNewName();
}

// About 60 random bits: a name nobody can plant a file or symbolic link at in advance.
void TempPath::TakeNewName() {
  UnregisterTemp(slot_);
  std::random_device device;
  const std::uint64_t random =
      ((std::uint64_t{device()} << 32) ^ device()) % 1'000'000'000'000'000'000ull;
  temp_path_ = final_path_ + "." + HostTag() + "-" + std::to_string(::getpid()) + "-" +
               std::to_string(random) + kTempSuffix;
  slot_ = RegisterTemp(temp_path_);
}

void TempPath::AvoidTakenName() {
  struct stat st = {};
  for (int attempt = 1; ::lstat(temp_path_.c_str(), &st) == 0; ++attempt) {
    if (attempt == kNameAttempts) {
      throw FileError("cannot write '" + shown_as_ + "': " + std::to_string(kNameAttempts) +
                      " random temporary names beside it are taken");
    }
    TakeNewName();
  }
}

int TempPath::OpenExclusive() {
  for (int attempt = 1;; ++attempt) {
    const int fd =
        ::open(temp_path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd >= 0) return fd;
    const int error = errno;
    if (error != EEXIST || attempt == kNameAttempts) {
      throw FileError("cannot write '" + shown_as_ + "': " + SystemReason(error));
    }
    TakeNewName();
  }
}

TempPath::~TempPath() {
  UnregisterTemp(slot_);
  if (published_) return;
  ::unlink(temp_path_.c_str());
}

void TempPath::Publish() {
  SyncPath(temp_path_);
  MaybeInjectFault("before-rename");
  if (::rename(temp_path_.c_str(), final_path_.c_str()) != 0) {
    throw FileError("cannot write '" + shown_as_ +
                    "' (rename of its temporary): " + SystemReason(errno));
  }
  published_ = true;
  UnregisterTemp(slot_);
  slot_ = -1;
  SyncDirectoryOf(final_path_);
}

bool TempPath::PublishIfAbsent() {
  SyncPath(temp_path_);
  if (::link(temp_path_.c_str(), final_path_.c_str()) != 0) {
    const int error = errno;
    if (error == EEXIST) return false;  // the destructor removes the temporary
    if (error != EPERM && error != ENOTSUP && error != EXDEV) {
      throw FileError("cannot write '" + shown_as_ +
                      "' (link of its temporary): " + SystemReason(error));
    }
    Publish();  // a file system without hard links: rename, the last writer wins
    return true;
  }
  // Published under its final name; the temporary name goes (a failure leaves only a stale
  // temporary that the next writer of this output removes).
  ::unlink(temp_path_.c_str());
  published_ = true;
  UnregisterTemp(slot_);
  slot_ = -1;
  SyncDirectoryOf(final_path_);
  return true;
}

}  // namespace uavsec::durable
