// Progress of `uavsec plan` and `uavsec evaluate` on stderr: as a log (a file), every line new and
// carrying its fields; live on a pseudo-terminal; and never a different number in the files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "support/h5_compare.h"
#include "support/run_cli.h"
#include "uavsec/h5/hdf5_interface.h"
#include "uavsec/sample/evaluate.h"

namespace uavsec {
namespace {

namespace fs = std::filesystem;
using testing::ExpectSameDatasets;
using testing::ReadWhole;
using testing::RunCli;

// The lines of `err` that start with `prefix` and contain `marker`.
std::vector<std::string> ProgressLines(const std::string& err, const std::string& prefix,
                                       const std::string& marker) {
  std::vector<std::string> lines;
  std::istringstream in(err);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(prefix, 0) == 0 && line.find(marker) != std::string::npos) {
      lines.push_back(line);
    }
  }
  return lines;
}

void ExpectNoRepeatedLine(const std::string& err) {
  std::istringstream in(err);
  std::set<std::string> seen;
  for (std::string line; std::getline(in, line);) {
    EXPECT_TRUE(seen.insert(line).second) << "repeated: " << line << "\nin:\n" << err;
  }
}

class ProgressCli : public ::testing::Test {
 protected:
  // One design, planned twice: with a progress line for every BCD iteration and quietly.
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("uavsec_progress_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    plan_ = RunCli("plan --algorithm NP/T --t_s 60 --threads 2 --progress-interval 0 --out " +
                   Path("design.h5"));
    quiet_plan_ = RunCli("plan --algorithm NP/T --t_s 60 --quiet --out " + Path("quiet.h5"));
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::string Path(const std::string& name) { return (dir_ / name).string(); }
  static std::string Copy(const std::string& name) {
    fs::copy_file(Path("design.h5"), Path(name), fs::copy_options::overwrite_existing);
    return Path(name);
  }
  // Evaluates two copies of the design, with progress every round (`progress` options, stderr
  // a file) and quietly on another thread count; the evaluations must be the same bit for bit.
  static std::string EvaluateBoth(const std::string& options, const std::string& tag) {
    const std::string loud = Copy(tag + "_progress.h5"), quiet = Copy(tag + "_quiet.h5");
    const auto r =
        RunCli("evaluate " + loud + " " + options + " --threads 2 --progress-interval 0");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const auto q = RunCli("evaluate " + quiet + " " + options + " --threads 1 --quiet");
    EXPECT_EQ(q.exit_code, 0) << q.err;
    EXPECT_EQ(q.err, "");
    const h5::Object a = h5::OpenFile(loud, false), b = h5::OpenFile(quiet, false);
    EXPECT_GE(ExpectSameDatasets(h5::OpenGroup(a, "evaluation"), h5::OpenGroup(b, "evaluation")),
              18);
    return r.err;
  }
  static inline fs::path dir_;
  static inline testing::CliResult plan_, quiet_plan_;
};

TEST_F(ProgressCli, PlanLogsStartIterationAndBestEeAndChangesNoNumber) {
  ASSERT_EQ(plan_.exit_code, 0) << plan_.err;
  ASSERT_EQ(quiet_plan_.exit_code, 0) << quiet_plan_.err;
  EXPECT_EQ(quiet_plan_.err, "");
  EXPECT_EQ(plan_.out, "");
  const auto lines = ProgressLines(plan_.err, "plan: start ", "BCD iteration");
  // NP/T runs two starts of several BCD iterations each.
  EXPECT_GE(lines.size(), 4u) << plan_.err;
  for (const std::string& line : lines) {
    EXPECT_NE(line.find(" bit/J, best so far "), std::string::npos) << line;
  }
  ExpectNoRepeatedLine(plan_.err);
  EXPECT_EQ(plan_.err.find('\r'), std::string::npos);
  const h5::Object a = h5::OpenFile(Path("design.h5"), false);
  const h5::Object b = h5::OpenFile(Path("quiet.h5"), false);
  EXPECT_GE(ExpectSameDatasets(a, b), 3);
}

TEST_F(ProgressCli, FixedSampleEvaluationLogsSamplesRateAndEta) {
  ASSERT_EQ(plan_.exit_code, 0) << plan_.err;
  const std::string err = EvaluateBoth("--samples-per-slot 100000 --flights 100", "fixed");
  const auto lines = ProgressLines(err, "evaluate: ", " samples per slot in 120 slots");
  // One round per chunk of kEvaluationChunkSamples, a line for each (no interval).
  const std::int64_t rounds = (100000 + kEvaluationChunkSamples - 1) / kEvaluationChunkSamples;
  EXPECT_GE(rounds, 3);
  EXPECT_EQ(static_cast<std::int64_t>(lines.size()), rounds) << err;
  for (const std::string& line : lines) {
    EXPECT_NE(line.find("/100000 samples per slot"), std::string::npos) << line;
    EXPECT_NE(line.find(" samples/s, "), std::string::npos) << line;
    EXPECT_NE(line.find(", ETA "), std::string::npos) << line;
  }
  EXPECT_NE(lines.back().find("100000/100000 samples per slot in 120 slots (100%)"),
            std::string::npos)
      << err;
  ExpectNoRepeatedLine(err);
}

// The precision target used to print "k / N slots at target" after every round, the same line
// dozens of times while no slot finished.
TEST_F(ProgressCli, PrecisionTargetEvaluationNeverRepeatsALine) {
  ASSERT_EQ(plan_.exit_code, 0) << plan_.err;
  const std::string err =
      EvaluateBoth("--rel-stderr 0.002 --max-samples-per-slot 200000 --flights 100", "target");
  const auto lines = ProgressLines(err, "evaluate: ", " slots at target, ");
  EXPECT_GE(lines.size(), 2u) << err;
  for (const std::string& line : lines) {
    EXPECT_NE(line.find(" samples drawn, "), std::string::npos) << line;
    EXPECT_NE(line.find(", ETA at most "), std::string::npos) << line;
  }
  ExpectNoRepeatedLine(err);
}

// A campaign logs a line per finished job without an interval: jobs done of the total, each
// line new.
TEST_F(ProgressCli, CampaignRunLogsJobsDoneAndEta) {
  const auto r = RunCli("campaign run " + testing::SourcePath("tests/golden/golden.ini") +
                        " --threads 2 --progress-interval 0 --out " + Path("campaign"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lines = ProgressLines(r.err, "campaign: ", " jobs, last ");
  EXPECT_GE(lines.size(), 2u) << r.err;
  for (const std::string& line : lines) {
    EXPECT_NE(line.find(" jobs/min, ETA "), std::string::npos) << line;
  }
  EXPECT_EQ(lines.back().rfind("campaign: 8/8 jobs, last ", 0), 0u) << r.err;
  ExpectNoRepeatedLine(r.err);
}

// At the default interval (10 s) a run of a second logs no progress, only its summary.
TEST_F(ProgressCli, AShortRunLogsOnlyItsSummary) {
  ASSERT_EQ(plan_.exit_code, 0) << plan_.err;
  const auto r = RunCli("evaluate " + Copy("short.h5") + " --samples-per-slot 20000");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(ProgressLines(r.err, "evaluate: ", "samples per slot").size(), 0u) << r.err;
  EXPECT_NE(r.err.find("evaluate: true ergodic EE"), std::string::npos) << r.err;
}

// On a terminal (script(1) gives the command a pseudo-terminal) the line is redrawn in place and
// ended before the summary.
TEST_F(ProgressCli, LiveOnATerminal) {
  ASSERT_EQ(plan_.exit_code, 0) << plan_.err;
  if (std::system("command -v script >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "script(1) is not installed";
  }
  const std::string out = Path("tty.txt");
  const std::string command =
      "script -qec '" + std::string(UAVSEC_CLI) + " evaluate " + Copy("tty.h5") +
      " --samples-per-slot 100000 --flights 100' /dev/null >" + out + " 2>&1 </dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0) << ReadWhole(out);
  const std::string text = ReadWhole(out);
  EXPECT_NE(text.find("\revaluate: "), std::string::npos) << text;
  EXPECT_NE(text.find("samples per slot in 120 slots"), std::string::npos) << text;
  EXPECT_NE(text.find("\033[K"), std::string::npos) << text;
  // The terminal turns "\n" into "\r\n".
  const size_t summary = text.find("evaluate: true ergodic EE");
  ASSERT_NE(summary, std::string::npos) << text;
  ASSERT_GE(summary, 2u);
  EXPECT_EQ(text.substr(summary - 2, 2), "\r\n") << text;
}

}  // namespace
}  // namespace uavsec
