// Drives `uavsec campaign`: kill -9 at many moments (including mid-write), resume, shards,
// merge and compare, against an uninterrupted reference run.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <thread>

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

// The uninterrupted reference run of the smoke campaign, and its merge, into `dir`.
void RunTheReference(const fs::path& dir) {
  const std::string reference = (dir / "reference").string();
  const auto r = RunCli("campaign run " + SourcePath("data/campaigns/smoke.ini") + " --out " +
                        reference + " --threads 2 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto m = RunCli("campaign merge " + reference + " --out " + reference + ".h5 --quiet");
  ASSERT_EQ(m.exit_code, 0) << m.err;
}

// The CTest fixture of CampaignCli (run once before its tests).
TEST(CampaignCliSetup, RunsAndMergesTheReference) {
  if (!testing::FixtureDir()) GTEST_SKIP() << "UAVSEC_FIXTURE_DIR is set by CTest";
  RunTheReference(testing::FreshFixtureDir());
}

class CampaignCli : public testing::PreparedFilesTest<RunTheReference> {
 protected:
  static std::string Smoke() { return SourcePath("data/campaigns/smoke.ini"); }
  static std::string Dir(const std::string& name) { return (*root_ / name).string(); }

  // Every published job file must open; temporaries are the only other files.
  static void ExpectOnlyWholeFiles(const std::string& dir) {
    if (!fs::exists(fs::path(dir) / "jobs")) return;
    for (const auto& e : fs::directory_iterator(fs::path(dir) / "jobs")) {
      const std::string name = e.path().filename().string();
      if (name.find(".partial") != std::string::npos) continue;
      ASSERT_EQ(e.path().extension(), ".h5") << name;
      EXPECT_NO_THROW(h5::OpenFile(e.path().string(), false))
          << name << " is under a final name but broken";
    }
  }

  static void ExpectSameAsReference(const std::string& merged) {
    const h5::Object a = h5::OpenFile(Dir("reference.h5"), false), b = h5::OpenFile(merged, false);
    EXPECT_GT(testing::ExpectSameDatasets(a, b), 16 * 20);
  }

  static pid_t Start(const std::vector<std::string>& args, const char* fault = nullptr) {
    return testing::StartCli(args, "/dev/null", "", fault);
  }
};

TEST_F(CampaignCli, KilledAtInjectedPointsResumesToIdenticalResults) {
  int n = 0;
  for (const char* fault : {"before-flush:1", "before-rename:1", "before-flush:5",
                            "before-rename:9", "before-rename:16"}) {
    const std::string dir = Dir("fault" + std::to_string(n++));
    int status = 0;
    ::waitpid(Start({"campaign", "run", Smoke(), "--out", dir, "--quiet"}, fault), &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << fault;
    ExpectOnlyWholeFiles(dir);
    const auto r = RunCli("campaign run " + Smoke() + " --out " + dir + " --resume --quiet");
    ASSERT_EQ(r.exit_code, 0) << fault << ": " << r.err;
    ExpectOnlyWholeFiles(dir);
    for (const auto& e : fs::directory_iterator(fs::path(dir) / "jobs")) {
      EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos)
          << "temporary left";
    }
    ASSERT_EQ(RunCli("campaign merge " + dir + " --out " + dir + ".h5 --quiet").exit_code, 0);
    ExpectSameAsReference(dir + ".h5");
  }
}

TEST_F(CampaignCli, KilledAtTimedMomentsResumesToIdenticalResults) {
  for (int delay_ms : {30, 90, 160, 260}) {
    const std::string dir = Dir("timed" + std::to_string(delay_ms));
    const pid_t child = Start({"campaign", "run", Smoke(), "--out", dir, "--quiet"});
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    ExpectOnlyWholeFiles(dir);
    // Re-running the same command resumes, like --resume.
    ASSERT_EQ(RunCli("campaign run " + Smoke() + " --out " + dir + " --quiet").exit_code, 0);
    ASSERT_EQ(RunCli("campaign merge " + dir + " --out " + dir + ".h5 --quiet").exit_code, 0);
    ExpectSameAsReference(dir + ".h5");
  }
}

// Shards split the points (each point's designs are planned once, in one shard): of the smoke
// campaign's two points, shard 1/3 runs point 0 (jobs 0-7), 2/3 point 1 (jobs 8-15), 3/3 none.
TEST_F(CampaignCli, ThreeShardsMergeToTheSingleRunInAnyOrder) {
  for (int k = 1; k <= 3; ++k) {
    const auto r = RunCli("campaign run " + Smoke() + " --out " + Dir("shard" + std::to_string(k)) +
                          " --shard " + std::to_string(k) + "/3");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find(k == 3 ? "0 jobs: 0 run" : "8 jobs: 8 run"), std::string::npos) << r.err;
  }
  const auto a = RunCli("campaign merge " + Dir("shard1") + " " + Dir("shard2") + " " +
                        Dir("shard3") + " --out " + Dir("shards.h5") + " --quiet");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ExpectSameAsReference(Dir("shards.h5"));
  const auto b = RunCli("campaign merge " + Dir("shard3") + " " + Dir("shard1") + " " +
                        Dir("shard2") + " --out " + Dir("shards_reversed.h5") + " --quiet");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  ExpectSameAsReference(Dir("shards_reversed.h5"));
  // Missing shards are reported, with exit code 4 and the merged file still written.
  const auto partial = RunCli("campaign merge " + Dir("shard1") + " --out " + Dir("partial.h5"));
  EXPECT_EQ(partial.exit_code, 4);
  EXPECT_NE(partial.err.find("missing jobs: 8 9 10 11 12 13 14 15\n"), std::string::npos)
      << partial.err;
  // A job in two directories is a duplicate: identical, so kept once and reported.
  const auto dup = RunCli("campaign merge " + Dir("shard1") + " " + Dir("reference") + " --out " +
                          Dir("dup.h5"));
  EXPECT_EQ(dup.exit_code, 0) << dup.err;
  EXPECT_NE(dup.err.find("8 duplicates"), std::string::npos) << dup.err;
  ExpectSameAsReference(Dir("dup.h5"));
}

// A job run twice by different kernel builds ("auto" on CPUs that differ) agrees to rounding:
// the merge keeps one copy, the one whose build name sorts first, whatever the directory order.
// A copy that differs beyond rounding, or differs at all under the same build, is refused.
TEST_F(CampaignCli, DuplicatesFromOtherKernelBuildsMergeUpToRounding) {
  // A copy of the reference with job 3 as another CPU might have computed it.
  auto other_cpu = [&](const std::string& name, const std::string& isa, double relative_change) {
    fs::copy(Dir("reference"), Dir(name), fs::copy_options::recursive);
    const std::string job = (fs::path(Dir(name)) / "jobs" / "job-000003.h5").string();
    const testing::ResealedEdit f(job);
    const h5::Object g = h5::OpenGroup(f, "evaluation");
    h5::WriteAttribute(g, "kernel_isa", isa);
    std::vector<double> rate = h5::ReadDoubleDataset(g, "rate_u_mc").data;
    rate[5] *= 1.0 + relative_change;
    h5::DeleteLink(g, "rate_u_mc");
    h5::WriteDataset(g, "rate_u_mc", rate, {rate.size()}, "bps/Hz");
    // ... and the slot's secrecy rate with it, as that build would (merge checks it follows).
    std::vector<double> secrecy = h5::ReadDoubleDataset(g, "secrecy_ergodic_mc").data;
    double sum_before = 0.0, sum_after = 0.0;
    for (double x : secrecy) sum_before += x;
    secrecy[5] = std::max(0.0, rate[5] - h5::ReadDoubleDataset(g, "rate_e_mc").data[5]);
    for (double x : secrecy) sum_after += x;
    h5::DeleteLink(g, "secrecy_ergodic_mc");
    h5::WriteDataset(g, "secrecy_ergodic_mc", secrecy, {secrecy.size()}, "bps/Hz");
    const double ee = h5::ReadDoubleAttribute(g, "ee_ergodic_bits_per_j");
    h5::WriteAttribute(g, "ee_ergodic_bits_per_j", ee * sum_after / sum_before);
    // Its CI moves with the EE (the stderrs, hence the half-width, are unchanged).
    for (const char* bound : {"ee_ergodic_ci95_low", "ee_ergodic_ci95_high"}) {
      h5::WriteAttribute(g, bound,
                         h5::ReadDoubleAttribute(g, bound) - ee + ee * sum_after / sum_before);
    }
    return rate[5];
  };
  const double changed = other_cpu("avx2_cpu", "avx2", 1e-14);
  const auto a = RunCli("campaign merge " + Dir("reference") + " " + Dir("avx2_cpu") + " --out " +
                        Dir("isa_a.h5"));
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_NE(a.err.find("equal to rounding; kept the avx2 copy"), std::string::npos) << a.err;
  const auto b = RunCli("campaign merge " + Dir("avx2_cpu") + " " + Dir("reference") + " --out " +
                        Dir("isa_b.h5") + " --quiet");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  {
    const h5::Object fa = h5::OpenFile(Dir("isa_a.h5"), false),
                     fb = h5::OpenFile(Dir("isa_b.h5"), false);
    EXPECT_GT(testing::ExpectSameDatasets(fa, fb), 16 * 20);
    const h5::Object job3 = h5::OpenGroup(h5::OpenGroup(fa, "jobs"), "job-000003");
    EXPECT_EQ(h5::ReadStringAttribute(h5::OpenGroup(job3, "evaluation"), "kernel_isa"), "avx2");
    EXPECT_EQ(h5::ReadDoubleDataset(h5::OpenGroup(job3, "evaluation"), "rate_u_mc").data[5],
              changed);
  }
  // Beyond rounding under another build, or any difference under the same build: refused.
  other_cpu("avx2_wrong", "avx2", 1e-6);
  other_cpu("same_build",
            h5::ReadStringAttribute(
                h5::OpenGroup(h5::OpenFile(Dir("reference") + "/jobs/job-000003.h5", false),
                              "evaluation"),
                "kernel_isa"),
            1e-14);
  for (const char* copy : {"avx2_wrong", "same_build"}) {
    const auto r = RunCli("campaign merge " + Dir("reference") + " " + Dir(copy) + " --out " +
                          Dir(std::string(copy) + ".h5"));
    EXPECT_EQ(r.exit_code, 2) << copy << ": " << r.err;
    EXPECT_NE(r.err.find("job 3 appears in"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(Dir(std::string(copy) + ".h5"))) << copy;
  }
}

TEST_F(CampaignCli, RefusesAnotherCampaignsDirectoryAndBrokenShards) {
  const std::string other = Dir("other.ini");
  std::ofstream(other) << testing::ReadWhole(Smoke()) << "\n[campaign]\nmax_iterations = 50\n";
  // [campaign] twice is fine for the parser only if keys differ; write a proper variant instead.
  std::string text = testing::ReadWhole(Smoke());
  text.replace(text.find("seed = 7"), 8, "seed = 8");
  text.replace(text.find("../scenarios/paper.ini"), 22, SourcePath("data/scenarios/paper.ini"));
  std::ofstream(other, std::ios::trunc) << text;
  auto r = RunCli("campaign run " + other + " --out " + Dir("reference") + " --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("different campaign"), std::string::npos) << r.err;
  ASSERT_EQ(
      RunCli("campaign run " + other + " --out " + Dir("other") + " --shard 1/8 --quiet").exit_code,
      0);
  r = RunCli("campaign merge " + Dir("reference") + " " + Dir("other") + " --out " +
             Dir("mixed.h5"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("different campaign"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(Dir("mixed.h5")));
  // A truncated job file is rejected with a clear message.
  fs::copy(Dir("reference"), Dir("truncated"), fs::copy_options::recursive);
  const fs::path job = fs::path(Dir("truncated")) / "jobs" / "job-000003.h5";
  fs::resize_file(job, fs::file_size(job) / 2);
  r = RunCli("campaign merge " + Dir("truncated") + " --out " + Dir("truncated.h5"));
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("job-000003.h5"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("truncated, corrupted or edited"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(Dir("truncated.h5")));
}

// A job file whose design was corrupted (a 10,000 km jump in its trajectory) or edited (100 W of
// source power) is refused by merge, naming the file, the constraint and the slot.
TEST_F(CampaignCli, MergeRefusesJobsWithInfeasibleDesigns) {
  struct Case {
    std::string name, dataset;
    size_t index;
    double value;
    std::string expected;
  };
  // Job 0 of the smoke campaign: T = 12 s, 24 slots; q_m is row-major, x of q[5] is element 10.
  for (const Case& c : {Case{"jump", "q_m", 10, 1e7, "mobility (1), |q[n] - q[n-1]| in slot 5"},
                        Case{"watts", "p_s_w", 2, 100.0, "source power (3) peak in slot 3"}}) {
    const std::string dir = Dir("infeasible_" + c.name);
    fs::copy(Dir("reference"), dir, fs::copy_options::recursive);
    const fs::path job = fs::path(dir) / "jobs" / "job-000000.h5";
    {
      const testing::ResealedEdit f(job.string());
      h5::DoubleArray a = h5::ReadDoubleDataset(f, c.dataset);
      a.data[c.index] = c.value;
      h5::DeleteLink(f, c.dataset);
      h5::WriteDataset(f, c.dataset, a.data, a.dims, "");
    }
    const auto r = RunCli("campaign merge " + dir + " --out " + dir + ".h5");
    EXPECT_EQ(r.exit_code, 3) << r.err;
    EXPECT_NE(r.err.find("job-000000.h5"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("infeasible design"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir + ".h5"));
  }
}

TEST_F(CampaignCli, DryRunValidatesEverythingAndDoesNoWork) {
  auto r = RunCli("campaign run " + SourcePath("data/campaigns/paper.ini") + " --dry-run --out " +
                  Dir("dry"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("= 56 jobs"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(Dir("dry")));
  const std::string bad = Dir("bad.ini");
  std::ofstream(bad) << "[scenario]\nh_m = 100\n[sweep]\nt_s = 60 35 80\n";
  r = RunCli("campaign run " + bad + " --dry-run");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("t_s = 35"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("'t_s'"), std::string::npos) << r.err;
}

TEST_F(CampaignCli, FailedJobsAreRecordedAndTheCampaignGoesOn) {
  std::string text = testing::ReadWhole(Smoke());
  text.replace(text.find("../scenarios/paper.ini"), 22, SourcePath("data/scenarios/paper.ini"));
  text.replace(text.find("flights = 1000"), 14, "flights = 1000\nmax_iterations = 1");
  const std::string path = Dir("capped.ini");
  std::ofstream(path) << text;
  const auto r = RunCli("campaign run " + path + " --out " + Dir("capped") + " --quiet");
  EXPECT_EQ(r.exit_code, 4) << r.err;
  EXPECT_NE(r.err.find("did not converge"), std::string::npos) << r.err;
  int files = 0;
  for (const auto& e : fs::directory_iterator(fs::path(Dir("capped")) / "jobs"))
    files += e.path().extension() == ".h5";
  EXPECT_EQ(files, 16);  // every job published, failed or not
}

TEST_F(CampaignCli, CompareReportsPairedGainsAndTheAudit) {
  const std::string csv = Dir("compare.csv");
  const auto r = RunCli("campaign compare " + Dir("reference.h5") + " --csv " + csv);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("P&T"), std::string::npos);
  EXPECT_NE(r.out.find("bound audit: 16 designs, 16 with the bound EE below the true ergodic EE"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("0 violating"), std::string::npos);
  const std::string table = testing::ReadWhole(csv);
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 1 + 2 * 3)
      << table;  // header + 2 points x 3
  // Every P&T row says which start won its plan and what its own starts reached.
  EXPECT_NE(table.find(",verdict,reference_winning_start,reference_own_over_best\n"),
            std::string::npos)
      << table;
  std::istringstream rows(table);
  std::string row;
  std::getline(rows, row);
  while (std::getline(rows, row)) {
    const std::string tail = row.substr(row.rfind(',', row.rfind(',') - 1) + 1);
    const std::string kind = tail.substr(0, tail.find(','));
    EXPECT_TRUE(kind == "own" || kind == "benchmark" || kind == "mixed") << row;
    const double ratio = std::stod(tail.substr(tail.find(',') + 1));
    EXPECT_GT(ratio, 0.0) << row;
    EXPECT_LE(ratio, 1.0) << row;
  }
  // The comparison is stored in the merged file too.
  const h5::Object f = h5::OpenFile(Dir("reference.h5"), false);
  EXPECT_EQ(h5::ReadStringDataset(h5::OpenGroup(f, "comparison"), "benchmark").size(), 6u);
}

// P&T-exact as a fifth algorithm: same design-file contract, and compare reports it against P&T
// with a paired gain that is not negative.
TEST_F(CampaignCli, ExactAlgorithmRunsInCampaignsAndIsComparedWithPowerAndTrajectory) {
  std::string text = testing::ReadWhole(Smoke());
  text.replace(text.find("../scenarios/paper.ini"), 22, SourcePath("data/scenarios/paper.ini"));
  text.replace(text.find("algorithms = P&T NJ/T NP/T P/BET"), 32, "algorithms = P&T P&T-exact");
  text.replace(text.find("replications = 2"), 16, "replications = 1");
  const std::string path = Dir("exact.ini");
  std::ofstream(path) << text;
  ASSERT_EQ(RunCli("campaign run " + path + " --out " + Dir("exact") + " --quiet").exit_code, 0);
  ASSERT_EQ(
      RunCli("campaign merge " + Dir("exact") + " --out " + Dir("exact.h5") + " --quiet").exit_code,
      0);
  const h5::Object f = h5::OpenFile(Dir("exact.h5"), false);
  const h5::Object c = h5::OpenGroup(f, "comparison");
  const auto refs = h5::ReadStringDataset(c, "reference"),
             benches = h5::ReadStringDataset(c, "benchmark");
  const auto diff = h5::ReadDoubleDataset(c, "diff_bits_per_j").data,
             ci = h5::ReadDoubleDataset(c, "diff_ci95").data;
  int rows = 0;
  for (size_t i = 0; i < refs.size(); ++i) {
    EXPECT_EQ(refs[i], "P&T-exact") << "P&T is compared with benchmarks only";
    EXPECT_EQ(benches[i], "P&T");
    EXPECT_GE(diff[i] + ci[i], 0.0) << "row " << i;
    ++rows;
  }
  EXPECT_EQ(rows, 2);
  const h5::Object job = h5::OpenGroup(h5::OpenGroup(f, "jobs"), "job-000001");
  EXPECT_EQ(h5::ReadStringAttribute(job, "algorithm"), "P&T-exact");
  EXPECT_GE(h5::ReadDoubleAttribute(job, "ee_exact_bits_per_j"),
            h5::ReadDoubleAttribute(h5::OpenGroup(h5::OpenGroup(f, "jobs"), "job-000000"),
                                    "ee_exact_bits_per_j"));
  // P&T-exact refined the P&T design of its point's P&T job, planned once: the design of
  // `uavsec plan` (which plans P&T itself) bit for bit.
  ASSERT_EQ(RunCli("plan --algorithm 'P&T-exact' --t_s 12 --q0_x_m 50 --q0_y_m -200 --qf_x_m 50 "
                   "--qf_y_m 200 --quiet --out " +
                   Dir("exact-alone.h5"))
                .exit_code,
            0);
  const h5::Object alone = h5::OpenFile(Dir("exact-alone.h5"), false);
  for (const char* name : {"q_m", "p_s_w", "p_u_w"}) {
    EXPECT_EQ(h5::ReadDoubleDataset(alone, name).data, h5::ReadDoubleDataset(job, name).data)
        << name;
  }
  // Resumed with the P&T jobs published and the P&T-exact ones not, P&T-exact starts from the
  // P&T read back from its job file: the same results.
  fs::copy(Dir("exact"), Dir("exact-resumed"), fs::copy_options::recursive);
  fs::remove(fs::path(Dir("exact-resumed")) / "jobs" / "job-000001.h5");
  fs::remove(fs::path(Dir("exact-resumed")) / "jobs" / "job-000003.h5");
  const auto resumed = RunCli("campaign run " + path + " --out " + Dir("exact-resumed"));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find("2 run, 2 already done"), std::string::npos) << resumed.err;
  ASSERT_EQ(RunCli("campaign merge " + Dir("exact-resumed") + " --out " + Dir("exact-resumed.h5") +
                   " --quiet")
                .exit_code,
            0);
  EXPECT_GT(testing::ExpectSameDatasets(f, h5::OpenFile(Dir("exact-resumed.h5"), false)), 4 * 20);
}

// Every row carries a verdict and the margin it was judged with, in the table, the CSV and the
// merged file; --equivalence-rel sets the margin and is range-checked.
TEST_F(CampaignCli, CompareGivesVerdictsWithTheEquivalenceMargin) {
  const std::string csv = Dir("verdicts.csv");
  const auto r =
      RunCli("campaign compare " + Dir("reference.h5") + " --equivalence-rel 0.5 --csv " + csv);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("m = 0.5 x EE bench"), std::string::npos) << r.out;
  const std::string table = testing::ReadWhole(csv);
  EXPECT_NE(table.find(",equivalence_rel,equivalence_margin_bits_per_j,verdict,"),
            std::string::npos);
  EXPECT_NE(table.find(",0.5,"), std::string::npos);
  const h5::Object g = h5::OpenGroup(h5::OpenFile(Dir("reference.h5"), false), "comparison");
  EXPECT_EQ(h5::ReadDoubleAttribute(g, "equivalence_rel"), 1e-3);  // merge uses the default
  const auto verdicts = h5::ReadStringDataset(g, "verdict");
  const auto methods = h5::ReadStringDataset(g, "diff_method");
  ASSERT_EQ(verdicts.size(), 6u);
  for (size_t i = 0; i < verdicts.size(); ++i) {
    EXPECT_TRUE(verdicts[i] == "better" || verdicts[i] == "worse" || verdicts[i] == "equivalent" ||
                verdicts[i] == "inconclusive")
        << verdicts[i];
    EXPECT_EQ(methods[i], "replications");  // the smoke campaign has 2 replications
  }
  for (const char* bad : {"-0.001", "1", "nan"}) {
    const auto e = RunCli("campaign compare " + Dir("reference.h5") + " --equivalence-rel " + bad);
    EXPECT_EQ(e.exit_code, 2) << bad;
    EXPECT_NE(e.err.find("--equivalence-rel"), std::string::npos) << e.err;
    EXPECT_NE(e.err.find("must be in [0, 1)"), std::string::npos) << e.err;
  }
}

// One batch per design (samples_per_slot = 2: one chunk): compare's CI of a design's EE is its
// evaluation's, Student t on samples per slot - 1 = 1 degree of freedom, t_{0.975, 1} =
// tan(0.475 pi) = 12.706 times the stderr (with the normal quantile it was 0.154 of that); so is
// merge's summary. Without batch means the difference's CI is Student t at the
// Welch-Satterthwaite dof of the two stderrs, in [1, 2], so t between t_{0.975, 2} and t_{0.975,
// 1}.
TEST(CompareCli, ADesignsCiAtOneBatchIsItsEvaluations) {
  const fs::path dir =
      fs::temp_directory_path() / ("uavsec_one_batch_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string ini = (dir / "one.ini").string(), run = (dir / "run").string();
  std::ofstream(ini) << "[campaign]\nname = one-batch\nscenario = "
                     << SourcePath("data/scenarios/paper.ini")
                     << "\nalgorithms = P&T NJ/T NP/T\nseed = 3\nsamples_per_slot = 2\n"
                        "flights = 0\n\n[scenario]\nq0_x_m = 50\nq0_y_m = -200\nqf_x_m = 50\n"
                        "qf_y_m = 200\n\n[sweep]\nt_s = 12\n";
  ASSERT_EQ(RunCli("campaign run " + ini + " --out " + run + " --quiet").exit_code, 0);
  ASSERT_EQ(RunCli("campaign merge " + run + " --out " + run + ".h5 --quiet").exit_code, 0);
  const h5::Object f = h5::OpenFile(run + ".h5", false);
  std::map<std::string, std::pair<double, double>> evaluated;  // algorithm: stderr, CI half-width
  const h5::Object jobs = h5::OpenGroup(f, "jobs");
  for (const std::string& name : h5::ListChildren(jobs)) {
    const h5::Object job = h5::OpenGroup(jobs, name), g = h5::OpenGroup(job, "evaluation");
    const double ee = h5::ReadDoubleAttribute(g, "ee_ergodic_bits_per_j");
    evaluated[h5::ReadStringAttribute(job, "algorithm")] = {
        h5::ReadDoubleAttribute(g, "ee_ergodic_stderr"),
        h5::ReadDoubleAttribute(g, "ee_ergodic_ci95_high") - ee};
  }
  const double t1 = std::tan(0.475 * std::numbers::pi), t2 = 4.3026527297494639;
  for (const auto& [algorithm, e] : evaluated) {
    EXPECT_NEAR(e.second, t1 * e.first, 1e-9 * e.second) << algorithm;
  }
  const h5::Object c = h5::OpenGroup(f, "comparison");
  const auto benchmarks = h5::ReadStringDataset(c, "benchmark");
  const auto methods = h5::ReadStringDataset(c, "diff_method");
  const auto column = [&](const char* name) { return h5::ReadDoubleDataset(c, name).data; };
  const auto ref_ci = column("ee_reference_ci95"), bench_ci = column("ee_benchmark_ci95");
  const auto diff_ci = column("diff_ci95"), dof = column("diff_dof");
  ASSERT_EQ(benchmarks.size(), 2u);
  for (size_t i = 0; i < benchmarks.size(); ++i) {
    const auto& [x_se, x_ci] = evaluated.at("P&T");
    const auto& [y_se, y_ci] = evaluated.at(benchmarks[i]);
    EXPECT_NEAR(ref_ci[i], x_ci, 1e-12 * x_ci) << benchmarks[i];
    EXPECT_NEAR(bench_ci[i], y_ci, 1e-12 * y_ci) << benchmarks[i];
    EXPECT_EQ(methods[i], "independent");
    EXPECT_GE(dof[i], 1.0);
    EXPECT_LE(dof[i], 2.0);
    EXPECT_GE(diff_ci[i], t2 * std::hypot(x_se, y_se) * (1 - 1e-12));
    EXPECT_LE(diff_ci[i], t1 * std::hypot(x_se, y_se) * (1 + 1e-12));
  }
  const h5::Object summary = h5::OpenGroup(f, "summary");
  const auto high = h5::ReadDoubleDataset(summary, "ee_ergodic_ci95_high_bits_per_j").data;
  const auto ee = h5::ReadDoubleDataset(summary, "ee_ergodic_bits_per_j").data;
  const auto se = h5::ReadDoubleDataset(summary, "ee_ergodic_stderr").data;
  for (size_t i = 0; i < ee.size(); ++i) EXPECT_NEAR(high[i] - ee[i], t1 * se[i], 1e-9 * se[i]);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace uavsec