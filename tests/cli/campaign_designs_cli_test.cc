// Drives campaigns with external designs ([designs]): the import for each scenario point, the
// pairing with P&T by common random numbers, the identity's SHA-256 of each file, kill -9 and
// resume, shards and merge, status.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "support/file_fixture.h"
#include "support/h5_compare.h"
#include "support/resealed_edit.h"
#include "support/run_cli.h"
#include "uavsec/h5/hdf5_interface.h"

namespace uavsec {
namespace {

namespace fs = std::filesystem;
using testing::RunCli;
using testing::SourcePath;

// The smoke campaign's short hop at T = 12 and 20 s, with P&T and NJ/T, one replication.
std::string PlannedCampaign() {
  return "[campaign]\nname = designs\nscenario = " + SourcePath("data/scenarios/paper.ini") +
         "\nalgorithms = P&T NJ/T\nreplications = 1\nseed = 7\nsamples_per_slot = 65536\n"
         "flights = 1000\n\n[scenario]\nq0_x_m = 50\nq0_y_m = -200\nqf_x_m = 50\nqf_y_m = 200\n\n"
         "[sweep]\nt_s = 12 20\n";
}

// The planned campaign with `designs` as its [designs] section.
std::string WithDesigns(const std::string& designs) {
  return PlannedCampaign() + "\n[designs]\n" + designs;
}

void WriteText(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

// The design of a job file as a CSV design (%.17g reads back to the same doubles), written
// without the importer's code: q_m is N+1 rows x 2, the powers N values.
void WriteDesignCsv(const std::string& job_file, const fs::path& csv) {
  const h5::Object f = h5::OpenFile(job_file, false);
  const Eigen::VectorXd p_s = h5::ReadVector(f, "p_s_w"), p_u = h5::ReadVector(f, "p_u_w");
  const Eigen::MatrixXd q = h5::ReadMatrix(f, "q_m", p_s.size() + 1, 2);
  std::ofstream out(csv);
  out << "x_m,y_m,p_s_w,p_u_w\n";
  char line[128];
  for (Eigen::Index n = 0; n < q.rows(); ++n) {
    std::snprintf(line, sizeof line, "%.17g,%.17g", q(n, 0), q(n, 1));
    out << line;
    if (n == 0) {
      out << ",,\n";
      continue;
    }
    std::snprintf(line, sizeof line, ",%.17g,%.17g\n", p_s(n - 1), p_u(n - 1));
    out << line;
  }
}

// P&T's own designs, exported from a campaign without [designs] (A), are the external design
// Own-PT of campaign B: B = A's jobs (0 P&T, 1 NJ/T of point 0; 2, 3 of point 1) plus Own-PT's
// jobs 2 and 5, run and merged.
void RunTheCampaigns(const fs::path& dir) {
  WriteText(dir / "a.ini", PlannedCampaign());
  const std::string a = (dir / "A").string(), b = (dir / "B").string();
  const auto ra = RunCli("campaign run " + (dir / "a.ini").string() + " --out " + a + " --quiet");
  ASSERT_EQ(ra.exit_code, 0) << ra.err;
  fs::create_directories(dir / "designs");
  WriteDesignCsv(a + "/jobs/job-000000.h5", dir / "designs/pt_T12.csv");
  WriteDesignCsv(a + "/jobs/job-000002.h5", dir / "designs/pt_T20.csv");
  WriteText(dir / "b.ini", WithDesigns("Own-PT = designs/pt_T{t_s}.csv\n"));
  const auto rb = RunCli("campaign run " + (dir / "b.ini").string() + " --out " + b + " --quiet");
  ASSERT_EQ(rb.exit_code, 0) << rb.err;
  const auto m = RunCli("campaign merge " + b + " --out " + b + ".h5 --quiet");
  ASSERT_EQ(m.exit_code, 0) << m.err;
}

TEST(CampaignDesignsCliSetup, RunsTheCampaigns) {
  if (!testing::FixtureDir()) GTEST_SKIP() << "UAVSEC_FIXTURE_DIR is set by CTest";
  RunTheCampaigns(testing::FreshFixtureDir());
}

class CampaignDesignsCli : public testing::PreparedFilesTest<RunTheCampaigns> {
 protected:
  static std::string Path(const std::string& name) { return (*root_ / name).string(); }
  static std::string Job(const std::string& dir, int id) {
    char name[32];
    std::snprintf(name, sizeof name, "/jobs/job-%06d.h5", id);
    return Path(dir) + name;
  }
  static void ExpectSameAsB(const std::string& merged) {
    const h5::Object a = h5::OpenFile(Path("B.h5"), false), b = h5::OpenFile(merged, false);
    EXPECT_GT(testing::ExpectSameDatasets(a, b), 6 * 20);
  }
};

// Every attribute of the two evaluation groups but the times, and every dataset, bit for bit.
void ExpectSameEvaluation(const std::string& x, const std::string& y) {
  const h5::Object fx = h5::OpenFile(x, false), fy = h5::OpenFile(y, false);
  const h5::Object ex = h5::OpenGroup(fx, "evaluation"), ey = h5::OpenGroup(fy, "evaluation");
  EXPECT_GT(testing::ExpectSameDatasets(ex, ey, x), 2);
  const std::vector<std::string> names = h5::ListAttributes(ex);
  EXPECT_EQ(names, h5::ListAttributes(ey));
  int compared = 0;
  for (const std::string& name : names) {
    if (name.find("time") != std::string::npos || name.ends_with("_s")) continue;
    if (h5::AttributeType(ex, name) != h5::TypeClass::kFloat) continue;
    const double a = h5::ReadDoubleAttribute(ex, name), b = h5::ReadDoubleAttribute(ey, name);
    EXPECT_TRUE(a == b || (a != a && b != b)) << name << ": " << a << " vs " << b;
    ++compared;
  }
  EXPECT_GT(compared, 5);
}

TEST_F(CampaignDesignsCli, PandTsOwnDesignImportedIsEvaluatedBitForBitWithAGainOfZero) {
  // Jobs 0 (P&T) and 2 (Own-PT) of point 0, 3 and 5 of point 1.
  for (const auto& [pt, own, t_s] : {std::tuple{0, 2, 12}, std::tuple{3, 5, 20}}) {
    const h5::Object fp = h5::OpenFile(Job("B", pt), false),
                     fo = h5::OpenFile(Job("B", own), false);
    EXPECT_EQ(h5::ReadStringAttribute(fo, "algorithm"), "Own-PT");
    EXPECT_EQ(h5::ReadStringAttribute(fo, "origin"), "imported");
    EXPECT_EQ(h5::ReadStringAttribute(fo, "status"), "ok");
    const std::string csv = "designs/pt_T" + std::to_string(t_s) + ".csv";
    EXPECT_EQ(h5::ReadStringAttribute(fo, "source_file"), csv);
    const auto sum = testing::RunCommand("sha256sum " + Path(csv));
    EXPECT_EQ(h5::ReadStringAttribute(fo, "source_sha256"), sum.out.substr(0, 64));
    for (const char* name : {"q_m", "p_s_w", "p_u_w"}) {
      EXPECT_EQ(h5::ReadDoubleDataset(fp, name).data, h5::ReadDoubleDataset(fo, name).data) << name;
    }
    ExpectSameEvaluation(Job("B", pt), Job("B", own));
  }
  // The planned jobs are those of the campaign without [designs].
  for (const auto& [a, b] : {std::pair{0, 0}, std::pair{1, 1}, std::pair{2, 3}, std::pair{3, 4}}) {
    ExpectSameEvaluation(Job("A", a), Job("B", b));
  }
  const auto r = RunCli("campaign compare " + Path("B.h5") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int rows = 0;
  const nlohmann::json comparison = nlohmann::json::parse(r.out);
  for (const auto& row : comparison["rows"]) {
    if (row["benchmark"] != "Own-PT") continue;
    ++rows;
    EXPECT_EQ(row["reference"], "P&T");
    EXPECT_EQ(row["diff_bits_per_j"].get<double>(), 0.0);
    EXPECT_EQ(row["diff_ci95"].get<double>(), 0.0);
    EXPECT_EQ(row["gain_rel"].get<double>(), 0.0);
    EXPECT_EQ(row["verdict"], "equivalent");
    EXPECT_EQ(row["ee_reference_bits_per_j"], row["ee_benchmark_bits_per_j"]);
  }
  EXPECT_EQ(rows, 2);
  const auto table = RunCli("campaign compare " + Path("B.h5") + " --summary");
  EXPECT_NE(table.out.find("Own-PT +0.00 +- 0.00 equivalent"), std::string::npos) << table.out;
}

// One bad [designs] entry and what its one-line error must name; nothing is created.
struct BadDesigns {
  std::string section;
  int exit_code;
  std::string names;
};

TEST_F(CampaignDesignsCli, BadDesignsAreOneLineErrorsBeforeAnyWork) {
  // A design infeasible at T = 12: a source power above p_s_max.
  std::string infeasible = testing::ReadWhole(Path("designs/pt_T12.csv"));
  const size_t row1 = infeasible.find('\n', infeasible.find('\n') + 1) + 1;
  const size_t p_s = infeasible.find(',', infeasible.find(',', row1) + 1) + 1;
  infeasible.replace(p_s, infeasible.find(',', p_s) - p_s, "100");
  WriteText(*root_ / "designs/hot_T12.csv", infeasible);
  const std::vector<BadDesigns> cases = {
      {"X = designs/pt_T{T}.csv\n", 2, "{T}"},
      {"X = designs/pt_T{t_s.csv\n", 2, "'{' without its '}'"},
      {"X = designs/none_T{t_s}.csv\n", 3, "none_T12.csv"},
      {"X = designs/pt_T12.csv\n", 2, "point 1 (t_s = 20)"},  // 24 slots where 40 are
      {"X = designs/pt_T{t_s}.csv\nX = designs/pt_T{t_s}.csv\n", 2, "X"},
      {"P&T = designs/pt_T{t_s}.csv\n", 2, "algorithm P&T"},
      {"nj/t = designs/pt_T{t_s}.csv\n", 2, "algorithm NJ/T"},
      {"X = designs/hot_T{t_s}.csv\n", 2, "infeasible"},
  };
  int n = 0;
  for (const BadDesigns& c : cases) {
    const std::string ini = Path("bad" + std::to_string(n) + ".ini");
    const std::string out = Path("bad" + std::to_string(n++));
    WriteText(ini, WithDesigns(c.section));
    const auto r = RunCli("campaign run " + ini + " --out " + out + " --quiet");
    EXPECT_EQ(r.exit_code, c.exit_code) << c.section << r.err;
    EXPECT_NE(r.err.find(c.names), std::string::npos) << c.section << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.find("--allow-infeasible"), std::string::npos) << "not a campaign's option";
    EXPECT_FALSE(fs::exists(out)) << c.section;
  }
}

// "hash X" of a dry run's line.
std::string HashOf(const std::string& ini) {
  const auto r = RunCli("campaign run " + ini + " --out /nonexistent --dry-run");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const size_t at = r.out.find("(hash ");
  return at == std::string::npos ? "" : r.out.substr(at + 6, 16);
}

TEST_F(CampaignDesignsCli, AChangedFileChangesTheIdentityAndIsNeverMixed) {
  const std::string b = Path("b.ini"), csv = Path("designs/pt_T20.csv");
  const std::string original = testing::ReadWhole(csv), hash = HashOf(b);
  EXPECT_NE(hash, HashOf(Path("a.ini")));
  // The same design under other bytes: a comment line.
  WriteText(csv, original + "# edited\n");
  EXPECT_NE(HashOf(b), hash);
  const auto resumed = RunCli("campaign run " + b + " --out " + Path("B") + " --quiet");
  EXPECT_EQ(resumed.exit_code, 2) << resumed.err;
  EXPECT_NE(resumed.err.find("pt_T20.csv' (scenario point 1) has changed"), std::string::npos)
      << resumed.err;
  EXPECT_EQ(std::count(resumed.err.begin(), resumed.err.end(), '\n'), 1) << resumed.err;
  // A second directory run with the edited file does not merge with the first.
  ASSERT_EQ(RunCli("campaign run " + b + " --out " + Path("B2") + " --quiet").exit_code, 0);
  const auto merged =
      RunCli("campaign merge " + Path("B") + " " + Path("B2") + " --out " + Path("m.h5"));
  EXPECT_EQ(merged.exit_code, 2) << merged.err;
  EXPECT_NE(merged.err.find("external design Own-PT's file of scenario point 1 changed"),
            std::string::npos)
      << merged.err;
  // Restored, the campaign is the first again: its directory resumes with nothing to do.
  WriteText(csv, original);
  EXPECT_EQ(HashOf(b), hash);
  const auto again = RunCli("campaign run " + b + " --out " + Path("B"));
  EXPECT_EQ(again.exit_code, 0) << again.err;
}

TEST_F(CampaignDesignsCli, AJobOfAnotherFileIsRefusedByMergeAndResume) {
  fs::copy(Path("B"), Path("B3"), fs::copy_options::recursive);
  {
    // Point 1's Own-PT job as if evaluated from another version of its file (resealed).
    const testing::ResealedEdit f(Job("B3", 5));
    h5::WriteAttribute(f, "source_sha256", std::string(64, '0'));
  }
  const std::string why = "was evaluated from another file of external design Own-PT";
  const auto merged = RunCli("campaign merge " + Path("B3") + " --out " + Path("b3.h5"));
  EXPECT_EQ(merged.exit_code, 3) << merged.err;
  EXPECT_NE(merged.err.find(why), std::string::npos) << merged.err;
  const auto resumed = RunCli("campaign run " + Path("b.ini") + " --out " + Path("B3"));
  EXPECT_EQ(resumed.exit_code, 3) << resumed.err;
  EXPECT_NE(resumed.err.find(why), std::string::npos) << resumed.err;
}

TEST_F(CampaignDesignsCli, KilledRunsResumeToTheUninterruptedRun) {
  int n = 0;
  // The 3rd file published is point 0's Own-PT job, the 6th point 1's.
  for (const char* fault : {"before-flush:3", "before-rename:3", "before-rename:6"}) {
    const std::string dir = Path("killed" + std::to_string(n++));
    int status = 0;
    const pid_t child = testing::StartCli(
        {"campaign", "run", Path("b.ini"), "--out", dir, "--quiet"}, "/dev/null", "", fault);
    ::waitpid(child, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << fault;
    const auto s = RunCli("campaign status " + dir + " --json");
    ASSERT_EQ(s.exit_code, 0) << s.err;
    const auto j = nlohmann::json::parse(s.out);
    bool listed = false;
    for (const auto& job : j["jobs_not_done"]) {
      listed |= job["algorithm"] == "Own-PT" && job["state"] == "abandoned";
    }
    EXPECT_TRUE(listed) << fault << ": " << s.out;
    const auto r = RunCli("campaign run " + Path("b.ini") + " --out " + dir + " --resume --quiet");
    ASSERT_EQ(r.exit_code, 0) << fault << ": " << r.err;
    ASSERT_EQ(RunCli("campaign merge " + dir + " --out " + dir + ".h5 --quiet").exit_code, 0);
    ExpectSameAsB(dir + ".h5");
  }
}

TEST_F(CampaignDesignsCli, ShardsMergeToTheSingleRunAndStatusNamesTheExternalJobs) {
  const std::string s1 = Path("shard1"), s2 = Path("shard2");
  ASSERT_EQ(
      RunCli("campaign run " + Path("b.ini") + " --out " + s1 + " --shard 1/2 --quiet").exit_code,
      0);
  // Shard 1/2 ran point 0: point 1's jobs 3-5 are missing, Own-PT's among them.
  const auto s = RunCli("campaign status " + s1 + " --json");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  std::vector<std::string> missing;
  const nlohmann::json status = nlohmann::json::parse(s.out);
  for (const auto& job : status["jobs_not_done"]) {
    missing.push_back(std::to_string(job["id"].get<int>()) + " " +
                      job["algorithm"].get<std::string>());
  }
  EXPECT_EQ(missing, (std::vector<std::string>{"3 P&T", "4 NJ/T", "5 Own-PT"}));
  ASSERT_EQ(
      RunCli("campaign run " + Path("b.ini") + " --out " + s2 + " --shard 2/2 --quiet").exit_code,
      0);
  const auto m =
      RunCli("campaign merge " + s2 + " " + s1 + " --out " + Path("shards.h5") + " --quiet");
  ASSERT_EQ(m.exit_code, 0) << m.err;
  ExpectSameAsB(Path("shards.h5"));
}

}  // namespace
}  // namespace uavsec
