// Integrity of every result the CLI writes (issue #11): a result belongs to the design it was
// computed from, a full disk is a file error that leaves no temporary and no altered input,
// corrupted files are refused, signals and killed runs leave nothing behind, symbolic links
// and read-only or over-long names are handled before any work.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include "support/run_cli.h"
#include "uavsec/h5/hdf5_interface.h"

namespace uavsec {
namespace {

namespace fs = std::filesystem;
using testing::ReadWhole;
using testing::RunCli;

// A tiny design: 20 slots.
constexpr const char* kTiny = "--t_s 40 --dt_s 2 --quiet";

class IntegrityCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("uavsec_integrity_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ignored;
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add, ignored);
    fs::remove_all(dir_, ignored);
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  // Plans a P/BET design (fast) into `path`.
  static void Plan(const std::string& path, const std::string& extra = "") {
    const auto r =
        RunCli(std::string("plan ") + kTiny + " --algorithm P/BET " + extra + " --out " + path);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }

  static std::vector<std::string> Temporaries(const fs::path& dir) {
    std::vector<std::string> out;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
      if (e.path().string().find(".partial") != std::string::npos) out.push_back(e.path());
    }
    return out;
  }

  static pid_t Start(const std::vector<std::string>& args, const std::string& err_path,
                     const std::string& out_path = "") {
    return testing::StartCli(args, err_path, out_path);
  }

  // Waits (at most 60 s) for a temporary to appear in `dir`.
  static bool WaitForTemporary(const fs::path& dir) {
    for (int i = 0; i < 6000; ++i) {
      if (!Temporaries(dir).empty()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }

  fs::path dir_;
  static inline int counter_ = 0;
};

TEST_F(IntegrityCli, EvaluateRefusesADesignReplacedWhileItRuns) {
  const std::string design = Path("design.h5"), other = Path("other.h5");
  Plan(design);
  Plan(other, "--sigma_rsi2_dbm -70");
  const std::string replacement = ReadWhole(other);
  ASSERT_NE(replacement, ReadWhole(design));
  // Enough samples for a few seconds; the design is replaced once evaluate has made its copy.
  const pid_t child =
      Start({"evaluate", design, "--samples-per-slot", "4000000", "--flights", "10", "--quiet"},
            Path("err.txt"));
  ASSERT_TRUE(WaitForTemporary(dir_));
  fs::rename(other, design);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 3);
  EXPECT_NE(ReadWhole(Path("err.txt")).find(design + "' changed while it was being evaluated"),
            std::string::npos)
      << ReadWhole(Path("err.txt"));
  EXPECT_EQ(ReadWhole(design), replacement) << "the replacement must be left as it is";
  EXPECT_TRUE(Temporaries(dir_).empty());
}

TEST_F(IntegrityCli, EvaluateOfAnUnchangedDesignSucceeds) {
  const std::string design = Path("design.h5");
  Plan(design);
  const auto r = RunCli("evaluate " + design + " --samples-per-slot 1000 --flights 10 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(RunCli("info " + design).out.find("evaluation/"), std::string::npos);
  EXPECT_TRUE(Temporaries(dir_).empty());
}

// Values kept in another file (HDF5 external storage, a virtual dataset, an external link; made
// with h5py) are beyond the checksums and beyond evaluate's copy of the design: the other file
// could change while evaluate runs, and its result describe numbers the design no longer holds.
// Every reader refuses them, naming the dataset.
TEST_F(IntegrityCli, DataKeptInAnotherFileIsRefused) {
  const std::string design = Path("design.h5"), source = Path("source.h5"), raw = Path("q.raw");
  Plan(design);
  // q_m's values, copied to source.h5 and taken out of the design.
  const std::vector<std::string> take_q_m = {
      "f = h5py.File('" + design + "', 'r+')", "q = f['q_m'][...]", "del f['q_m']",
      "s = h5py.File('" + source + "', 'w')",  "s['q_m'] = q",      "s.close()"};
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"q.tofile('" + raw + "')",
        "f.create_dataset('q_m', shape=q.shape, dtype='<f8', external=[('" + raw +
            "', 0, q.nbytes)])"},
       "dataset 'q_m' of " + design + " keeps its values in another file (external storage)"},
      {{"layout = h5py.VirtualLayout(shape=q.shape, dtype='<f8')",
        "layout[...] = h5py.VirtualSource('" + source + "', 'q_m', shape=q.shape)",
        "f.create_virtual_dataset('q_m', layout)"},
       "dataset 'q_m' of " + design + " keeps its values in another file (a virtual dataset)"},
      {{"f['q_m'] = h5py.ExternalLink('" + source + "', 'q_m')"},
       "'q_m' in " + design + " is a link to another file"},
  };
  const std::string planned = ReadWhole(design);
  for (const auto& [edit, says] : cases) {
    std::ofstream(design, std::ios::binary | std::ios::trunc) << planned;
    std::vector<std::string> program = take_q_m;
    program.insert(program.end(), edit.begin(), edit.end());
    program.push_back("f.close()");
    const auto python = testing::RunH5py(program);
    ASSERT_EQ(python.exit_code, 0) << python.err;
    const std::string edited = ReadWhole(design);
    for (const std::string& command :
         {"info " + design, "info --check " + design,
          "evaluate " + design + " --samples-per-slot 1000 --flights 10 --quiet"}) {
      const auto r = RunCli(command);
      EXPECT_EQ(r.exit_code, 3) << command << ": " << r.err;
      EXPECT_NE(r.err.find(says), std::string::npos) << command << ": " << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    }
    EXPECT_EQ(ReadWhole(design), edited);
    EXPECT_TRUE(Temporaries(dir_).empty());
  }
}

TEST_F(IntegrityCli, SigintAndSigtermRemoveTheTemporaryAndKillTheProcess) {
  for (int sig : {SIGINT, SIGTERM}) {
    const std::string design = Path("design" + std::to_string(sig) + ".h5");
    Plan(design);
    const std::string before = ReadWhole(design);
    const pid_t child =
        Start({"evaluate", design, "--samples-per-slot", "20000000", "--flights", "10", "--quiet"},
              Path("err.txt"));
    ASSERT_TRUE(WaitForTemporary(dir_));
    ::kill(child, sig);
    int status = 0;
    ::waitpid(child, &status, 0);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << "status " << status;
    EXPECT_TRUE(Temporaries(dir_).empty()) << "signal " << sig;
    EXPECT_EQ(ReadWhole(design), before);
  }
  // plan, killed while planning (P&T at T = 100 s takes seconds; its output is opened only to
  // be written): dies of the signal and leaves nothing.
  const pid_t child =
      Start({"plan", "--algorithm", "P&T", "--quiet", "--out", Path("p.h5")}, Path("err.txt"));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ::kill(child, SIGTERM);
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM);
  EXPECT_TRUE(Temporaries(dir_).empty());
  EXPECT_FALSE(fs::exists(Path("p.h5")));
}

TEST_F(IntegrityCli, TemporaryOfAKilledRunIsRemovedByTheNextRun) {
  const std::string design = Path("design.h5");
  Plan(design);
  const pid_t child =
      Start({"evaluate", design, "--samples-per-slot", "20000000", "--flights", "10", "--quiet"},
            Path("err.txt"));
  ASSERT_TRUE(WaitForTemporary(dir_));
  ::kill(child, SIGKILL);  // no handler runs: the temporary stays
  ::waitpid(child, nullptr, 0);
  ASSERT_EQ(Temporaries(dir_).size(), 1u);
  // A temporary of a live process (this test) with the same output is left alone.
  const std::string stale = Temporaries(dir_).front();
  const std::string pid = std::to_string(child), mine = std::to_string(::getpid());
  std::string live = stale;
  live.replace(live.rfind("-" + pid + "-"), pid.size() + 2, "-" + mine + "-");
  std::ofstream(live) << "x";
  const auto r = RunCli("evaluate " + design + " --samples-per-slot 1000 --flights 10 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live));
}

// The reason names the path in the way, where the system's ("File exists", "Not a directory",
// "Too many levels of symbolic links") does not say which.
TEST_F(IntegrityCli, AnOutputInTheWayIsNamedWithItsReason) {
  fs::create_symlink("missing", dir_ / "dangling");
  std::ofstream(Path("c.ini")) << "[campaign]\nalgorithms = P/BET\n[scenario]\nt_s = 40\n"
                                  "dt_s = 2\n";
  auto r = RunCli("campaign run " + Path("c.ini") + " --out " + Path("dangling") + " --quiet");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.err, "uavsec: error: cannot create campaign directory '" + Path("dangling") + "': '" +
                       Path("dangling") + "' is a symbolic link to a missing directory\n");
  fs::create_directories(dir_ / "run");
  std::ofstream(Path("run/jobs")) << "x";
  r = RunCli("campaign run " + Path("c.ini") + " --out " + Path("run") + " --quiet");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.err, "uavsec: error: cannot create campaign directory '" + Path("run") + "': '" +
                       Path("run") + "/jobs' is not a directory\n");
  fs::create_symlink("loop.h5", dir_ / "loop.h5");
  r = RunCli(std::string("plan ") + kTiny + " --algorithm P/BET --out " + Path("loop.h5"));
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.err, "uavsec: error: cannot write '" + Path("loop.h5") +
                       "': it is a loop of symbolic links\n");
}

// An INI file saved by a Windows editor starts with a byte order mark: its first key still reads.
TEST_F(IntegrityCli, AByteOrderMarkBeforeAnIniFilesFirstLineIsIgnored) {
  std::ofstream(Path("bom.ini")) << "\xEF\xBB\xBFt_s = 40\ndt_s = 2\n";
  std::ofstream(Path("plain.ini")) << "t_s = 40\ndt_s = 2\n";
  const auto marked = RunCli("scenario show " + Path("bom.ini"));
  ASSERT_EQ(marked.exit_code, 0) << marked.err;
  const auto plain = RunCli("scenario show " + Path("plain.ini"));
  // The first line names the file.
  const auto body = [](const std::string& out) { return out.substr(out.find('\n')); };
  EXPECT_EQ(body(marked.out), body(plain.out));
  EXPECT_NE(plain.out.find("t_s              = 40 "), std::string::npos) << plain.out;
}

TEST_F(IntegrityCli, SymlinkedOutputIsWrittenThroughAndTheLinkKept) {
  fs::create_directories(dir_ / "real");
  fs::create_symlink("real/design.h5", dir_ / "link.h5");  // relative, to a missing file
  auto r = RunCli(std::string("plan ") + kTiny + " --algorithm P/BET --out " + Path("link.h5"));
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("symbolic link to a missing file"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_symlink(dir_ / "link.h5"));

  Plan(Path("real/design.h5"));
  Plan(Path("link.h5"), "--sigma_rsi2_dbm -70");
  EXPECT_TRUE(fs::is_symlink(dir_ / "link.h5"));
  EXPECT_NE(RunCli("info " + Path("real/design.h5")).out.find("sigma_rsi2_dbm               -70"),
            std::string::npos);
  r = RunCli("evaluate " + Path("link.h5") + " --samples-per-slot 1000 --flights 10 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(dir_ / "link.h5"));
  EXPECT_NE(RunCli("info " + Path("real/design.h5")).out.find("evaluation/"), std::string::npos);
  EXPECT_TRUE(Temporaries(dir_).empty());
}

// Publishing renames over the target, so an output that is a device or FIFO is refused (as root
// `--out /dev/null` would otherwise replace /dev/null by a regular file); so is an output equal
// to the input scenario file, directly or through a symbolic link, and an empty name. A scenario
// "file" that never ends (/dev/zero) is refused, not read forever.
TEST_F(IntegrityCli, SpecialFilesAndInputsAreNeverReplaced) {
  ASSERT_EQ(::mkfifo(Path("fifo.h5").c_str(), 0644), 0);
  auto r = RunCli(std::string("plan ") + kTiny + " --algorithm NJ/T --out " + Path("fifo.h5"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("is not a regular file"), std::string::npos) << r.err;
  struct stat st = {};
  ASSERT_EQ(::stat(Path("fifo.h5").c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  // As an input it is refused at once: opening it must not wait for a writer.
  r = RunCli("info " + Path("fifo.h5"));
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("it is not a regular file"), std::string::npos) << r.err;
  r = RunCli("evaluate " + Path("fifo.h5"));  // its output too: refused before it is read
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("it is not a regular file"), std::string::npos) << r.err;

  const std::string ini = Path("s.ini");
  std::ofstream(ini) << "t_s = 60\n";
  fs::create_symlink("s.ini", dir_ / "s-link.h5");
  for (const std::string& out : {ini, Path("s-link.h5")}) {
    r = RunCli("plan --scenario " + ini + " --algorithm NJ/T --quiet --out " + out);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("would overwrite it"), std::string::npos) << r.err;
    EXPECT_EQ(ReadWhole(ini), "t_s = 60\n");
  }
  r = RunCli("plan --algorithm NJ/T --quiet --out ''");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("an output file name is empty"), std::string::npos) << r.err;
  for (const std::string& command :
       {std::string("scenario show /dev/zero"),
        std::string("plan --scenario /dev/zero --out ") + Path("z.h5") + " --algorithm NJ/T"}) {
    r = RunCli(command);
    EXPECT_EQ(r.exit_code, 3) << command << ": " << r.err;
    EXPECT_NE(r.err.find("'/dev/zero': not a regular file"), std::string::npos) << r.err;
  }
  EXPECT_TRUE(Temporaries(dir_).empty());
}

// The flight distribution is bounded (--flights at most 1e7, memory flights x 18 doubles whatever
// N) and records how many flights it simulated: at most the samples per slot.
TEST_F(IntegrityCli, FlightsAreBoundedAndTheirCountRecorded) {
  const std::string design = Path("d.h5");
  Plan(design);
  auto r = RunCli("evaluate " + design + " --samples-per-slot 1000 --flights 20000000 --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--flights = 20000000 must be in [0, 1e7]"), std::string::npos) << r.err;
  r = RunCli("evaluate " + design + " --samples-per-slot 1000 --flights 5000 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const h5::Object g = h5::OpenGroup(h5::OpenFile(design, false), "evaluation");
  EXPECT_EQ(h5::ReadIntAttribute(g, "flights_requested"), 5000);
  EXPECT_EQ(h5::ReadIntAttribute(g, "flights"), 1000);
  EXPECT_EQ(h5::ReadDoubleDataset(g, "flight_bits").data.size(), 1000u);
}

TEST_F(IntegrityCli, OverlongOutputNameIsRefusedBeforeAnyWork) {
  const std::string name = Path(std::string(240, 'd') + ".h5");
  const auto start = std::chrono::steady_clock::now();
  const auto r = RunCli("plan --algorithm 'P&T' --quiet --out " + name);  // seconds of work
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("limit of 255"), std::string::npos) << r.err;
  EXPECT_LT(seconds, 0.5) << "refused only after planning";
}

TEST_F(IntegrityCli, ReadOnlyTargetSaysPermissionDenied) {
  const std::string design = Path("design.h5");
  Plan(design);
  const std::string before = ReadWhole(design);
  fs::permissions(design, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  auto r = RunCli("evaluate " + design + " --samples-per-slot 1000 --quiet");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("permission denied"), std::string::npos) << r.err;
  r = RunCli(std::string("plan ") + kTiny + " --algorithm P/BET --out " + design);
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("permission denied"), std::string::npos) << r.err;
  EXPECT_EQ(ReadWhole(design), before);
  if (::geteuid() != 0) {  // root reads anything
    fs::permissions(design, fs::perms::none);
    r = RunCli("info " + design);
    EXPECT_EQ(r.exit_code, 3);
    EXPECT_NE(r.err.find("permission denied"), std::string::npos) << r.err;
  }
}

TEST_F(IntegrityCli, FileLockingErrorKeepsHdf5sReasonAndTheHint) {
  const std::string design = Path("design.h5");
  Plan(design);
  // As a writer elsewhere (or a file system without locks) would: HDF5 cannot take its lock.
  const int fd = ::open(design.c_str(), O_RDWR);
  ASSERT_EQ(::flock(fd, LOCK_EX), 0);
  const auto r = RunCli("info " + design);
  ::close(fd);
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("unable to lock file: resource temporarily unavailable"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("HDF5_USE_FILE_LOCKING=FALSE"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST_F(IntegrityCli, AlteredTrajectoryIsAChecksumMismatch) {
  const std::string design = Path("design.h5");
  Plan(design);
  // P/BET at T = 40 s flies the straight line at 40 m/s: q[1] = (50, -720) m.
  std::string bytes = ReadWhole(design);
  const double y_m = -720.0;
  const auto at = bytes.find(std::string(reinterpret_cast<const char*>(&y_m), sizeof y_m));
  ASSERT_NE(at, std::string::npos);
  bytes[at + 3] ^= 1;  // a plausible value, 2.7e-13 m away
  std::ofstream(design, std::ios::binary) << bytes;
  for (const std::string& command : {"info " + design, "evaluate " + design + " --quiet"}) {
    const auto r = RunCli(command);
    EXPECT_EQ(r.exit_code, 3) << command;
    EXPECT_NE(r.err.find("dataset 'q_m' of " + design + ": checksum mismatch"), std::string::npos)
        << r.err;
  }
  EXPECT_EQ(ReadWhole(design), bytes) << "evaluate must not rewrite a corrupted design";
  EXPECT_TRUE(Temporaries(dir_).empty());
}

TEST_F(IntegrityCli, FormatVersion1FilesAreStillReadAndEvaluated) {
  // Written by uavsec before format 2 (variable-length strings, no checksums), evaluated.
  const std::string design = Path("v1.h5");
  fs::copy_file(testing::SourcePath("tests/data/design_v1.h5"), design);
  auto r = RunCli("info " + design);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("format_version               1\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("algorithm                    P/BET\n"), std::string::npos) << r.out;
  r = RunCli("evaluate " + design + " --samples-per-slot 1000 --flights 10 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunCli("info " + design);
  EXPECT_NE(r.out.find("format_version               3\n"), std::string::npos)
      << "the new evaluation group has format 3: " << r.out;
  // Sealed by the evaluation that rewrote it; read and verified again.
  EXPECT_NE(r.out.find("content_sha256"), std::string::npos) << r.out;
  EXPECT_EQ(
      RunCli("evaluate " + design + " --samples-per-slot 1000 --flights 10 --quiet").exit_code, 0);
}

// ---------------------------------------------------------------------------------------------
// A full disk: a tmpfs of 300 KiB, filled to leave each command too little room for its output.

class FullDiskCli : public IntegrityCli {
 protected:
  void SetUp() override {
    IntegrityCli::SetUp();
    if (::geteuid() != 0) GTEST_SKIP() << "mounting a small tmpfs needs root";
    mount_ = dir_ / "small";
    fs::create_directories(mount_);
    ASSERT_EQ(::mount("tmpfs", mount_.c_str(), "tmpfs", 0, "size=300k"), 0)
        << "mount -t tmpfs failed as root: " << std::strerror(errno);
    mounted_ = true;
  }
  void TearDown() override {
    if (mounted_) ::umount2(mount_.c_str(), MNT_DETACH);
    IntegrityCli::TearDown();
  }
  // Replaces the filler so that `bytes` stay free on the small file system.
  void Leave(std::uint64_t bytes) {
    fs::remove(mount_ / "filler");
    struct statvfs s = {};
    ASSERT_EQ(::statvfs(mount_.c_str(), &s), 0);
    const std::uint64_t free = s.f_bavail * s.f_frsize;
    ASSERT_GE(free, bytes);
    std::ofstream(mount_ / "filler") << std::string(free - bytes, 'x');
  }
  static void ExpectNoSpace(const testing::CliResult& r, const std::string& file) {
    EXPECT_EQ(r.exit_code, 3) << r.err;
    EXPECT_NE(r.err.find("no space left on device"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  std::string Small(const std::string& name) const { return (mount_ / name).string(); }

  fs::path mount_;
  bool mounted_ = false;
};

TEST_F(FullDiskCli, PlanAndEvaluateFailCleanly) {
  Leave(4096);
  auto r = RunCli(std::string("plan ") + kTiny + " --algorithm P/BET --out " + Small("d.h5"));
  ExpectNoSpace(r, Small("d.h5"));
  EXPECT_FALSE(fs::exists(Small("d.h5")));
  EXPECT_TRUE(Temporaries(mount_).empty());

  Leave(64 * 1024);
  Plan(Small("d.h5"));
  const std::string before = ReadWhole(Small("d.h5"));
  // Room for the copy of the design, not for its evaluation.
  Leave(before.size() + 4096);
  r = RunCli("evaluate " + Small("d.h5") + " --samples-per-slot 1000 --flights 4000 --quiet");
  ExpectNoSpace(r, Small("d.h5"));
  EXPECT_EQ(ReadWhole(Small("d.h5")), before);
  EXPECT_TRUE(Temporaries(mount_).empty());
  // No room even for the copy.
  Leave(0);
  r = RunCli("evaluate " + Small("d.h5") + " --samples-per-slot 1000 --quiet");
  ExpectNoSpace(r, Small("d.h5"));
  EXPECT_EQ(ReadWhole(Small("d.h5")), before);
  EXPECT_TRUE(Temporaries(mount_).empty());
}

TEST_F(FullDiskCli, CampaignRunMergeCompareAndStandardOutputFailCleanly) {
  const std::string ini = Path("tiny.ini");
  std::ofstream(ini) << "[campaign]\nname = tiny\nscenario = "
                     << testing::SourcePath("data/scenarios/paper.ini")
                     << "\nalgorithms = P&T P/BET\nseed = 3\nsamples_per_slot = 1000\nflights = "
                        "100\n[scenario]\nq0_y_m = -200\nqf_y_m = 200\n[sweep]\nt_s = 12\n";
  // A full disk at campaign start: no empty identity file; a later run on space resumes.
  Leave(0);
  auto r = RunCli("campaign run " + ini + " --out " + Small("c") + " --quiet");
  ExpectNoSpace(r, "campaign.txt");
  EXPECT_FALSE(fs::exists(Small("c/campaign.txt")));
  EXPECT_TRUE(Temporaries(mount_).empty());
  // Room for the identity file, not for the job files.
  Leave(8192);
  r = RunCli("campaign run " + ini + " --out " + Small("c") + " --quiet");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("no space left on device"), std::string::npos) << r.err;
  EXPECT_GT(fs::file_size(Small("c/campaign.txt")), 0u);
  EXPECT_TRUE(Temporaries(mount_).empty());
  // On space, the same directory resumes and completes.
  fs::remove(mount_ / "filler");
  r = RunCli("campaign run " + ini + " --out " + Small("c") + " --resume --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunCli("campaign merge " + Small("c") + " --out " + Path("merged.h5") + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;

  // No room, and room for part of the merged file (libhdf5 crashes in H5Ocopy on a disk that
  // fills midway, so merge checks the space first).
  for (int room : {0, 16 * 1024, 64 * 1024}) {
    Leave(room);
    r = RunCli("campaign merge " + Small("c") + " --out " + Small("merged.h5") + " --quiet");
    ExpectNoSpace(r, Small("merged.h5"));
    EXPECT_FALSE(fs::exists(Small("merged.h5")));
    EXPECT_TRUE(Temporaries(mount_).empty());
  }
  Leave(0);
  r = RunCli("campaign compare " + Path("merged.h5") + " --csv " + Small("compare.csv"));
  ExpectNoSpace(r, Small("compare.csv"));
  EXPECT_FALSE(fs::exists(Small("compare.csv")));
  int status = 0;
  ::waitpid(Start({"scenario", "show"}, Path("err.txt"), Small("scenario.txt")), &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 3) << status;
  EXPECT_EQ(ReadWhole(Path("err.txt")),
            "uavsec: error: cannot write standard output: no space left on device\n");
  EXPECT_TRUE(Temporaries(mount_).empty());
}

}  // namespace
}  // namespace uavsec
