// uavsec: plan, evaluate and compare energy-efficient full-duplex UAV secrecy links.
#include <fcntl.h>
#include <poll.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <iostream>
#include <map>
#include <new>
#include <string>
#include <vector>

#include "cli.h"
#include "uavsec/durable/temporary.h"
#include "uavsec/error.h"
#include "uavsec/h5/library.h"
#include "uavsec/plan/algorithm.h"
#include "uavsec/printable.h"
#include "uavsec/version.h"

namespace {

constexpr const char* kUsage = R"(usage: uavsec [--help] [--version] COMMAND [ARGS]

commands:
  scenario show [FILE] [--KEY VALUE ...]   print the resolved scenario and derived values
  plan [--scenario FILE] [--KEY VALUE ...] --algorithm A --out design.h5
                                           plan a design: ALGORITHMS
  evaluate design.h5 [--samples-per-slot N | --rel-stderr R] [--seed S] [--threads K]
                                           Monte Carlo truth of a design, added to its file
  design import FILE --name LABEL --out design.h5 [--scenario FILE] [--KEY VALUE ...]
                                           a design made elsewhere (CSV, MAT, HDF5) as a design file
  campaign run FILE --out DIR [--resume] [--dry-run] [--shard K/M] [--threads K]
  campaign status DIR [--json]
  campaign merge DIR... --out results.h5
  campaign compare results.h5 [--json | --summary] [--csv FILE|-] [--where KEY=VALUE]...
                                           sweeps: plan + evaluate every job, see their state,
                                           merge, compare
  info FILE [--json | --check]             summarize or check any uavsec HDF5 file
  info --formats                           the declared file formats (Markdown)
  help [COMMAND [ACTION]]                  this help, or a command's (as COMMAND [ACTION] --help)

'uavsec help COMMAND [ACTION]' describes a command's arguments and options.
exit codes: 0 ok, 1 internal error, 2 invalid input, 3 file error, 4 some campaign jobs failed
)";

// Whether descriptor 1 was closed when the process started.
bool g_stdout_was_closed = false;

// The address space a run needs beyond what the process holds at start: libhdf5 1.10 and Ceres
// do not survive an allocation that fails inside them (SIGSEGV, SIGABRT), so a memory limit
// (ulimit -v) that leaves less is refused at once, exit 3.
constexpr std::size_t kHeadroomBytes = std::size_t{96} << 20;

void RequireAddressSpaceHeadroom() {
  struct rlimit limit = {};
  if (::getrlimit(RLIMIT_AS, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) return;
  void* probe = ::mmap(nullptr, kHeadroomBytes, PROT_READ | PROT_WRITE,
                       MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
  if (probe != MAP_FAILED) {
    ::munmap(probe, kHeadroomBytes);
    return;
  }
  std::fprintf(stderr,
               "uavsec: error: out of memory (the memory limit, ulimit -v, is %llu KiB): uavsec "
               "needs %zu MiB of address space beyond what it holds at start\n",
               static_cast<unsigned long long>(limit.rlim_cur / 1024), kHeadroomBytes >> 20);
  std::exit(uavsec::kExitFile);
}

// Before anything opens a file: a closed descriptor 0-2 would be taken by the first file opened
// (a shard's lock file would receive the progress lines), so each is opened on /dev/null, and a
// closed standard output on a pipe without reader, so that writing a result there fails as on a
// closed pipe. SIGPIPE and SIGXFSZ are ignored: a closed pipe and a file size limit are write
// errors (EPIPE, EFBIG) that the writers report, not deaths that leave temporaries behind.
void PrepareProcess() {
  bool closed[3] = {};
  for (int fd = 0; fd < 3; ++fd) {
    closed[fd] = ::fcntl(fd, F_GETFD) == -1 && errno == EBADF;
    if (closed[fd]) ::open("/dev/null", O_RDWR);  // the lowest free descriptor: `fd`
  }
  int pipe_fds[2];
  if (closed[1] && ::pipe(pipe_fds) == 0) {
    ::dup2(pipe_fds[1], 1);
    ::close(pipe_fds[0]);
    ::close(pipe_fds[1]);
  }
  g_stdout_was_closed = closed[1];
  RequireAddressSpaceHeadroom();
  std::signal(SIGPIPE, SIG_IGN);
  std::signal(SIGXFSZ, SIG_IGN);
  uavsec::durable::InstallSignalHandlers();
}

// Whether standard output is a pipe whose reader has closed it (a write there failed with EPIPE
// before the final check, which cannot see that errno any more).
bool ReaderIsGone() {
  struct pollfd p = {1, POLLOUT, 0};
  return ::poll(&p, 1, 0) == 1 && (p.revents & POLLERR) != 0;
}

// Output lost on a full disk or a closed pipe is an error, not a success: the buffered standard
// output is written out and checked before the exit status is decided. A command that wrote
// nothing there has lost nothing.
int CheckStandardOutput(int status) {
  errno = 0;
  bool failed = std::fflush(stdout) != 0;
  int error = errno;
  std::cout.flush();
  failed = failed || !std::cout || std::ferror(stdout);
  const bool reader_gone = failed && ReaderIsGone();
  if (std::fclose(stdout) != 0 && !failed) failed = true, error = errno;
  if (!failed) return status;
  std::string reason = g_stdout_was_closed ? "it is closed"
                       : error != 0        ? std::strerror(error)
                       : reader_gone       ? "broken pipe"
                                           : "write error";
  reason[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(reason[0])));
  std::cerr << "uavsec: error: cannot write standard output: " << reason << "\n";
  return status == uavsec::kExitOk || status == uavsec::kExitJobsFailed ? uavsec::kExitFile
                                                                        : status;
}

// The address-space limit, for the out-of-memory message.
std::string MemoryLimit() {
  struct rlimit limit = {};
  if (::getrlimit(RLIMIT_AS, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) return "";
  return " (the memory limit, ulimit -v, is " + std::to_string(limit.rlim_cur / 1024) + " KiB)";
}

int Run(int argc, char** argv);

}  // namespace

int main(int argc, char** argv) {
  PrepareProcess();
  uavsec::h5::Exit(CheckStandardOutput(Run(argc, argv)));
}

namespace {

int Run(int argc, char** argv) {
  using namespace uavsec;
  std::vector<std::string> all(argv + 1, argv + argc);
  const std::map<std::string, int (*)(const std::vector<std::string>&)> commands = {
      {"scenario", cli::ScenarioCommand}, {"plan", cli::PlanCommand},
      {"evaluate", cli::EvaluateCommand}, {"info", cli::InfoCommand},
      {"campaign", cli::CampaignCommand}, {"design", cli::DesignCommand},
  };
  // help COMMAND [ACTION] is COMMAND [ACTION] --help.
  if (all.size() >= 2 && all[0] == "help" && all[1] != "help" && !all[1].starts_with("-")) {
    std::string names;
    for (const auto& [name, run] : commands) names += (names.empty() ? "" : ", ") + name;
    if (!commands.count(all[1])) {
      std::cerr << "uavsec: error: help: unknown command '" << text::Printable(all[1])
                << "' (commands: " << names << ")\n";
      return kExitInvalidInput;
    }
    // help plan --help asks for the same page.
    if (all.back() == "--help" || all.back() == "-h") all.pop_back();
    const bool has_actions = all[1] == "scenario" || all[1] == "campaign" || all[1] == "design";
    if (all.size() > (has_actions ? 3u : 2u)) {
      std::cerr << "uavsec: error: help: too many words after '" << text::Printable(all[1])
                << "' (usage: uavsec help COMMAND [ACTION])\n";
      return kExitInvalidInput;
    }
    all.erase(all.begin());
    all.push_back("--help");
  }
  if (all.empty()) {
    std::cerr << "uavsec: error: no command given (uavsec --help lists them)\n";
    return kExitInvalidInput;
  }
  if (all[0] == "--help" || all[0] == "-h" || all[0] == "help") {
    if (all.size() > 2 && all[0] == "help") {
      std::cerr << "uavsec: error: help: too many words after 'help'\n";
      return kExitInvalidInput;
    }
    std::string usage = kUsage;
    usage.replace(usage.find("ALGORITHMS"), 10, uavsec::AlgorithmNameList());
    std::cout << usage;
    return kExitOk;
  }
  if (all[0] == "--version") {
    std::cout << "uavsec " << kVersion << " (" << kGitCommit << ")\n";
    return kExitOk;
  }
  const auto command = commands.find(all[0]);
  if (command == commands.end()) {
    std::cerr << "uavsec: error: unknown command '" << text::Printable(all[0])
              << "' (see uavsec --help)\n";
    return kExitInvalidInput;
  }
  try {
    return command->second(std::vector<std::string>(all.begin() + 1, all.end()));
  } catch (const InputError& e) {
    std::cerr << "uavsec: error: " << e.what() << "\n";
    return kExitInvalidInput;
  } catch (const FileError& e) {
    std::cerr << "uavsec: error: " << e.what() << "\n";
    return kExitFile;
  } catch (const ResourceError& e) {
    std::cerr << "uavsec: error: " << e.what() << "\n";
    return kExitFile;
  } catch (const std::bad_alloc&) {
    std::cerr << "uavsec: error: out of memory" << MemoryLimit()
              << (all[0] == "design"
                      ? ": the design file is too large for the memory available"
                      : ": ask for fewer slots (t_s / dt_s), samples, flights or threads")
              << "\n";
    return kExitFile;
  } catch (const std::exception& e) {
    // Ours are one line already (error.h); others (std::filesystem, Boost) may quote a path.
    std::cerr << "uavsec: internal error: " << text::Printable(e.what()) << "\n";
    return kExitInternal;
  }
}

}  // namespace
