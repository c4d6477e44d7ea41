// `uavsec campaign status`: job states read back against the job files themselves, after a
// finished run, a run with failing jobs and a run killed with SIGKILL; and it changes nothing.
// `campaign compare`'s machine-readable outputs against its table, parsed independently.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/resealed_edit.h"
#include "support/run_cli.h"
#include "uavsec/durable/temporary.h"
#include "uavsec/h5/hdf5_interface.h"

namespace uavsec {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::RunCli;
using testing::SourcePath;

class CampaignStatusCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new fs::path(fs::temp_directory_path() /
                         ("uavsec_campaign_status_" + std::to_string(::getpid())));
    fs::remove_all(*root_);
    fs::create_directories(*root_);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete root_;
  }
  static std::string Smoke() { return SourcePath("data/campaigns/smoke.ini"); }
  // Under the running test's own directory: the tests use the same names (c.csv, ...), and one
  // process may run them all.
  static std::string Dir(const std::string& name) {
    const fs::path dir = *root_ / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::create_directories(dir);
    return (dir / name).string();
  }

  static json StatusJson(const std::string& dir) {
    const auto r = RunCli("campaign status " + dir + " --json");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return json::parse(r.out);
  }

  // Every file and directory under `dir`: type, size, mtime (ns) and contents.
  static std::map<std::string, std::string> Snapshot(const std::string& dir) {
    std::map<std::string, std::string> out;
    auto add = [&](const fs::path& p) {
      struct stat st = {};
      EXPECT_EQ(::lstat(p.c_str(), &st), 0) << p;
      std::ostringstream entry;
      entry << st.st_mode << " " << st.st_size << " " << st.st_mtim.tv_sec << "."
            << st.st_mtim.tv_nsec;
      if (S_ISREG(st.st_mode)) entry << " " << testing::ReadWhole(p.string());
      out[p.string()] = entry.str();
    };
    add(dir);
    for (const auto& e : fs::recursive_directory_iterator(dir)) add(e.path());
    return out;
  }

  // The states the job files themselves give: status attribute, or "missing"/"temporary".
  static std::map<std::string, int> CountFromFiles(const std::string& dir, int n_jobs) {
    std::map<std::string, int> out;
    for (int id = 0; id < n_jobs; ++id) {
      char name[32];
      std::snprintf(name, sizeof name, "job-%06d.h5", id);
      const fs::path path = fs::path(dir) / "jobs" / name;
      if (fs::exists(path)) {
        const std::string status =
            h5::ReadStringAttribute(h5::OpenFile(path.string(), false), "status");
        ++out[status == "ok" ? "done" : status];
      } else {
        bool temporary = false;
        for (const auto& e : fs::directory_iterator(fs::path(dir) / "jobs")) {
          temporary |= e.path().filename().string().rfind(std::string(name) + ".", 0) == 0;
        }
        ++out[temporary ? "temporary" : "missing"];
      }
    }
    return out;
  }

  static fs::path* root_;
};
fs::path* CampaignStatusCli::root_ = nullptr;

TEST_F(CampaignStatusCli, FinishedCampaignIsDoneAndNothingChanges) {
  const std::string dir = Dir("finished");
  ASSERT_EQ(RunCli("campaign run " + Smoke() + " --out " + dir + " --quiet").exit_code, 0);
  const auto before = Snapshot(dir);
  const json j = StatusJson(dir);
  const auto text = RunCli("campaign status " + dir);
  EXPECT_EQ(before, Snapshot(dir)) << "status changed the directory";
  EXPECT_EQ(j["n_jobs"], 16);
  EXPECT_EQ(j["name"], "smoke");
  EXPECT_EQ(j["total"]["done"], 16);
  EXPECT_EQ(j["total"]["eta_s"], 0.0);
  EXPECT_GE(j["total"]["busy_s"].get<double>(), 1.0);
  EXPECT_TRUE(j["jobs_not_done"].empty());
  ASSERT_EQ(j["shards"].size(), 1u);
  EXPECT_EQ(j["shards"][0]["shard"], "1/1");
  EXPECT_TRUE(j["shards"][0]["running"].is_null()) << "the run has ended";
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("16 jobs: 16 done, 0 failed"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("finished"), std::string::npos) << text.out;

  // Not a campaign directory: a file error, and nothing created.
  const auto bad = RunCli("campaign status " + Dir("nowhere"));
  EXPECT_EQ(bad.exit_code, 3) << bad.err;
  EXPECT_FALSE(fs::exists(Dir("nowhere")));
  EXPECT_EQ(RunCli("campaign status").exit_code, 2);
}

TEST_F(CampaignStatusCli, FailedJobsAreReportedWithTheirRecordedReason) {
  std::string text = testing::ReadWhole(Smoke());
  text.replace(text.find("../scenarios/paper.ini"), 22, SourcePath("data/scenarios/paper.ini"));
  text.replace(text.find("flights = 1000"), 14, "flights = 1000\nmax_iterations = 1");
  const std::string ini = Dir("capped.ini"), dir = Dir("capped");
  std::ofstream(ini) << text;
  ASSERT_EQ(RunCli("campaign run " + ini + " --out " + dir + " --quiet").exit_code, 4);
  const json j = StatusJson(dir);
  const auto files = CountFromFiles(dir, 16);
  ASSERT_GT(files.at("failed"), 0);
  EXPECT_EQ(j["total"]["failed"], files.at("failed"));
  EXPECT_EQ(j["total"]["done"], files.count("done") ? files.at("done") : 0);
  EXPECT_EQ(j["total"]["eta_s"], 0.0) << "every job is published";
  int failed_rows = 0;
  for (const json& row : j["jobs_not_done"]) {
    ASSERT_EQ(row["state"], "failed") << row;
    ++failed_rows;
    char name[32];
    std::snprintf(name, sizeof name, "/jobs/job-%06d.h5", row["id"].get<int>());
    const h5::Object f = h5::OpenFile(dir + name, false);
    EXPECT_EQ(row["reason"], h5::ReadStringAttribute(f, "failure_reason"));
    EXPECT_EQ(row["algorithm"], h5::ReadStringAttribute(f, "algorithm"));
  }
  EXPECT_EQ(failed_rows, files.at("failed"));
  // The merged file's summary/ has each job's failure reason, termination and iterations.
  ASSERT_EQ(RunCli("campaign merge " + dir + " --out " + Dir("capped.h5") + " --quiet").exit_code,
            4);
  {
    const h5::Object summary = h5::OpenGroup(h5::OpenFile(Dir("capped.h5"), false), "summary");
    const auto reasons = h5::ReadStringDataset(summary, "failure_reason");
    const auto terminations = h5::ReadStringDataset(summary, "termination");
    const h5::DoubleArray iterations = h5::ReadDoubleDataset(summary, "iterations");
    const h5::DoubleArray ee = h5::ReadDoubleDataset(summary, "ee_ergodic_bits_per_j");
    const h5::DoubleArray se = h5::ReadDoubleDataset(summary, "ee_ergodic_stderr");
    const h5::DoubleArray low = h5::ReadDoubleDataset(summary, "ee_ergodic_ci95_low_bits_per_j");
    const h5::DoubleArray high = h5::ReadDoubleDataset(summary, "ee_ergodic_ci95_high_bits_per_j");
    const h5::DoubleArray solve_time = h5::ReadDoubleDataset(summary, "solve_time_s");
    ASSERT_EQ(reasons.size(), 16u);
    for (int id = 0; id < 16; ++id) {
      char name[32];
      std::snprintf(name, sizeof name, "/jobs/job-%06d.h5", id);
      const h5::Object f = h5::OpenFile(dir + name, false);
      EXPECT_EQ(reasons[id], h5::ReadStringAttribute(f, "failure_reason")) << id;
      EXPECT_EQ(terminations[id], h5::ReadStringAttribute(f, "termination")) << id;
      EXPECT_EQ(iterations.data[id], static_cast<double>(h5::ReadIntAttribute(f, "iterations")));
      // The CI and the planning time as the job file recorded them.
      const bool evaluated = h5::Exists(f, "evaluation");
      const double recorded_low =
          evaluated ? h5::ReadDoubleAttribute(h5::OpenGroup(f, "evaluation"), "ee_ergodic_ci95_low")
                    : std::nan("");
      const double recorded_high =
          evaluated
              ? h5::ReadDoubleAttribute(h5::OpenGroup(f, "evaluation"), "ee_ergodic_ci95_high")
              : std::nan("");
      EXPECT_TRUE(low.data[id] == recorded_low || (std::isnan(low.data[id]) && !evaluated)) << id;
      EXPECT_TRUE(high.data[id] == recorded_high || (std::isnan(high.data[id]) && !evaluated))
          << id;
      if (evaluated) {
        EXPECT_LT(low.data[id], ee.data[id]) << id;
        EXPECT_GT(high.data[id], ee.data[id]) << id;
      }
      EXPECT_EQ(solve_time.data[id], h5::ReadDoubleAttribute(f, "solve_time_s")) << id;
    }
  }
  // Status exits 0 whatever the jobs' state: it could read the directory.
  const auto r = RunCli("campaign status " + dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("did not converge"), std::string::npos) << r.out;
}

TEST_F(CampaignStatusCli, KilledRunShowsAbandonedAndMissingJobsUntilResumed) {
  const std::string dir = Dir("killed");
  // SIGKILL just before the 6th job's rename: 5 published, one temporary left by a dead process.
  int status = 0;
  ::waitpid(
      testing::StartCli({"campaign", "run", Smoke(), "--out", dir, "--quiet", "--shard", "1/1"},
                        "/dev/null", "", "before-rename:6"),
      &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  // A live writer's temporary, as a running job leaves it: this process's PID in its name.
  const fs::path live =
      fs::path(dir) / "jobs" /
      ("job-000015.h5." + durable::HostTag() + "-" + std::to_string(::getpid()) + "-1.partial");
  std::ofstream(live.string()) << "being written";
  const auto files = CountFromFiles(dir, 16);
  ASSERT_EQ(files.at("temporary"), 2) << "one abandoned, one live";
  const auto before = Snapshot(dir);
  const json j = StatusJson(dir);
  EXPECT_EQ(before, Snapshot(dir)) << "status changed the directory";
  const json& t = j["total"];
  EXPECT_EQ(t["done"].get<int>() + t["failed"].get<int>(), 5);
  EXPECT_EQ(t["abandoned"], 1);
  EXPECT_EQ(t["in_flight"], 1);
  EXPECT_EQ(t["missing"], files.at("missing"));
  EXPECT_EQ(t["missing"].get<int>() + 7, 16);
  EXPECT_EQ(j["abandoned_temporaries"], 1);
  EXPECT_GT(t["eta_s"].get<double>(), 0.0);
  EXPECT_TRUE(j["shards"][0]["running"].is_null()) << "the killed run's lock is free";
  for (const json& row : j["jobs_not_done"]) {
    if (row["state"] == "in_flight") {
      EXPECT_EQ(row["id"], 15);
      EXPECT_EQ(row["pid"], ::getpid());
    }
    if (row["state"] == "abandoned") {
      EXPECT_EQ(row["id"], 5);
      EXPECT_GT(row["pid"].get<long>(), 0);
      EXPECT_NE(row["pid"], ::getpid());
    }
  }
  fs::remove(live);
  ASSERT_EQ(RunCli("campaign run " + Smoke() + " --out " + dir + " --resume --quiet").exit_code, 0);
  const json after = StatusJson(dir);
  EXPECT_EQ(after["total"]["done"], 16);
  EXPECT_EQ(after["abandoned_temporaries"], 0);
  EXPECT_TRUE(after["jobs_not_done"].empty());
}

TEST_F(CampaignStatusCli, CompareJsonHasTheTablesNumbersAndWhereFilters) {
  const std::string dir = Dir("compared"), merged = Dir("compared.h5");
  ASSERT_EQ(RunCli("campaign run " + Smoke() + " --out " + dir + " --quiet").exit_code, 0);
  ASSERT_EQ(RunCli("campaign merge " + dir + " --out " + merged + " --quiet").exit_code, 0);
  const auto table = RunCli("campaign compare " + merged);
  const auto js = RunCli("campaign compare " + merged + " --json");
  ASSERT_EQ(table.exit_code, 0) << table.err;
  ASSERT_EQ(js.exit_code, 0) << js.err;
  const json j = json::parse(js.out);
  EXPECT_EQ(j["units"]["t_s"], "s");
  EXPECT_EQ(j["units"]["ee_reference_bits_per_j"], "bit/J");
  {
    // The merged file's sweep-key columns carry the key's unit too.
    const h5::Object f = h5::OpenFile(merged, false);
    for (const char* group : {"summary", "comparison"}) {
      EXPECT_EQ(h5::ReadStringAttribute(h5::OpenObject(h5::OpenGroup(f, group), "t_s"), "units"),
                "s")
          << group;
    }
  }
  // Table rows: t_s, reference, vs, reps, then value +- ci four times, sig, verdict, ...
  std::istringstream lines(table.out);
  std::string line;
  std::getline(lines, line);  // header
  size_t row = 0;
  while (std::getline(lines, line) && !line.empty()) {
    std::istringstream words(line);
    double t_s, ee_ref, ee_ref_ci, ee_b, ee_b_ci, diff, diff_ci, gain, gain_ci;
    std::string ref, bench, pm, sig, verdict;
    int reps;
    words >> t_s >> ref >> bench >> reps >> ee_ref >> pm >> ee_ref_ci >> ee_b >> pm >> ee_b_ci >>
        diff >> pm >> diff_ci >> gain >> pm >> gain_ci >> sig >> verdict;
    ASSERT_TRUE(words) << line;
    ASSERT_LT(row, j["rows"].size());
    const json& r = j["rows"][row++];
    EXPECT_EQ(r["t_s"].get<double>(), t_s);
    EXPECT_EQ(r["reference"], ref);
    EXPECT_EQ(r["benchmark"], bench);
    EXPECT_EQ(r["replications"], reps);
    EXPECT_NEAR(r["ee_reference_bits_per_j"].get<double>(), ee_ref, 0.0051);
    EXPECT_NEAR(r["ee_reference_ci95"].get<double>(), ee_ref_ci, 0.0051);
    EXPECT_NEAR(r["ee_benchmark_bits_per_j"].get<double>(), ee_b, 0.0051);
    EXPECT_NEAR(r["ee_benchmark_ci95"].get<double>(), ee_b_ci, 0.0051);
    EXPECT_NEAR(r["diff_bits_per_j"].get<double>(), diff, 0.0051);
    EXPECT_NEAR(r["diff_ci95"].get<double>(), diff_ci, 0.0051);
    EXPECT_NEAR(100 * r["gain_rel"].get<double>(), gain, 0.0051);
    EXPECT_NEAR(100 * r["gain_rel_ci95"].get<double>(), gain_ci, 0.0051);
    EXPECT_EQ(r["significant"].get<bool>(), sig == "yes");
    EXPECT_EQ(r["verdict"], verdict);
  }
  EXPECT_EQ(row, 6u) << "2 points x 3 benchmarks";
  EXPECT_EQ(row, j["rows"].size());

  // --csv - is the CSV file's text on stdout.
  const auto to_stdout = RunCli("campaign compare " + merged + " --csv -");
  ASSERT_EQ(RunCli("campaign compare " + merged + " --csv " + Dir("c.csv")).exit_code, 0);
  EXPECT_EQ(to_stdout.out, testing::ReadWhole(Dir("c.csv")));
  EXPECT_EQ(RunCli("campaign compare " + merged + " --csv - --json").exit_code, 2);

  // --where keeps the matching rows; an unknown key or an unmatched value names what exists.
  const json at12 =
      json::parse(RunCli("campaign compare " + merged + " --json --where t_s=12").out);
  ASSERT_EQ(at12["rows"].size(), 3u);
  for (const json& r : at12["rows"]) EXPECT_EQ(r["t_s"].get<double>(), 12.0);
  const json nj = json::parse(
      RunCli("campaign compare " + merged + " --json --where 'algorithm=NJ/T' --where t_s=20").out);
  ASSERT_EQ(nj["rows"].size(), 1u);
  EXPECT_EQ(nj["rows"][0]["benchmark"], "NJ/T");
  EXPECT_EQ(nj["rows"][0]["t_s"].get<double>(), 20.0);
  auto bad = RunCli("campaign compare " + merged + " --where t_s=13");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("{12, 20}"), std::string::npos) << bad.err;
  bad = RunCli("campaign compare " + merged + " --where h_m=100");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("algorithm, t_s"), std::string::npos) << bad.err;
  bad = RunCli("campaign compare " + merged + " --where 'algorithm=NOPE'");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("P/BET"), std::string::npos) << bad.err;

  // --summary: a header and one line per point (one reference).
  const auto summary = RunCli("campaign compare " + merged + " --summary");
  ASSERT_EQ(summary.exit_code, 0) << summary.err;
  EXPECT_EQ(std::count(summary.out.begin(), summary.out.end(), '\n'), 3) << summary.out;
  EXPECT_NE(summary.out.find("NJ/T"), std::string::npos) << summary.out;
}

// A campaign of benchmarks only has no pair to compare: compare refuses in every output mode,
// naming the pairs it would compare, and writes no CSV.
TEST_F(CampaignStatusCli, CompareRefusesACampaignWithNothingToCompare) {
  const std::string ini = Dir("benchmarks.ini"), dir = Dir("benchmarks"),
                    merged = Dir("benchmarks.h5");
  std::ofstream(ini)
      << "[campaign]\nname = benchmarks\nscenario = " << SourcePath("data/scenarios/paper.ini")
      << "\nalgorithms = NJ/T P/BET\nseed = 3\nsamples_per_slot = 4096\nflights = 0\n"
         "[scenario]\nq0_y_m = -200\nqf_y_m = 200\nt_s = 12\n";
  ASSERT_EQ(RunCli("campaign run " + ini + " --out " + dir + " --quiet").exit_code, 0);
  ASSERT_EQ(RunCli("campaign merge " + dir + " --out " + merged + " --quiet").exit_code, 0);
  const std::string csv = Dir("c.csv");
  for (const std::string& mode :
       std::vector<std::string>{"", " --summary", " --json", " --csv -", " --csv " + csv}) {
    const auto r = RunCli("campaign compare " + merged + mode);
    EXPECT_EQ(r.exit_code, 2) << mode << ": " << r.err;
    EXPECT_EQ(r.out, "") << mode;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << mode << ": " << r.err;
    EXPECT_NE(r.err.find("has nothing to compare"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("P&T with NJ/T, NP/T, P/BET"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(csv));
}

// Jobs of two builds (one job file's commit changed as another build would have written it): the
// merge warns on stderr, even with --quiet, and records it; one build gives no warning.
TEST_F(CampaignStatusCli, MergeWarnsWhenJobsComeFromDifferentBuilds) {
  const std::string dir = Dir("builds");
  ASSERT_EQ(RunCli("campaign run " + Smoke() + " --out " + dir + " --quiet").exit_code, 0);
  auto r = RunCli("campaign merge " + dir + " --out " + Dir("one-build.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  {
    const h5::Object f = h5::OpenFile(Dir("one-build.h5"), false);
    EXPECT_EQ(h5::ReadStringAttribute(f, "provenance_warning"), "");
    EXPECT_NE(h5::ReadStringAttribute(f, "job_builds").find(": 16 jobs"), std::string::npos);
  }
  {
    const testing::ResealedEdit job(dir + "/jobs/job-000003.h5");
    h5::WriteAttribute(job, "git_commit", std::string("0123abc"));
  }
  r = RunCli("campaign merge " + dir + " --out " + Dir("two-builds.h5") + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("merge: warning: the job files come from 2 different uavsec builds"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("(commit 0123abc): 1 job"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(": 15 jobs"), std::string::npos) << r.err;
  {
    const h5::Object f = h5::OpenFile(Dir("two-builds.h5"), false);
    EXPECT_NE(h5::ReadStringAttribute(f, "provenance_warning").find("2 different uavsec builds"),
              std::string::npos);
  }
  // A second directory holding identical copies, one of them by the other build: whichever order
  // the directories come in, the merge warns and keeps the same copies.
  const std::string copy = Dir("builds-copy");
  fs::copy(dir, copy, fs::copy_options::recursive);
  {
    const testing::ResealedEdit job(dir + "/jobs/job-000003.h5");
    h5::WriteAttribute(
        job, "git_commit",
        h5::ReadStringAttribute(h5::OpenFile(dir + "/jobs/job-000004.h5", false), "git_commit"));
  }
  std::string kept[2];
  for (int order = 0; order < 2; ++order) {
    const std::string out = Dir("order-" + std::to_string(order) + ".h5");
    r = RunCli("campaign merge " + (order ? copy + " " + dir : dir + " " + copy) + " --out " + out +
               " --quiet");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("the job files come from 2 different uavsec builds"), std::string::npos)
        << order << ": " << r.err;
    kept[order] = h5::ReadStringAttribute(h5::OpenFile(out, false), "job_builds");
  }
  EXPECT_EQ(kept[0], kept[1]);
}

}  // namespace
}  // namespace uavsec
