// Drives `uavsec campaign` into the cases where a result could be wrong, lost, empty or
// half-written: outputs over inputs, two writers on one shard, foreign or damaged job files,
// damaged campaign directories, oversized sweeps and Slurm arrays that do not name the shard.
// Each either succeeds completely or refuses with its one documented exit code.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numeric>
#include <set>
#include <thread>

#include "support/h5_compare.h"
#include "support/resealed_edit.h"
#include "support/run_cli.h"
#include "uavsec/durable/temporary.h"
#include "uavsec/h5/hdf5_interface.h"
#include "uavsec/io/formats.h"

namespace uavsec {
namespace {

namespace fs = std::filesystem;
using testing::ReadWhole;
using testing::RunCli;
using testing::SourcePath;

// A started `uavsec` process, killed and reaped if the test ends before it does.
struct Child {
  pid_t pid = -1;
  ~Child() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }
  int Wait() {
    int status = 0;
    ::waitpid(pid, &status, 0);
    pid = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
};

class CampaignIntegrity : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new fs::path(fs::temp_directory_path() /
                         ("uavsec_integrity_cli_" + std::to_string(::getpid())));
    fs::remove_all(*root_);
    fs::create_directories(*root_);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete root_;
  }
  static std::string Dir(const std::string& name) { return (*root_ / name).string(); }

  // The smoke campaign with other algorithms, replications, samples, flight times and seed.
  static std::string Campaign(const std::string& name, const std::string& algorithms,
                              int replications, const std::string& samples_per_slot,
                              const std::string& t_s, int seed = 7) {
    std::string text = ReadWhole(SourcePath("data/campaigns/smoke.ini"));
    auto replace = [&](const std::string& from, const std::string& to) {
      ASSERT_NE(text.find(from), std::string::npos) << from;
      text.replace(text.find(from), from.size(), to);
    };
    replace("../scenarios/paper.ini", SourcePath("data/scenarios/paper.ini"));
    replace("algorithms = P&T NJ/T NP/T P/BET", "algorithms = " + algorithms);
    replace("replications = 2", "replications = " + std::to_string(replications));
    replace("samples_per_slot = 65536", "samples_per_slot = " + samples_per_slot);
    replace("t_s = 12 20", "t_s = " + t_s);
    replace("seed = 7", "seed = " + std::to_string(seed));
    const std::string path = Dir(name + ".ini");
    std::ofstream(path) << text;
    return path;
  }
  // Two jobs of a few milliseconds each.
  static std::string Tiny(int seed = 7) {
    return Campaign("tiny" + std::to_string(seed), "NJ/T P/BET", 1, "65536", "12", seed);
  }
  // Two points (T = 20 and 24 s), jobs of about a sixth of a second of sampling each (40-48 slots
  // x 1e6 samples) and two durable publications: long enough to stop a run while it holds its
  // shard. The sanitizers sample about 8x slower (no vector logarithms under instrumentation), so
  // an eighth of the samples keeps a job as long there.
  static std::string Slow(const std::string& algorithms, int replications) {
#if defined(__SANITIZE_ADDRESS__)
    const char* samples_per_slot = "125000";
#else
    const char* samples_per_slot = "1000000";
#endif
    return Campaign("slow", algorithms, replications, samples_per_slot, "20 24");
  }

  static pid_t Start(const std::vector<std::string>& args) { return testing::StartCli(args); }

  // Waits (10 s at most) until process `pid` holds the shard's lock, as it writes into the file.
  static bool WaitForLock(const std::string& dir, const std::string& lock_file, pid_t pid) {
    const std::string holder = "process " + std::to_string(pid) + " on ";
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (std::chrono::steady_clock::now() < deadline) {
      if (ReadWhole((fs::path(dir) / lock_file).string()).rfind(holder, 0) == 0) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return false;
  }

  static std::set<std::string> Temporaries(const std::string& dir) {
    std::set<std::string> out;
    for (const auto& e : fs::directory_iterator(fs::path(dir) / "jobs")) {
      if (e.path().extension() == ".partial") out.insert(e.path().filename().string());
    }
    return out;
  }

  // An edit of a job file of a finished campaign (in a copy of `dir` named after it), and what
  // `campaign run` (resuming) and `campaign merge` say when they refuse it.
  struct JobDamage {
    std::string name, run_says, merge_says;
    std::function<void(const fs::path& jobs)> apply;
  };
  // Each damage on its own copy of `dir` (the tiny campaign, Tiny()): resume and merge refuse it
  // with exit 3, and merge leaves no file.
  static void ExpectResumeAndMergeRefuse(const std::string& dir,
                                         const std::vector<JobDamage>& damages) {
    for (const JobDamage& d : damages) {
      const std::string copy = dir + "_" + d.name;
      fs::copy(dir, copy, fs::copy_options::recursive);
      d.apply(fs::path(copy) / "jobs");
      auto r = RunCli("campaign run " + Tiny() + " --out " + copy + " --quiet");
      EXPECT_EQ(r.exit_code, 3) << d.name << ": " << r.err;
      EXPECT_NE(r.err.find(d.run_says), std::string::npos) << d.name << ": " << r.err;
      EXPECT_NE(r.err.find("job-00000"), std::string::npos) << r.err;
      r = RunCli("campaign merge " + copy + " --out " + copy + ".h5");
      EXPECT_EQ(r.exit_code, 3) << d.name << ": " << r.err;
      EXPECT_NE(r.err.find(d.merge_says), std::string::npos) << d.name << ": " << r.err;
      EXPECT_FALSE(fs::exists(copy + ".h5")) << d.name;
    }
  }

  static fs::path* root_;
};
fs::path* CampaignIntegrity::root_ = nullptr;

TEST_F(CampaignIntegrity, OutputsNeverOverwriteInputs) {
  const std::string dir = Dir("run");
  // A reference and a benchmark, so that compare has a table to write.
  const std::string campaign = Campaign("pair", "P&T P/BET", 1, "65536", "12");
  ASSERT_EQ(RunCli("campaign run " + campaign + " --out " + dir + " --quiet").exit_code, 0);
  // A sibling whose name extends the directory's is outside it.
  ASSERT_EQ(RunCli("campaign merge " + dir + " --out " + dir + ".h5 --quiet").exit_code, 0);
  const std::string job = dir + "/jobs/job-000001.h5", identity = dir + "/campaign.txt";
  const std::string job_bytes = ReadWhole(job), identity_bytes = ReadWhole(identity);
  fs::create_directory_symlink(dir, Dir("link"));
  const std::string relative =
      fs::relative(fs::path(dir) / "jobs" / "job-000000.h5", fs::current_path()).string();
  for (const std::string& out :
       {job, identity, dir, dir + "/", dir + "/../run/jobs/new.h5", Dir("link") + "/merged.h5",
        Dir("link") + "/campaign.txt", relative}) {
    const auto r = RunCli("campaign merge " + dir + " --out " + out);
    EXPECT_EQ(r.exit_code, 2) << out << ": " << r.err;
    EXPECT_NE(r.err.find("--out '" + out + "'"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("the input '" + dir + "' and would overwrite it"), std::string::npos)
        << r.err;
  }
  EXPECT_EQ(ReadWhole(job), job_bytes);
  EXPECT_EQ(ReadWhole(identity), identity_bytes);
  EXPECT_EQ(Temporaries(dir), std::set<std::string>{});

  // compare: the CSV is never the merged file it reads, by name or through a symlink.
  const std::string merged = dir + ".h5", merged_bytes = ReadWhole(merged);
  fs::create_symlink(merged, Dir("merged_link.csv"));
  for (const std::string& csv : {merged, Dir("merged_link.csv"), Dir("link") + "/../run.h5"}) {
    const auto r = RunCli("campaign compare " + merged + " --csv " + csv);
    EXPECT_EQ(r.exit_code, 2) << csv << ": " << r.err;
    EXPECT_NE(r.err.find("--csv '" + csv + "' is the input '" + merged + "'"), std::string::npos)
        << r.err;
    EXPECT_EQ(r.out, "") << "nothing is printed before the refusal";
  }
  EXPECT_EQ(ReadWhole(merged), merged_bytes);
  EXPECT_EQ(RunCli("campaign compare " + merged + " --csv " + Dir("table.csv")).exit_code, 0);
}

TEST_F(CampaignIntegrity, SecondRunOfABusyShardIsRefusedAndNamesTheHolder) {
  // Two points: shard 2/2 owns point 1, which shard 1/1 holds too.
  const std::string campaign = Slow("P/BET", 1), dir = Dir("busy");
  Child first{Start({"campaign", "run", campaign, "--out", dir, "--quiet"})};
  ASSERT_TRUE(WaitForLock(dir, "shard-1-of-1.lock", first.pid));
  // Stopped, the first run still holds its lock (and perhaps a job in flight).
  ASSERT_EQ(::kill(first.pid, SIGSTOP), 0);
  ASSERT_EQ(::waitpid(first.pid, nullptr, WNOHANG), 0) << "the first run ended too soon";
  const std::set<std::string> in_flight = Temporaries(dir);
  const std::string holder = "process " + std::to_string(first.pid) + " on ";
  auto r = RunCli("campaign run " + campaign + " --out " + dir + " --quiet");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("shard 1/1 of '" + dir + "' is in use by " + holder), std::string::npos)
      << r.err;
  // Another sharding of the same jobs is refused too: shard 2/2 shares point 1 with shard 1/1.
  r = RunCli("campaign run " + campaign + " --out " + dir + " --shard 2/2 --quiet");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(
      r.err.find("shard 2/2 shares jobs with shard 1/1 of '" + dir + "', in use by " + holder),
      std::string::npos)
      << r.err;
  EXPECT_EQ(Temporaries(dir), in_flight) << "a refused run touched the first run's temporaries";
  // Killed, the first run leaves no lock behind: the next run resumes and completes.
  ::kill(first.pid, SIGKILL);
  first.Wait();
  r = RunCli("campaign run " + campaign + " --out " + dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const auto m = RunCli("campaign merge " + dir + " --out " + dir + ".h5");
  EXPECT_EQ(m.exit_code, 0) << m.err;
  EXPECT_NE(m.err.find("2 of 2 jobs merged, 0 missing"), std::string::npos) << m.err;
}

TEST_F(CampaignIntegrity, DifferentShardsRunAtTheSameTimeAndMergeToTheSingleRun) {
  // Four jobs: shard 1/2 runs point 0 (jobs 0 and 1), shard 2/2 point 1 (jobs 2 and 3).
  const std::string campaign = Slow("NJ/T P/BET", 1), dir = Dir("together");
  Child first{Start({"campaign", "run", campaign, "--out", dir, "--shard", "1/2", "--quiet"})};
  ASSERT_TRUE(WaitForLock(dir, "shard-1-of-2.lock", first.pid));
  ASSERT_EQ(::kill(first.pid, SIGSTOP), 0);
  ASSERT_EQ(::waitpid(first.pid, nullptr, WNOHANG), 0) << "shard 1/2 ended too soon";
  // Shard 2/2 runs to completion while shard 1/2 holds its lock in the same directory.
  const auto second = RunCli("campaign run " + campaign + " --out " + dir + " --shard 2/2 --quiet");
  EXPECT_EQ(second.exit_code, 0) << second.err;
  ASSERT_EQ(::kill(first.pid, SIGCONT), 0);
  EXPECT_EQ(first.Wait(), 0);
  ASSERT_EQ(RunCli("campaign run " + campaign + " --out " + Dir("alone") + " --quiet").exit_code,
            0);
  for (const std::string& d : {dir, Dir("alone")}) {
    const auto m = RunCli("campaign merge " + d + " --out " + d + ".h5 --quiet");
    ASSERT_EQ(m.exit_code, 0) << m.err;
  }
  const h5::Object a = h5::OpenFile(dir + ".h5", false), b = h5::OpenFile(Dir("alone.h5"), false);
  EXPECT_GT(testing::ExpectSameDatasets(a, b), 4 * 20);
}

TEST_F(CampaignIntegrity, ResumeRefusesForeignOrDamagedJobFiles) {
  const std::string dir = Dir("mine"), other = Dir("theirs");
  ASSERT_EQ(RunCli("campaign run " + Tiny() + " --out " + dir + " --quiet").exit_code, 0);
  ASSERT_EQ(RunCli("campaign run " + Tiny(8) + " --out " + other + " --quiet").exit_code, 0);
  ExpectResumeAndMergeRefuse(
      dir, {
               {"foreign", "belongs to another campaign", "belongs to another campaign",
                [&](const fs::path& jobs) {
                  fs::copy_file(fs::path(other) / "jobs" / "job-000001.h5", jobs / "job-000001.h5",
                                fs::copy_options::overwrite_existing);
                }},
               {"renamed", "is damaged (job_id 1", "is damaged: it holds job id 1",
                [](const fs::path& jobs) {
                  fs::rename(jobs / "job-000001.h5", jobs / "job-000000.h5");
                }},
               {"truncated", "is truncated or corrupted", "is truncated or corrupted",
                [](const fs::path& jobs) {
                  fs::resize_file(jobs / "job-000001.h5",
                                  fs::file_size(jobs / "job-000001.h5") / 2);
                }},
               // Edits through the HDF5 library keep every checksum valid; the contents must still
               // follow from the job's own design and samples.
               {"unevaluated", "status ok without its evaluation group",
                "status ok without its evaluation group",
                [](const fs::path& jobs) {
                  const testing::ResealedEdit f((jobs / "job-000001.h5").string());
                  h5::DeleteLink(f, "evaluation");
                }},
               {"edited", "ee_ergodic_bits_per_j does not follow from its per-slot rates",
                "ee_ergodic_bits_per_j does not follow from its per-slot rates",
                [](const fs::path& jobs) {
                  const testing::ResealedEdit f((jobs / "job-000001.h5").string());
                  const h5::Object g = h5::OpenGroup(f, "evaluation");
                  h5::WriteAttribute(g, "ee_ergodic_bits_per_j", 1e9);
                }},
               {"re-evaluated", "evaluated with another seed, stream or sample count",
                "evaluated with another seed, stream or sample count",
                [](const fs::path& jobs) {
                  const auto r = RunCli("evaluate " + (jobs / "job-000001.h5").string() +
                                        " --samples-per-slot 2000 --stream 0 --seed 7 --quiet");
                  ASSERT_EQ(r.exit_code, 0) << r.err;
                }},
           });
}

// Job files edited through HDF5 (uavsec's interface or h5py: checksums intact) in ways the
// checks of ResumeRefusesForeignOrDamagedJobFiles did not see: format versions outside 1 to 3,
// an evaluation again with another seed (stream and sample count the campaign's), per-slot
// rates cut to 4 slots with the EE made to follow from them (EE = B dt sum of the secrecy
// rates / E), an ok job without its design, a design whose values are in another file.
TEST_F(CampaignIntegrity, JobFilesEditedThroughHdf5AreRefusedByResumeAndMerge) {
  const std::string dir = Dir("edited");
  ASSERT_EQ(RunCli("campaign run " + Tiny() + " --out " + dir + " --quiet").exit_code, 0);
  const auto job = [](const fs::path& jobs) { return (jobs / "job-000001.h5").string(); };
  const auto version = [&](const std::string& group, std::int64_t v) {
    return [=](const fs::path& jobs) {
      const testing::ResealedEdit f(job(jobs));
      h5::WriteAttribute(h5::OpenObject(f, group), "format_version", v);
    };
  };
  std::vector<JobDamage> damages;
  for (std::int64_t v : {-1, 0, 99}) {
    const std::string says = "job-000001.h5' has format version " + std::to_string(v) +
                             "; this uavsec reads versions 1 to 3";
    damages.push_back({"version" + std::to_string(v), says, says, version(".", v)});
  }
  const std::string evaluation_says =
      "job-000001.h5/evaluation' has format version 99; this uavsec reads versions 1 to 3";
  damages.push_back({"evaluation99", evaluation_says, evaluation_says, version("evaluation", 99)});
  damages.push_back(
      {"reseeded", "evaluated with another seed, stream or sample count",
       "evaluated with another seed, stream or sample count", [&](const fs::path& jobs) {
         const auto r = RunCli("evaluate " + job(jobs) +
                               " --samples-per-slot 65536 --stream 0 --seed 8 --quiet");
         ASSERT_EQ(r.exit_code, 0) << r.err;
       }});
  damages.push_back({"shortened", "does not have the shape of", "does not have the shape of",
                     [&](const fs::path& jobs) {
                       const testing::ResealedEdit f(job(jobs));
                       const h5::Object g = h5::OpenGroup(f, "evaluation");
                       std::vector<double> secrecy;
                       for (const char* name : {"rate_u_mc", "rate_e_mc", "secrecy_ergodic_mc"}) {
                         std::vector<double> v = h5::ReadDoubleDataset(g, name).data;
                         v.resize(4);
                         h5::WriteDataset(g, name, v, {4}, "bit/s/Hz");
                         secrecy = v;  // the last: secrecy_ergodic_mc
                       }
                       const double bits = h5::ReadDoubleAttribute(f, "bandwidth_hz") *
                                           h5::ReadDoubleAttribute(f, "dt_s") *
                                           std::accumulate(secrecy.begin(), secrecy.end(), 0.0);
                       h5::WriteAttribute(g, "ee_ergodic_bits_per_j",
                                          bits / h5::ReadDoubleAttribute(f, "energy_j_total"));
                     }});
  damages.push_back({"designless", "status ok or an evaluation without its design",
                     "status ok or an evaluation without its design", [&](const fs::path& jobs) {
                       const testing::ResealedEdit f(job(jobs));
                       for (const char* name : {"q_m", "p_s_w", "p_u_w"}) h5::DeleteLink(f, name);
                     }});
  damages.push_back(
      {"external", "keeps its values in another file (external storage)",
       "keeps its values in another file (external storage)", [&](const fs::path& jobs) {
         const std::string raw = (jobs / "q.raw").string();
         const auto r =
             testing::RunH5py({"f = h5py.File('" + job(jobs) + "', 'r+')", "q = f['q_m'][...]",
                               "del f['q_m']", "q.tofile('" + raw + "')",
                               "f.create_dataset('q_m', shape=q.shape, dtype='<f8', external=[('" +
                                   raw + "', 0, q.nbytes)])",
                               "f.close()"});
         ASSERT_EQ(r.exit_code, 0) << r.err;
       }});
  ExpectResumeAndMergeRefuse(dir, damages);
}

// compare reads a merged file's jobs as merge reads job files (CheckCampaignJob): an edit
// through HDF5 (checksums intact) that merge would refuse in a job file is refused in the merged
// file too, exit 3 with nothing written: an EE scaled by 1.5, another seed, format versions
// outside 1 to 3, an ok job without its design, a hash that is not the identity's.
TEST_F(CampaignIntegrity, CompareChecksTheJobsOfAMergedFileAsMergeDoes) {
  const std::string dir = Dir("compared"), merged = dir + ".h5";
  const std::string campaign = Campaign("compared", "P&T P/BET", 1, "65536", "12");
  ASSERT_EQ(RunCli("campaign run " + campaign + " --out " + dir + " --quiet").exit_code, 0);
  ASSERT_EQ(RunCli("campaign merge " + dir + " --out " + merged + " --quiet").exit_code, 0);
  const std::string csv = Dir("compared.csv");
  ASSERT_EQ(RunCli("campaign compare " + merged + " --csv " + csv).exit_code, 0);
  ASSERT_TRUE(fs::remove(csv));
  const auto at = [](const h5::Object& f, const std::string& group) {
    return h5::OpenObject(f, group);
  };
  const std::vector<std::pair<std::string, std::function<void(const h5::Object&)>>> edits = {
      {"evaluation/ee_ergodic_bits_per_j does not follow from its per-slot rates",
       [&](const h5::Object& f) {
         const h5::Object g = at(f, "jobs/job-000000/evaluation");
         h5::WriteAttribute(g, "ee_ergodic_bits_per_j",
                            1.5 * h5::ReadDoubleAttribute(g, "ee_ergodic_bits_per_j"));
       }},
      {"was evaluated with another seed, stream or sample count",
       [&](const h5::Object& f) {
         h5::WriteAttribute(at(f, "jobs/job-000001/evaluation"), "seed", std::uint64_t{8});
       }},
      {"jobs/job-000001' has format version 99; this uavsec reads versions 1 to 3",
       [&](const h5::Object& f) {
         h5::WriteAttribute(at(f, "jobs/job-000001"), "format_version", std::int64_t{99});
       }},
      {"jobs/job-000000/evaluation' has format version 0; this uavsec reads versions 1 to 3",
       [&](const h5::Object& f) {
         h5::WriteAttribute(at(f, "jobs/job-000000/evaluation"), "format_version", std::int64_t{0});
       }},
      {"status ok or an evaluation without its design (q_m)",
       [&](const h5::Object& f) {
         for (const char* name : {"q_m", "p_s_w", "p_u_w"}) {
           h5::DeleteLink(at(f, "jobs/job-000000"), name);
         }
       }},
      {"its campaign_hash or sweep_keys are not those of its campaign_identity",
       [&](const h5::Object& f) { h5::WriteAttribute(f, "campaign_hash", std::string("0")); }},
  };
  for (const auto& [says, edit] : edits) {
    const std::string edited = Dir("compared_edited.h5");
    fs::copy_file(merged, edited, fs::copy_options::overwrite_existing);
    edit(testing::ResealedEdit(edited));
    const auto r = RunCli("campaign compare " + edited + " --csv " + csv);
    EXPECT_EQ(r.exit_code, 3) << says << ": " << r.err;
    EXPECT_NE(r.err.find(says), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.out, "");
    EXPECT_FALSE(fs::exists(csv)) << says;
  }
}

TEST_F(CampaignIntegrity, TemporariesOfLiveProcessesAreKept) {
  const std::string dir = Dir("temps");
  ASSERT_EQ(RunCli("campaign run " + Tiny() + " --out " + dir + " --quiet").exit_code, 0);
  fs::remove(fs::path(dir) / "jobs" / "job-000000.h5");
  // Job 0's temporaries: one of a live process (this test), one of a dead one.
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ::waitpid(dead, nullptr, 0);
  const fs::path jobs = fs::path(dir) / "jobs";
  // TempPath's names: <output>.<host tag>-<pid>-<n>.partial. Another host's pid says nothing
  // about whether its writer lives, so that temporary stays too.
  const std::string here = "job-000000.h5." + durable::HostTag() + "-";
  const fs::path live_temp = jobs / (here + std::to_string(::getpid()) + "-1.partial");
  const fs::path dead_temp = jobs / (here + std::to_string(dead) + "-2.partial");
  const std::string other_host = durable::HostTag() == "00000000" ? "00000001" : "00000000";
  const fs::path remote_temp =
      jobs / ("job-000000.h5." + other_host + "-" + std::to_string(dead) + "-3.partial");
  std::ofstream(live_temp) << "in flight";
  std::ofstream(dead_temp) << "abandoned";
  std::ofstream(remote_temp) << "elsewhere";
  const auto r = RunCli("campaign run " + Tiny() + " --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("1 run, 1 already done (1 temporaries discarded)"), std::string::npos)
      << r.err;
  EXPECT_TRUE(fs::exists(live_temp));
  EXPECT_EQ(ReadWhole(live_temp.string()), "in flight");
  EXPECT_FALSE(fs::exists(dead_temp));
  EXPECT_TRUE(fs::exists(remote_temp));
  EXPECT_NO_THROW(h5::OpenFile((jobs / "job-000000.h5").string(), false));
}

TEST_F(CampaignIntegrity, DamagedCampaignDirectoriesAreFileErrors) {
  const std::string dir = Dir("whole");
  ASSERT_EQ(RunCli("campaign run " + Tiny() + " --out " + dir + " --quiet").exit_code, 0);
  const std::string text = ReadWhole(dir + "/campaign.txt");
  auto edited = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    EXPECT_NE(t.find(from), std::string::npos) << from;
    if (t.find(from) != std::string::npos) t.replace(t.find(from), from.size(), to);
    return t;
  };
  struct Damage {
    std::string name, identity, says;
    bool run_too;
  };
  const std::vector<Damage> damages = {
      {"empty", "", "campaign.txt' is damaged or edited: it has no 'hash = ' line", true},
      {"edited", edited("# sweep t_s 12", "# sweep t_s 13"), "is not that of its text", true},
      {"n_jobs", edited("n_jobs = 2", "n_jobs = 99999999999"),
       "n_jobs = 99999999999, its text gives 2", true},
      {"garbage", "\x01\x02 binary\n", "line '\\x01\\x02 binary' is not KEY = VALUE", true},
      {"no_jobs", text, "has no jobs/ directory", false},
  };
  for (const Damage& d : damages) {
    const std::string copy = Dir("whole_" + d.name);
    fs::copy(dir, copy, fs::copy_options::recursive);
    std::ofstream(copy + "/campaign.txt", std::ios::trunc) << d.identity;
    if (d.name == "no_jobs") fs::remove_all(copy + "/jobs");
    auto r = RunCli("campaign merge " + copy + " --out " + copy + ".h5");
    EXPECT_EQ(r.exit_code, 3) << d.name << ": " << r.err;
    EXPECT_NE(r.err.find(d.says), std::string::npos) << d.name << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(copy + ".h5"));
    if (!d.run_too) continue;
    r = RunCli("campaign run " + Tiny() + " --out " + copy + " --quiet");
    EXPECT_EQ(r.exit_code, 3) << d.name << ": " << r.err;
    EXPECT_NE(r.err.find(d.says), std::string::npos) << d.name << ": " << r.err;
  }
  // No campaign.txt at all.
  fs::create_directories(Dir("bare/jobs"));
  const auto r = RunCli("campaign merge " + Dir("bare") + " --out " + Dir("bare.h5"));
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("is not a campaign directory (no campaign.txt)"), std::string::npos)
      << r.err;
}

TEST_F(CampaignIntegrity, SweepsBeyondTheJobLimitAreInputErrors) {
  // 15^8 = 2.6e9 points, above 2^31: refused before any job list is sized by it.
  std::string text = "[sweep]\n", values;
  for (int v = 0; v < 15; ++v) values.append(" ").append(std::to_string(100 + v));
  for (const char* key :
       {"t_s", "h_m", "v_max_mps", "bandwidth_hz", "p0_w", "pi_w", "u_tip_mps", "v0_mps"}) {
    text.append(key).append(" =").append(values).append("\n");
  }
  const std::string path = Dir("huge.ini");
  std::ofstream(path) << text;
  for (const std::string& mode : {std::string(" --dry-run"), " --out " + Dir("huge")}) {
    const auto r = RunCli("campaign run " + path + mode);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("15 t_s values x 15 h_m values"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("is more than 1000000 jobs"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(Dir("huge")));
}

TEST_F(CampaignIntegrity, SlurmArraysMustNameTheShard) {
  const std::string smoke = SourcePath("data/campaigns/smoke.ini");
  // --array=1-5:2, task 3: shard 2/3 of the 2 points is point 1, jobs 8-15.
  ::setenv("SLURM_ARRAY_TASK_ID", "3", 1);
  ::setenv("SLURM_ARRAY_TASK_MIN", "1", 1);
  ::setenv("SLURM_ARRAY_TASK_MAX", "5", 1);
  ::setenv("SLURM_ARRAY_TASK_STEP", "2", 1);
  ::setenv("SLURM_ARRAY_TASK_COUNT", "3", 1);
  auto r = RunCli("campaign run " + smoke + " --dry-run");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("shard 2/3 runs 8 of them"), std::string::npos) << r.out;
  // Without COUNT every task would run every job.
  ::unsetenv("SLURM_ARRAY_TASK_COUNT");
  r = RunCli("campaign run " + smoke + " --dry-run");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("SLURM_ARRAY_TASK_ID = 3 is set but SLURM_ARRAY_TASK_COUNT is not"),
            std::string::npos)
      << r.err;
  // --shard overrides the environment.
  r = RunCli("campaign run " + smoke + " --dry-run --shard 1/1");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("shard 1/1 runs 16 of them"), std::string::npos) << r.out;
  for (const char* name : {"SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_MIN", "SLURM_ARRAY_TASK_MAX",
                           "SLURM_ARRAY_TASK_STEP"}) {
    ::unsetenv(name);
  }
}

// Issue 25 (hostile review): edits through HDF5 (checksums intact) that resume and merge used to
// trust, each on its own copy of the tiny campaign (job 0 NJ/T, job 1 P/BET, one point T = 12 s).
class CampaignEdits : public CampaignIntegrity {
 protected:
  static std::string Finished(const std::string& name) {
    const std::string dir = Dir(name);
    EXPECT_EQ(RunCli("campaign run " + Tiny() + " --out " + dir + " --quiet").exit_code, 0);
    return dir;
  }
  static std::string Job(const fs::path& jobs, int id) {
    return (jobs / ("job-00000" + std::to_string(id) + ".h5")).string();
  }
  // A job's attribute `name` (of its root, or of `group`) set to `value`.
  template <typename T>
  static std::function<void(const fs::path&)> Set(int id, const std::string& group,
                                                  const std::string& name, T value) {
    return [=](const fs::path& jobs) {
      const testing::ResealedEdit f(Job(jobs, id));
      h5::WriteAttribute(h5::OpenObject(f, group), name, value);
    };
  }
  // h5py statements on job `id` opened as `f`.
  static std::function<void(const fs::path&)> H5py(int id, const std::vector<std::string>& lines) {
    return [=](const fs::path& jobs) {
      std::vector<std::string> program{"f = h5py.File('" + Job(jobs, id) + "', 'r+')"};
      program.insert(program.end(), lines.begin(), lines.end());
      program.push_back("seal.seal(f)");  // what the seal alone would refuse is tested elsewhere
      program.push_back("f.close()");
      const auto r = testing::RunH5py(program);
      ASSERT_EQ(r.exit_code, 0) << r.err;
    };
  }
  static JobDamage Damage(const std::string& name, const std::string& says,
                          std::function<void(const fs::path&)> apply) {
    return {name, says, says, std::move(apply)};
  }
};

// Finding 1: the job list (campaign.txt: algorithms fastest, then replications, points, the
// sweep values) says what job N is; a job whose own algorithm, point, replication or swept value
// differs was relabelled. Also status, and compare on a merged file.
TEST_F(CampaignEdits, JobAttributesMustBeThoseOfItsJobId) {
  const std::string dir = Finished("relabelled");
  const auto swap = [](const fs::path& jobs) {
    Set(0, ".", "algorithm", std::string("P/BET"))(jobs);
    Set(1, ".", "algorithm", std::string("NJ/T"))(jobs);
  };
  ExpectResumeAndMergeRefuse(
      dir, {Damage("swapped",
                   "its algorithm is 'P/BET', job 0 of the campaign's job list has 'NJ/T'", swap),
            Damage("point", "its point is 1, job 1 of the campaign's job list has 0",
                   Set(1, ".", "point", std::int64_t{1})),
            Damage("replication", "its replication is 3, job 1 of the campaign's job list has 0",
                   Set(1, ".", "replication", std::int64_t{3})),
            Damage("swept", "its t_s is 20, job 1 of the campaign's job list has 12",
                   Set(1, ".", "t_s", 20.0))});
  const std::string copy = dir + "_status";
  fs::copy(dir, copy, fs::copy_options::recursive);
  swap(fs::path(copy) / "jobs");
  const auto r = RunCli("campaign status " + copy);
  EXPECT_NE(r.out.find("2 damaged"), std::string::npos) << r.out << r.err;
  const std::string merged = dir + ".h5";
  ASSERT_EQ(RunCli("campaign merge " + dir + " --out " + merged + " --quiet").exit_code, 0);
  {
    const testing::ResealedEdit f(merged);
    h5::WriteAttribute(h5::OpenObject(f, "jobs/job-000001"), "algorithm", std::string("NJ/T"));
  }
  const auto c = RunCli("campaign compare " + merged);
  EXPECT_EQ(c.exit_code, 3) << c.err;
  EXPECT_NE(c.err.find("its algorithm is 'NJ/T', job 1 of the campaign's job list has 'P/BET'"),
            std::string::npos)
      << c.err;
}

// Finding 2: the EE's stderr and CI follow from the per-slot stderrs (delta method: B dt
// sqrt(sum over positive slots of hypot(stderr_u, stderr_e)^2) / E), a fixed count draws
// samples_per_slot in every slot, and 65536 samples are one batch of 65536.
TEST_F(CampaignEdits, EditedStatisticsAreRefused) {
  ExpectResumeAndMergeRefuse(
      Finished("statistics"),
      {Damage("stderr",
              "evaluation/ee_ergodic_stderr does not follow from its per-slot standard errors",
              Set(1, "evaluation", "ee_ergodic_stderr", 1e-6)),
       Damage("ci", "evaluation/ee_ergodic_ci95_low and _high are not its EE",
              Set(1, "evaluation", "ee_ergodic_ci95_low", 0.0)),
       Damage("samples", "evaluation/samples is not samples_per_slot = 65536 in every slot",
              H5py(1, {"s = f['evaluation/samples'][...]", "s[0] = 1",
                       "f['evaluation/samples'][...] = s"})),
       Damage("batches", "evaluation/batch_samples is not the batch layout of 65536",
              H5py(1, {"b = f['evaluation/batch_samples'][...]", "b[0] = 65535",
                       "f['evaluation/batch_samples'][...] = b"}))});
}

// Finding 3: min_z_u is the smallest z_u of the random slots, slots_violating and bound_holds
// follow from the z scores.
TEST_F(CampaignEdits, AuditSummariesMustFollowFromTheZScores) {
  ExpectResumeAndMergeRefuse(
      Finished("audit"),
      {Damage("min_z", "evaluation/min_z_u is not the smallest z_u of its random slots",
              H5py(1, {"f['evaluation'].attrs['min_z_u'] = np.float64(-99)"})),
       Damage("bound_holds", "evaluation/bound_holds is not whether slots_violating is 0",
              Set(1, "evaluation", "bound_holds", std::int64_t{0})),
       Damage("violating", "evaluation/slots_violating does not follow from its z scores",
              Set(1, "evaluation", "slots_violating", std::int64_t{2}))});
}

// Finding 4: a job evaluated again by hand with its own seed, stream and sample count but
// another precision or flight count is not the campaign's evaluation.
TEST_F(CampaignEdits, ReEvaluationWithOtherSettingsIsRefused) {
  const auto again = [](const std::string& flags) {
    return [=](const fs::path& jobs) {
      const std::uint64_t seed = h5::ReadUint64Attribute(
          h5::OpenGroup(h5::OpenFile(Job(jobs, 1), false), "evaluation"), "seed");
      const auto r = RunCli("evaluate " + Job(jobs, 1) + " --seed " + std::to_string(seed) +
                            " --stream 0 --samples-per-slot 65536 --quiet " + flags);
      ASSERT_EQ(r.exit_code, 0) << r.err;
    };
  };
  ExpectResumeAndMergeRefuse(
      Finished("reevaluated"),
      {Damage("float", "evaluation/precision is float, the campaign's double",
              again("--precision float")),
       Damage("flights", "evaluation/flights_requested is 7, the campaign's",
              again("--flights 7"))});
}

// Finding 5: info --check runs the readers' content checks on job and merged files, a job's
// format is the job format, and a design's enumerated attributes hold known values.
TEST_F(CampaignEdits, InfoCheckRunsTheReadersChecks) {
  const std::string dir = Finished("info");
  const fs::path jobs = fs::path(dir) / "jobs";
  const auto check = [](const std::string& path, const std::string& says) {
    const auto r = RunCli("info " + path + " --check");
    EXPECT_EQ(r.exit_code, 3) << says << ": " << r.out << r.err;
    EXPECT_NE(r.err.find(says), std::string::npos) << r.err;
  };
  const std::string scaled = Dir("info_scaled.h5"), relabelled = Dir("info_design.h5");
  fs::copy_file(Job(jobs, 1), scaled);
  {
    const testing::ResealedEdit f(scaled);
    const h5::Object g = h5::OpenGroup(f, "evaluation");
    h5::WriteAttribute(g, "ee_ergodic_bits_per_j",
                       1.5 * h5::ReadDoubleAttribute(g, "ee_ergodic_bits_per_j"));
  }
  check(scaled, "evaluation/ee_ergodic_bits_per_j does not follow from its per-slot rates");
  fs::copy_file(Job(jobs, 1), relabelled);
  h5::WriteAttribute(testing::ResealedEdit(relabelled), "format", std::string("uavsec-design"));
  check(relabelled, "info_design.h5");  // a job's attributes beside the design format's
  const std::string merged = dir + ".h5";
  ASSERT_EQ(RunCli("campaign merge " + dir + " --out " + merged + " --quiet").exit_code, 0);
  {
    const testing::ResealedEdit f(merged);
    h5::WriteAttribute(h5::OpenObject(f, "jobs/job-000000/evaluation"), "min_z_e", -99.0);
  }
  check(merged, "evaluation/min_z_e is not the smallest z_e of its random slots");
  // Merge and resume refuse a job file whose format is the design format.
  ExpectResumeAndMergeRefuse(dir,
                             {Damage("format", "its format is 'uavsec-design', not 'uavsec-job'",
                                     Set(1, ".", "format", std::string("uavsec-design")))});
  const std::vector<std::pair<std::string, std::function<void(const h5::Object&)>>> designs = {
      {"its algorithm 'Foo\nBar' is not a registered algorithm",
       [](const h5::Object& f) { h5::WriteAttribute(f, "algorithm", std::string("Foo\nBar")); }},
      {"its converged is 7, not 0 or 1",
       [](const h5::Object& f) { h5::WriteAttribute(f, "converged", std::int64_t{7}); }},
      {"its termination 'bogus' is not a termination name",
       [](const h5::Object& f) { h5::WriteAttribute(f, "termination", std::string("bogus")); }},
  };
  for (const auto& [says, edit] : designs) {
    const std::string design = Dir("info_edited_design.h5");
    fs::copy_file(SourcePath("tests/data/design_0.3.0.h5"), design,
                  fs::copy_options::overwrite_existing);
    {
      const testing::ResealedEdit f(design);
      // A version 2 file is read, not checked against the tables: held as one of this version.
      h5::WriteAttribute(f, "format_version", format::kDeclaredFormatVersion);
      edit(f);
    }
    const auto r = RunCli("info " + design + " --check");
    EXPECT_EQ(r.exit_code, 3) << says << ": " << r.out << r.err;
    EXPECT_NE(r.err.find(says.substr(0, 10)), std::string::npos) << r.err;
  }
}

}  // namespace
}  // namespace uavsec
