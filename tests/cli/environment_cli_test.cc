// The process's environment cannot break a result (issue #25): closed pipes and closed standard
// streams, a file size limit, memory, stack and thread limits, OMP_STACKSIZE, and symbolic links
// planted at a temporary's name. Each case drives the built binary with the real descriptor,
// limit or link, and asks for exit 0 with the whole result or exit 2/3 with one line, no
// signal, no temporary.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "support/run_cli.h"
#include "uavsec/durable/temporary.h"
#include "uavsec/h5/atomic_file.h"
#include "uavsec/h5/hdf5_interface.h"

namespace uavsec {
namespace {

namespace fs = std::filesystem;
using testing::ReadWhole;
using testing::RunCli;
using testing::SourcePath;

// What a standard stream of the child is.
enum class Stream { kFile, kClosed, kBrokenPipe };

struct Outcome {
  int exit_code = -1;  // -1 when killed by a signal
  int signal = 0;
  std::string err;  // stderr, when it went to a file
};

// Puts `fd` in the state `mode` says (in the child, before exec).
void Arrange(int fd, Stream mode, const std::string& file) {
  if (mode == Stream::kClosed) {
    ::close(fd);
  } else if (mode == Stream::kBrokenPipe) {
    int p[2];
    if (::pipe(p) != 0) ::_exit(126);
    ::close(p[0]);  // no reader: every write fails (EPIPE, or SIGPIPE where not ignored)
    ::dup2(p[1], fd);
    ::close(p[1]);
  } else {
    const int opened = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(opened, fd);
    if (opened != fd) ::close(opened);
  }
}

// Runs the CLI with stdout and stderr as given; `prepare` runs in the child before exec (limits,
// environment).
Outcome RunWith(const std::vector<std::string>& args, Stream out, Stream err,
                const std::function<void()>& prepare = {}) {
  const fs::path err_file =
      fs::temp_directory_path() /
      ("uavsec_env_err_" + std::to_string(::getpid()) + "_" + std::to_string(std::rand()));
  const pid_t child = ::fork();
  if (child == 0) {
    Arrange(2, err, err_file.string());
    Arrange(1, out, "/dev/null");
    // What the test runner left open (ctest's pipes) would count against the limits set here.
    for (int fd = 3; fd < 1024; ++fd) ::close(fd);
    if (prepare) prepare();
    std::vector<char*> argv{const_cast<char*>(UAVSEC_CLI)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(UAVSEC_CLI, argv.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  Outcome o;
  if (WIFEXITED(status)) o.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) o.signal = WTERMSIG(status);
  o.err = ReadWhole(err_file.string());
  fs::remove(err_file);
  return o;
}

void Limit(int resource, rlim_t bytes) {
  const struct rlimit limit = {bytes, bytes};
  if (::setrlimit(resource, &limit) != 0) ::_exit(126);
}

// One line on stderr, naming `what`.
void ExpectOneLineNaming(const Outcome& o, const std::string& what) {
  EXPECT_EQ(o.signal, 0);
  EXPECT_NE(o.err.find(what), std::string::npos) << o.err;
  EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
}

class EnvironmentCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("uavsec_environment_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  // A P/BET design of 20 slots.
  std::string Design() const {
    const std::string path = Path("design.h5");
    const auto r = RunCli("plan --t_s 40 --dt_s 2 --quiet --algorithm P/BET --out " + path);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return path;
  }

  // A campaign of 8 jobs of a few milliseconds (2 points x 4 algorithms).
  std::string Campaign() const {
    const std::string path = Path("campaign.ini");
    std::ofstream(path) << "[campaign]\nname = env\nscenario = "
                        << SourcePath("data/scenarios/paper.ini")
                        << "\nalgorithms = P&T NJ/T NP/T P/BET\nreplications = 1\nseed = 7\n"
                           "samples_per_slot = 4096\n[scenario]\nq0_x_m = 50\nq0_y_m = -200\n"
                           "qf_x_m = 50\nqf_y_m = 200\n[sweep]\nt_s = 12 20\n";
    return path;
  }

  std::vector<std::string> Temporaries() const {
    std::vector<std::string> out;
    for (const auto& e : fs::recursive_directory_iterator(dir_)) {
      if (e.path().string().find(".partial") != std::string::npos) out.push_back(e.path());
    }
    return out;
  }

  fs::path dir_;
  static inline int counter_ = 0;
};

TEST_F(EnvironmentCli, AResultOnStandardOutputLostInAClosedPipeIsExit3WithoutASignal) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"info", "--formats"}, {"--help"}, {"scenario", "show"}}) {
    const Outcome o = RunWith(args, Stream::kBrokenPipe, Stream::kFile);
    EXPECT_EQ(o.exit_code, 3) << args[0];
    ExpectOneLineNaming(o, "cannot write standard output: broken pipe");
  }
}

TEST_F(EnvironmentCli, NoCommandIsAnErrorLineOnStderr) {
  const Outcome o = RunWith({}, Stream::kFile, Stream::kFile);
  EXPECT_EQ(o.exit_code, 2);
  ExpectOneLineNaming(o, "uavsec: error: no command given");
}

TEST_F(EnvironmentCli, ACampaignWhoseStreamsAreClosedPipesRunsEveryJob) {
  const std::string dir = Path("run");
  const Outcome o =
      RunWith({"campaign", "run", Campaign(), "--out", dir, "--progress-interval", "0"},
              Stream::kBrokenPipe, Stream::kBrokenPipe);
  EXPECT_EQ(o.signal, 0);
  EXPECT_EQ(o.exit_code, 0);
  const auto status = RunCli("campaign status " + dir);
  EXPECT_EQ(status.exit_code, 0) << status.err;
  EXPECT_NE(status.out.find("8 jobs: 8 done"), std::string::npos) << status.out;
}

TEST_F(EnvironmentCli, ClosedStandardStreamsAreNeitherResultsNorFiles) {
  // A command that writes its result to a file loses nothing when stdout is closed.
  const std::string design = Path("closed.h5");
  Outcome o =
      RunWith({"plan", "--t_s", "40", "--dt_s", "2", "--algorithm", "P/BET", "--out", design},
              Stream::kClosed, Stream::kFile);
  EXPECT_EQ(o.exit_code, 0) << o.err;
  EXPECT_TRUE(fs::is_regular_file(design));
  // One whose result is its stdout says so.
  o = RunWith({"info", design}, Stream::kClosed, Stream::kFile);
  EXPECT_EQ(o.exit_code, 3);
  ExpectOneLineNaming(o, "cannot write standard output: it is closed");
  // With stderr closed the shard's lock file holds its holder's name and nothing else.
  const std::string dir = Path("quiet-run");
  o = RunWith({"campaign", "run", Campaign(), "--out", dir, "--progress-interval", "0"},
              Stream::kFile, Stream::kClosed);
  EXPECT_EQ(o.exit_code, 0);
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".lock") continue;
    const std::string text = ReadWhole(e.path().string());
    EXPECT_EQ(text.rfind("process ", 0), 0u) << text;
    EXPECT_EQ(text.find("campaign"), std::string::npos) << text;
  }
  const auto status = RunCli("campaign status " + dir);
  EXPECT_EQ(status.out.find("jobs done, "), status.out.rfind("jobs done, ")) << status.out;
}

TEST_F(EnvironmentCli, AFileSizeLimitIsAFileErrorThatLeavesNoTemporary) {
  const std::string design = Design();
  const std::string before = ReadWhole(design);
  const auto small_files = [] { Limit(RLIMIT_FSIZE, 8 * 1024); };
  Outcome o = RunWith(
      {"plan", "--t_s", "40", "--dt_s", "2", "--algorithm", "P/BET", "--out", Path("big.h5")},
      Stream::kFile, Stream::kFile, small_files);
  EXPECT_EQ(o.exit_code, 3);
  ExpectOneLineNaming(o, "file too large");
  EXPECT_NE(o.err.find("big.h5"), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(Path("big.h5")));

  o = RunWith({"evaluate", design, "--samples-per-slot", "4096", "--quiet"}, Stream::kFile,
              Stream::kFile, [] { Limit(RLIMIT_FSIZE, 24 * 1024); });
  EXPECT_EQ(o.exit_code, 3);
  ExpectOneLineNaming(o, "file too large");
  EXPECT_EQ(ReadWhole(design), before);

  const std::string dir = Path("run");
  ASSERT_EQ(RunCli("campaign run " + Campaign() + " --out " + dir + " --quiet").exit_code, 0);
  o = RunWith({"campaign", "merge", dir, "--out", Path("merged.h5"), "--quiet"}, Stream::kFile,
              Stream::kFile, small_files);
  EXPECT_EQ(o.exit_code, 3);
  ExpectOneLineNaming(o, "file too large");
  EXPECT_FALSE(fs::exists(Path("merged.h5")));
  EXPECT_EQ(Temporaries(), std::vector<std::string>{});
}

// Not under the sanitizers: AddressSanitizer reserves terabytes of address space (an address-space
// limit stops it first), and their runtime needs file descriptors of its own.
#if !defined(__SANITIZE_ADDRESS__)
TEST_F(EnvironmentCli, MemoryExhaustionIsExit3NamingMemory) {
  const Outcome o = RunWith({"plan", "--t_s", "20000", "--dt_s", "0.02", "--algorithm", "NJ/T",
                             "--quiet", "--out", Path("huge.h5")},
                            Stream::kFile, Stream::kFile, [] { Limit(RLIMIT_AS, 150u << 20); });
  EXPECT_EQ(o.exit_code, 3);
  ExpectOneLineNaming(o, "out of memory (the memory limit, ulimit -v, is 153600 KiB)");
  EXPECT_FALSE(fs::exists(Path("huge.h5")));
  // A campaign stops (a job that ran out of memory is no failed job of the campaign's).
  const std::string ini = Path("huge.ini");
  std::ofstream(ini) << "[campaign]\nname = huge\nscenario = "
                     << SourcePath("data/scenarios/paper.ini")
                     << "\nalgorithms = NJ/T\nseed = 1\nsamples_per_slot = 4096\n[scenario]\n"
                        "t_s = 20000\ndt_s = 0.02\n";
  const Outcome c = RunWith({"campaign", "run", ini, "--out", Path("huge"), "--quiet"},
                            Stream::kFile, Stream::kFile, [] { Limit(RLIMIT_AS, 150u << 20); });
  EXPECT_EQ(c.exit_code, 3);
  ExpectOneLineNaming(c, "out of memory");
  EXPECT_TRUE(fs::is_empty(Path("huge/jobs")));
  EXPECT_EQ(Temporaries(), std::vector<std::string>{});
}

// libhdf5 and Ceres crash where an allocation fails inside them: a memory limit too close to what
// the process holds at start is refused before any work (these limits crashed merge, evaluate and
// plan --threads 2 with SIGSEGV or SIGABRT).
TEST_F(EnvironmentCli, AMemoryLimitWithoutHeadroomIsRefusedAtStart) {
  const std::string design = Design();
  const std::string dir = Path("run");
  ASSERT_EQ(RunCli("campaign run " + Campaign() + " --out " + dir + " --quiet").exit_code, 0);
  // The least limit under which the dynamic loader maps uavsec and its libraries at all (below
  // it the loader fails, exit 127, before uavsec runs): it depends on the libraries linked, so it
  // is found here, by bisection, and the limits tried lie 1 to 60 MiB above it, all within the
  // 96 MiB of headroom uavsec requires.
  rlim_t low = 1024, high = rlim_t{1} << 22;  // KiB
  while (high - low > 64) {
    const rlim_t mid = (low + high) / 2;
    const Outcome o = RunWith({"--version"}, Stream::kFile, Stream::kFile,
                              [mid] { Limit(RLIMIT_AS, mid * 1024); });
    (o.exit_code == 127 || o.signal != 0 ? low : high) = mid;
  }
  for (const rlim_t kib : {high + 1024, high + 20 * 1024, high + 60 * 1024}) {
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"campaign", "merge", dir, "--out", Path("m.h5"), "--quiet"},
          {"evaluate", design, "--samples-per-slot", "65536", "--quiet"},
          {"plan", "--algorithm", "P&T", "--t_s", "60", "--threads", "2", "--quiet", "--out",
           Path("p.h5")}}) {
      const Outcome o =
          RunWith(args, Stream::kFile, Stream::kFile, [kib] { Limit(RLIMIT_AS, kib * 1024); });
      EXPECT_EQ(o.exit_code, 3) << args[0] << " at " << kib << " KiB";
      ExpectOneLineNaming(
          o, "out of memory (the memory limit, ulimit -v, is " + std::to_string(kib) + " KiB)");
    }
  }
  EXPECT_FALSE(fs::exists(Path("m.h5")));
  EXPECT_FALSE(fs::exists(Path("p.h5")));
  EXPECT_EQ(Temporaries(), std::vector<std::string>{});
}

TEST_F(EnvironmentCli, ThreadsThatCannotStartAreExit3NamingTheLimit) {
  // Threads of 16 GiB stack under an 8 GiB address space: libgomp would exit 1 for it.
  const std::string design = Design();
  const Outcome o = RunWith({"evaluate", design, "--samples-per-slot", "4096", "--threads", "2"},
                            Stream::kFile, Stream::kFile, [] {
                              ::setenv("OMP_STACKSIZE", "16G", 1);
                              Limit(RLIMIT_AS, rlim_t{8} << 30);
                            });
  EXPECT_EQ(o.exit_code, 3);
  ExpectOneLineNaming(o, "cannot start 2 threads");
  EXPECT_EQ(Temporaries(), std::vector<std::string>{});
}
// Too low an open-file limit is named, never taken for a damaged file (which a user might delete).
TEST_F(EnvironmentCli, TooFewFileDescriptorsAreNamedNotTakenForDamage) {
  const std::string dir = Path("run");
  ASSERT_EQ(RunCli("campaign run " + Campaign() + " --out " + dir + " --quiet").exit_code, 0);
  ASSERT_EQ(RunCli("campaign merge " + dir + " --out " + Path("m.h5") + " --quiet").exit_code, 0);
  const auto four_descriptors = [] { Limit(RLIMIT_NOFILE, 4); };
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"campaign", "merge", dir, "--out", Path("m2.h5"), "--quiet"},
        {"info", Path("m.h5")}}) {
    const Outcome o = RunWith(args, Stream::kFile, Stream::kFile, four_descriptors);
    EXPECT_EQ(o.exit_code, 3) << args[0];
    ExpectOneLineNaming(o, "too many open files (the open-file limit, ulimit -n, is 4)");
    EXPECT_EQ(o.err.find("corrupted"), std::string::npos) << o.err;
  }
  EXPECT_FALSE(fs::exists(Path("m2.h5")));
}

#endif

// OMP_THREAD_LIMIT caps the team of every parallel region and OMP_MAX_ACTIVE_LEVELS = 0 makes it
// one thread (OpenMP 5.2, 2.6.1); OMP_DYNAMIC is switched off. The file records the threads that
// ran, not the ones asked for.
TEST_F(EnvironmentCli, TheThreadsRecordedAreThoseOpenMpGrants) {
  const std::string design = Design();
  struct Case {
    const char* variable;
    const char* value;
    int recorded;
  };
  for (const Case& c :
       {Case{"OMP_THREAD_LIMIT", "1", 1}, Case{"OMP_THREAD_LIMIT", "2", 2},
        Case{"OMP_MAX_ACTIVE_LEVELS", "0", 1}, Case{"OMP_DYNAMIC", "true", 3}, Case{"", "", 3}}) {
    const Outcome o = RunWith(
        {"evaluate", design, "--samples-per-slot", "4096", "--threads", "3", "--quiet"},
        Stream::kFile, Stream::kFile, [c] {
          for (const char* v : {"OMP_THREAD_LIMIT", "OMP_MAX_ACTIVE_LEVELS", "OMP_DYNAMIC"}) {
            ::unsetenv(v);
          }
          if (*c.variable) ::setenv(c.variable, c.value, 1);
        });
    ASSERT_EQ(o.exit_code, 0) << o.err;
    EXPECT_EQ(
        h5::ReadIntAttribute(h5::OpenGroup(h5::OpenFile(design, false), "evaluation"), "threads"),
        c.recorded)
        << c.variable << "=" << c.value;
  }
}

TEST_F(EnvironmentCli, AStackTooSmallForUavsecIsRefusedBeforeItsThreadsStart) {
  const std::vector<std::string> plan = {"plan",  "--t_s",     "60", "--algorithm",
                                         "P&T",   "--threads", "2",  "--quiet",
                                         "--out", Path("p.h5")};
  for (const char* value : {"64K", "512K", "abc", "1", "17179869185G"}) {
    const Outcome o = RunWith(plan, Stream::kFile, Stream::kFile,
                              [value] { ::setenv("OMP_STACKSIZE", value, 1); });
    EXPECT_EQ(o.exit_code, 2) << value;
    // libgomp says what it makes of a value it cannot use before uavsec runs; uavsec's own
    // message is the last line.
    EXPECT_NE(o.err.find("environment variable OMP_STACKSIZE = '" + std::string(value) + "'"),
              std::string::npos)
        << o.err;
    EXPECT_EQ(o.signal, 0);
  }
  // One thread is refused the same way.
  Outcome o =
      RunWith({"plan", "--t_s", "60", "--algorithm", "NJ/T", "--quiet", "--out", Path("p.h5")},
              Stream::kFile, Stream::kFile, [] { ::setenv("OMP_STACKSIZE", "1023K", 1); });
  EXPECT_EQ(o.exit_code, 2);
  ExpectOneLineNaming(o, "environment variable OMP_STACKSIZE = '1023K'");
  o = RunWith(plan, Stream::kFile, Stream::kFile, [] { ::setenv("OMP_STACKSIZE", "1M", 1); });
  EXPECT_EQ(o.exit_code, 0) << o.err;

  o = RunWith(plan, Stream::kFile, Stream::kFile, [] { Limit(RLIMIT_STACK, 64 * 1024); });
  EXPECT_EQ(o.exit_code, 3);
  ExpectOneLineNaming(o, "the stack size limit (ulimit -s) is 64 KiB");
  EXPECT_EQ(Temporaries(), std::vector<std::string>{});
}

// A terminating signal a user or batch system sends removes the temporary; SIGXCPU (the CPU time
// limit) is the environment's: exit 3 in one line.
TEST_F(EnvironmentCli, EveryTerminatingSignalRemovesTheTemporary) {
  const std::string design = Design();
  const std::string before = ReadWhole(design);
  for (int sig : {SIGHUP, SIGQUIT, SIGUSR1, SIGUSR2, SIGALRM, SIGVTALRM, SIGPROF, SIGXCPU}) {
    const std::string err = Path("err.txt");
    const pid_t child = testing::StartCli(
        {"evaluate", design, "--samples-per-slot", "20000000", "--flights", "10", "--quiet"}, err);
    bool started = false;
    for (int i = 0; i < 6000 && !started; ++i) {
      started = !Temporaries().empty();
      if (!started) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ASSERT_TRUE(started);
    ::kill(child, sig);
    int status = 0;
    ::waitpid(child, &status, 0);
    if (sig == SIGXCPU) {
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 3) << "status " << status;
      EXPECT_EQ(ReadWhole(err), "uavsec: error: the CPU time limit (ulimit -t) was reached\n");
    } else {
      EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << "status " << status;
    }
    EXPECT_EQ(Temporaries(), std::vector<std::string>{}) << "signal " << sig;
    EXPECT_EQ(ReadWhole(design), before);
  }
}

// A symbolic link planted at a temporary's name is never opened: the writer takes another name.
TEST_F(EnvironmentCli, ALinkAtTheTemporarysNameIsNeverFollowed) {
  const std::string victim = Path("victim.txt");
  std::ofstream(victim) << "precious";
  for (bool hdf5 : {false, true}) {
    const std::string out = Path(hdf5 ? "out.h5" : "out.txt");
    durable::TempPath temp(out);
    const std::string planted = temp.path();
    fs::create_symlink(victim, planted);
    if (hdf5) {
      h5::Object file = h5::CreateExclusively(temp);
      h5::WriteAttribute(file, "x", 1.0);
      h5::CloseFile(file);
    } else {
      const int fd = temp.OpenExclusive();
      EXPECT_EQ(::write(fd, "new", 3), 3);
      ::close(fd);
    }
    EXPECT_NE(temp.path(), planted);
    temp.Publish();
    EXPECT_EQ(ReadWhole(victim), "precious");
    EXPECT_FALSE(fs::is_symlink(out));
    EXPECT_TRUE(fs::is_symlink(planted));
    fs::remove(planted);
  }
}

// A temporary's name carries about 60 random bits, not a 6-digit counter: it cannot be guessed.
TEST_F(EnvironmentCli, TemporaryNamesAreUnpredictable) {
  std::vector<std::string> names;
  for (int i = 0; i < 2; ++i) {
    const durable::TempPath temp(Path("out.h5"));
    const std::string name = fs::path(temp.path()).filename().string();
    const auto info = durable::ParseTemporaryName(name);
    ASSERT_TRUE(info.has_value()) << name;
    const std::string random =
        name.substr(name.rfind('-') + 1, name.rfind(".partial") - name.rfind('-') - 1);
    EXPECT_GE(random.size(), 12u) << name;  // shorter with probability 1e-6
    names.push_back(name);
  }
  EXPECT_NE(names[0], names[1]);
}

}  // namespace
}  // namespace uavsec
