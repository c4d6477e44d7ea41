#include "uavsec/campaign/campaign.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <utility>
#include <vector>

#include "support/run_cli.h"
#include "uavsec/campaign/runner.h"
#include "uavsec/error.h"
#include "uavsec/h5/library.h"
#include "uavsec/version.h"

namespace uavsec {
namespace {

namespace fs = std::filesystem;

std::string WriteCampaign(const std::string& name, const std::string& text) {
  const fs::path path = fs::temp_directory_path() /
                        ("uavsec_campaign_" + std::to_string(::getpid()) + "_" + name + ".ini");
  std::ofstream(path) << text;
  return path.string();
}

TEST(Campaign, SmokeFileResolvesToItsDocumentedJobList) {
  const Campaign c = ReadCampaignFile(testing::SourcePath("data/campaigns/smoke.ini"));
  EXPECT_EQ(c.name, "smoke");
  EXPECT_EQ(c.NumPoints(), 2);
  EXPECT_EQ(c.NumJobs(), 16);
  const std::vector<Job> jobs = MakeJobs(c);
  ASSERT_EQ(jobs.size(), 16u);
  // Order: points (t_s = 12, 20), then replications, then algorithms in file order.
  EXPECT_EQ(jobs[0].sweep[0], 12.0);
  EXPECT_EQ(jobs[0].design, DesignSource(Algorithm::kPowerAndTrajectory));
  EXPECT_EQ(jobs[3].design, DesignSource(Algorithm::kPowerBestEffort));
  EXPECT_EQ(jobs[4].replication, 1);
  EXPECT_EQ(jobs[8].sweep[0], 20.0);
  EXPECT_EQ(jobs[8].point, 1);
  for (const Job& j : jobs) {
    EXPECT_EQ(j.values.at("q0_y_m"), -200.0);  // [scenario] override
    EXPECT_EQ(j.seed, ReplicationSeed(7, j.replication));
  }
  EXPECT_NE(jobs[0].seed, jobs[4].seed);
}

TEST(Campaign, LastSweepKeyVariesFastest) {
  const Campaign c = ReadCampaignFile(testing::SourcePath("data/campaigns/paper.ini"));
  EXPECT_EQ(c.NumJobs(), 56);
  const std::vector<Job> jobs = MakeJobs(c);
  EXPECT_EQ(jobs[0].values.at("sigma_rsi2_dbm"), -80.0);
  EXPECT_EQ(jobs[0].values.at("t_s"), 40.0);
  EXPECT_EQ(jobs[4].values.at("t_s"), 60.0);
  EXPECT_EQ(jobs[28].values.at("sigma_rsi2_dbm"), -70.0);
}

TEST(Campaign, HashNamesTheResultsNotThePaths) {
  const Campaign a = ReadCampaignFile(testing::SourcePath("data/campaigns/smoke.ini"));
  const std::string text = testing::ReadWhole(testing::SourcePath("data/campaigns/smoke.ini"));
  // The same campaign with an absolute scenario path and different comments: same hash.
  std::string moved = text;
  moved.replace(moved.find("../scenarios/paper.ini"), 22,
                testing::SourcePath("data/scenarios/paper.ini"));
  EXPECT_EQ(ReadCampaignFile(WriteCampaign("moved", "# moved\n" + moved)).Hash(), a.Hash());
  std::string other = moved;
  other.replace(other.find("seed = 7"), 8, "seed = 8");
  EXPECT_NE(ReadCampaignFile(WriteCampaign("other", other)).Hash(), a.Hash());
  // kernel_isa = auto may run differently on each machine of a split campaign: not in the hash;
  // a pinned instruction set is.
  std::string isa_auto = moved, isa_baseline = moved;
  isa_auto.replace(isa_auto.find("[campaign]\n"), 11, "[campaign]\nkernel_isa = auto\n");
  isa_baseline.replace(isa_baseline.find("[campaign]\n"), 11,
                       "[campaign]\nkernel_isa = baseline\n");
  const Campaign with_auto = ReadCampaignFile(WriteCampaign("isa_auto", isa_auto));
  const Campaign pinned = ReadCampaignFile(WriteCampaign("isa_baseline", isa_baseline));
  EXPECT_EQ(with_auto.Hash(), a.Hash());
  EXPECT_EQ(with_auto.evaluation.isa, BestIsa());
  EXPECT_NE(pinned.Hash(), a.Hash());
  EXPECT_EQ(pinned.evaluation.isa, Isa::kBaseline);
}

// eve_radius_m = 0 (like every extension key at its default) leaves the campaign's identity;
// a radius changes it.
TEST(Campaign, AnEavesdropperRadiusOfZeroKeepsTheHash) {
  const Campaign a = ReadCampaignFile(testing::SourcePath("data/campaigns/smoke.ini"));
  std::string text = testing::ReadWhole(testing::SourcePath("data/campaigns/smoke.ini"));
  text.replace(text.find("../scenarios/paper.ini"), 22,
               testing::SourcePath("data/scenarios/paper.ini"));
  std::string zero = text, radius = text;
  zero.replace(zero.find("[scenario]\n"), 11, "[scenario]\neve_radius_m = 0\n");
  radius.replace(radius.find("[scenario]\n"), 11, "[scenario]\neve_radius_m = 25\n");
  EXPECT_EQ(ReadCampaignFile(WriteCampaign("radius0", zero)).Hash(), a.Hash());
  EXPECT_NE(ReadCampaignFile(WriteCampaign("radius25", radius)).Hash(), a.Hash());
}

// Points that differ only in eve_radius_m (what is planned, not how a design is evaluated) share
// the stream of the point with its first value, so that robust and nominal designs pair; every
// other sweep key still gives each point its own stream, and a campaign without a planning-only
// sweep keeps stream = scenario point.
TEST(Campaign, PointsThatDifferOnlyInWhatIsPlannedShareTheirStream) {
  const std::string text =
      "[campaign]\nname = streams\nscenario = " + testing::SourcePath("data/scenarios/paper.ini") +
      "\nalgorithms = NP/T\n[sweep]\nt_s = 40 60 80\neve_radius_m = 10 0 "
      "25\nsigma_rsi2_dbm = -80 -70\n";
  const std::vector<Job> jobs = MakeJobs(ReadCampaignFile(WriteCampaign("streams", text)));
  ASSERT_EQ(jobs.size(), 18u);
  std::map<std::pair<double, double>, std::set<int>> streams;  // (t_s, LIL) -> streams
  for (const Job& j : jobs) {
    streams[{j.values.at("t_s"), j.values.at("sigma_rsi2_dbm")}].insert(j.stream);
    if (j.values.at("eve_radius_m") == 10.0) {
      EXPECT_EQ(j.stream, j.scenario_point);
    }
  }
  ASSERT_EQ(streams.size(), 6u);
  std::set<int> distinct;
  for (const auto& [point, s] : streams) {
    EXPECT_EQ(s.size(), 1u) << point.first << " s, " << point.second << " dBm";
    distinct.insert(*s.begin());
  }
  EXPECT_EQ(distinct.size(), 6u);
  for (const Job& j : MakeJobs(ReadCampaignFile(testing::SourcePath("data/campaigns/paper.ini")))) {
    EXPECT_EQ(j.stream, j.scenario_point);
  }
}

// The campaign hash is the identity of a campaign directory (campaign.txt): `campaign run`
// resumes a directory only when the file's hash is the one it recorded, so any change of the
// canonical text orphans every existing run. These are the hashes of the shipped campaigns as main
// computed them before the options tables existed (`uavsec campaign run FILE --dry-run` at commit
// 06af7bd, uavsec 0.2.0). The program version is part of the canonical text (a new release never
// resumes an older one's run), so the text is hashed as version 0.2.0 would write it.
TEST(Campaign, HashesOfTheShippedCampaignsAreUnchanged) {
  const std::vector<std::pair<std::string, std::string>> shipped = {
      {"paper", "6ac5651da723657e"},
      {"smoke", "836c54b0b41aa1fe"},
      {"exact", "d3f45d6372bdfb7b"},
      {"kappa", "ed3f440ea4444ed1"},
      // Pinned when it was added (branch truthcamp): its truth models enter the canonical text.
      // Changed once, on purpose (issue 28): its radii add eve_audit_positions, as its EEs over
      // E's positions became exact (before: e34d20a166cf53e0).
      {"robustness", "3b7f74b6edf43358"}};
  for (const auto& [name, hash] : shipped) {
    const Campaign c = ReadCampaignFile(testing::SourcePath("data/campaigns/" + name + ".ini"));
    std::string text = c.CanonicalText();
    const std::string version = "\nuavsec " + std::string(kVersion) + "\n";
    ASSERT_NE(text.find(version), std::string::npos) << text;
    text.replace(text.find(version), version.size(), "\nuavsec 0.2.0\n");
    EXPECT_EQ(HashText(text), hash) << name << ":\n" << text;
  }
}

struct BadCampaign {
  std::string text, must_mention;
};

class CampaignRejects : public ::testing::TestWithParam<BadCampaign> {};

TEST_P(CampaignRejects, BeforeAnyWork) {
  const std::string path = WriteCampaign("bad" + std::to_string(std::rand()), GetParam().text);
  try {
    ReadCampaignFile(path);
    FAIL() << "accepted: " << GetParam().text;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(GetParam().must_mention), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Files, CampaignRejects,
    ::testing::Values(
        BadCampaign{"[sweep]\nt_s = 60 30\n", "t_s"},  // 30 s is below the minimum flight time
        BadCampaign{"[sweep]\nwarp = 1 2\n", "warp"},
        BadCampaign{"[sweep]\nkappa = 2 1.5\n", "kappa"},
        BadCampaign{"[campaign]\nalgorithms = P&T XY\n", "XY"},
        BadCampaign{"[campaign]\nalgorithms = NJ/T P&T NJ/T\n", "lists NJ/T twice"},
        BadCampaign{"[sweep]\nt_s = 60 100 1e2\n", "lists the value 1e2 twice (as 100)"},
        BadCampaign{"[sweep]\nt_s = 60\nt_s = 80\n", "is set twice"},
        BadCampaign{"[campaign]\nreplications = 0\n", "replications"},
        BadCampaign{"[campaign]\nsamples_per_slot = 1\n", "samples_per_slot"},
        BadCampaign{"[campaign]\ncolour = red\n", "colour"},
        BadCampaign{"[campaign]\nkernel_isa = sse9\n", "kernel_isa"},
        BadCampaign{"[scenario]\nh_m = -1\n", "h_m"}, BadCampaign{"t_s = 60\n", "t_s"},
        BadCampaign{"[sweep]\nt_s = 60 abc\n", "t_s"}, BadCampaign{"[sweep]\nt_s =\n", "t_s"},
        // 15^8 = 2.6e9 points (above 2^31) x 4 algorithms, and just above the cap of 1e6 jobs.
        BadCampaign{"[sweep]\n" +
                        [] {
                          std::string text, values;
                          for (int v = 0; v < 15; ++v)
                            values.append(" ").append(std::to_string(1000 + v));
                          for (const char* key : {"t_s", "h_m", "v_max_mps", "bandwidth_hz", "p0_w",
                                                  "pi_w", "u_tip_mps", "v0_mps"})
                            text.append(key).append(" =").append(values).append("\n");
                          return text;
                        }(),
                    "more than 1000000 jobs"},
        BadCampaign{"[campaign]\nreplications = 100000\n[sweep]\nt_s = 40 50 60\n",
                    "more than 1000000 jobs"}),
    [](const ::testing::TestParamInfo<BadCampaign>& p) {
      return "case" + std::to_string(p.index);
    });

TEST(Shard, ParsesAndReadsSlurmEnvironment) {
  EXPECT_EQ(ParseShard("2/3").index, 2);
  EXPECT_EQ(ParseShard("2/3").count, 3);
  for (const char* bad : {"0/3", "4/3", "3", "a/b", "1/0", "-1/2"})
    EXPECT_THROW(ParseShard(bad), InputError) << bad;
  ::setenv("SLURM_ARRAY_TASK_ID", "0", 1);
  ::setenv("SLURM_ARRAY_TASK_MIN", "0", 1);
  ::setenv("SLURM_ARRAY_TASK_COUNT", "3", 1);
  EXPECT_EQ(ShardFromEnvironment().index, 1);
  ::setenv("SLURM_ARRAY_TASK_ID", "3", 1);
  ::setenv("SLURM_ARRAY_TASK_MIN", "1", 1);
  EXPECT_EQ(ShardFromEnvironment().index, 3);
  ::setenv("SLURM_ARRAY_TASK_ID", "9", 1);
  EXPECT_THROW(ShardFromEnvironment(), InputError);
  ::unsetenv("SLURM_ARRAY_TASK_ID");
  ::unsetenv("SLURM_ARRAY_TASK_MIN");
  ::unsetenv("SLURM_ARRAY_TASK_COUNT");
  EXPECT_EQ(ShardFromEnvironment().count, 1);
}

// The message of the InputError that ShardFromEnvironment throws ("" if none).
std::string ShardError() {
  try {
    ShardFromEnvironment();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

void SetArray(const char* id, const char* min, const char* max, const char* step,
              const char* count) {
  for (const auto& [name, value] : {std::pair{"SLURM_ARRAY_TASK_ID", id},
                                    {"SLURM_ARRAY_TASK_MIN", min},
                                    {"SLURM_ARRAY_TASK_MAX", max},
                                    {"SLURM_ARRAY_TASK_STEP", step},
                                    {"SLURM_ARRAY_TASK_COUNT", count}}) {
    if (value) {
      ::setenv(name, value, 1);
    } else {
      ::unsetenv(name);
    }
  }
}

// sbatch --array=1-5:2 runs tasks 1, 3, 5 (Slurm sets MIN 1, MAX 5, STEP 2, COUNT 3): they must
// be shards 1/3, 2/3, 3/3, so no shard is skipped.
TEST(Shard, SteppedSlurmArrayRunsEveryShard) {
  const char* ids[] = {"1", "3", "5"};
  for (int k = 1; k <= 3; ++k) {
    SetArray(ids[k - 1], "1", "5", "2", "3");
    const Shard s = ShardFromEnvironment();
    EXPECT_EQ(s.index, k) << "task " << ids[k - 1];
    EXPECT_EQ(s.count, 3);
  }
  // 0-based with a step and without MAX (older Slurm): tasks 0, 4, 8 of --array=0-8:4.
  SetArray("8", "0", nullptr, "4", "3");
  EXPECT_EQ(ShardFromEnvironment().index, 3);
  // A task id between the steps is not in the array.
  SetArray("2", "1", "5", "2", "3");
  EXPECT_NE(ShardError().find("is not a task of the Slurm job array"), std::string::npos);
  SetArray(nullptr, nullptr, nullptr, nullptr, nullptr);
}

TEST(Shard, RefusesSlurmEnvironmentsThatDoNotNameTheShard) {
  // Without COUNT the old code ran every job in every task.
  SetArray("2", "1", "3", "1", nullptr);
  EXPECT_NE(ShardError().find("SLURM_ARRAY_TASK_COUNT is not"), std::string::npos) << ShardError();
  EXPECT_NE(ShardError().find("--shard K/M"), std::string::npos);
  SetArray("2", nullptr, "3", "1", "3");
  EXPECT_NE(ShardError().find("SLURM_ARRAY_TASK_MIN is not"), std::string::npos) << ShardError();
  // --array=1,4,6: MIN 1, MAX 6, COUNT 3 is no range with one step.
  SetArray("4", "1", "6", "1", "3");
  EXPECT_NE(ShardError().find("is not a range MIN-MAX:STEP"), std::string::npos) << ShardError();
  SetArray("1", "1", "1", "0", "1");
  EXPECT_NE(ShardError().find("is not a range"), std::string::npos) << ShardError();
  SetArray("x", "1", "3", "1", "3");
  EXPECT_NE(ShardError().find("SLURM_ARRAY_TASK_ID"), std::string::npos) << ShardError();
  SetArray(nullptr, nullptr, nullptr, nullptr, nullptr);
  EXPECT_EQ(ShardError(), "");
  // Shards partition the job list.
  for (int j = 0; j < 50; ++j) {
    int owners = 0;
    for (int k = 1; k <= 3; ++k) owners += Shard{k, 3}.Owns(j);
    EXPECT_EQ(owners, 1);
  }
}

// Debian's libhdf5 is built thread-safe, so two jobs run at once and nothing is reported; a build
// that is not gets one job at a time and a warning (RunCampaign).
TEST(Campaign, RunsJobsInParallelOnAThreadSafeHdf5) {
  ASSERT_TRUE(h5::LibraryIsThreadSafe());
  std::string text = testing::ReadWhole(testing::SourcePath("data/campaigns/smoke.ini"));
  text.replace(text.find("../scenarios/paper.ini"), 22,
               testing::SourcePath("data/scenarios/paper.ini"));
  text.replace(text.find("replications = 2"), 16, "replications = 1");
  text.replace(text.find("t_s = 12 20"), 11, "t_s = 12");
  const Campaign c = ReadCampaignFile(WriteCampaign("parallel", text));
  const fs::path dir =
      fs::temp_directory_path() / ("uavsec_campaign_parallel_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  RunOptions options;
  options.threads = 2;
  const RunReport r = RunCampaign(c, dir.string(), options);
  fs::remove_all(dir);
  EXPECT_EQ(r.ran, 4);
  EXPECT_EQ(r.threads, 2);
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
}

}  // namespace
}  // namespace uavsec

namespace uavsec {
namespace {

std::string TruthCampaignText(const std::string& extra) {
  return "[campaign]\nname = t\nscenario = " + testing::SourcePath("data/scenarios/paper.ini") +
         "\nalgorithms = P&T NJ/T\nreplications = 2\n" + extra;
}

// truth_sweep = product: the truth sweeps' product (first key slowest) over the [truth] values,
// after the scenario points in the job order; an absent key is NaN in the job's sweep values.
TEST(CampaignTruth, ProductSweepOrdersJobsByScenarioPointThenTruthModel) {
  const Campaign c = ReadCampaignFile(WriteCampaign(
      "truth_product", TruthCampaignText("[truth]\ntruth_rsi_k_db = 3\n[sweep]\nt_s = 40 60\n"
                                         "truth_su_k_db = LoS 5\ntruth_kappa = 2.5 3\n")));
  const std::vector<TruthValues> expected = {
      {{"truth_rsi_k_db", 3}, {"truth_kappa", 2.5}},
      {{"truth_rsi_k_db", 3}, {"truth_kappa", 3}},
      {{"truth_rsi_k_db", 3}, {"truth_su_k_db", 5}, {"truth_kappa", 2.5}},
      {{"truth_rsi_k_db", 3}, {"truth_su_k_db", 5}, {"truth_kappa", 3}}};
  EXPECT_EQ(c.truth_models, expected);
  // kTruthKeys order, after the scenario sweep.
  EXPECT_EQ(c.truth_keys,
            (std::vector<std::string>{"truth_su_k_db", "truth_rsi_k_db", "truth_kappa"}));
  EXPECT_EQ(c.NumScenarioPoints(), 2);
  EXPECT_EQ(c.NumJobs(), 2 * 4 * 2 * 2);
  const std::vector<Job> jobs = MakeJobs(c);
  ASSERT_EQ(jobs.size(), 32u);
  for (const Job& j : jobs) {
    // id = ((scenario point x 4 + truth model) x 2 + replication) x 2 + algorithm.
    EXPECT_EQ(j.id, ((j.scenario_point * 4 + j.truth_model) * 2 + j.replication) * 2 +
                        (j.design == DesignSource(c.algorithms[0]) ? 0 : 1));
    EXPECT_EQ(j.point, j.scenario_point * 4 + j.truth_model);
    EXPECT_EQ(j.truth, expected[static_cast<size_t>(j.truth_model)]);
    ASSERT_EQ(j.sweep.size(), 4u);
    EXPECT_EQ(j.sweep[0], j.scenario_point == 0 ? 40.0 : 60.0);
    EXPECT_EQ(std::isnan(j.sweep[1]), j.truth_model < 2);
    EXPECT_EQ(j.sweep[2], 3.0);
    EXPECT_EQ(j.sweep[3], j.truth_model % 2 == 0 ? 2.5 : 3.0);
  }
  // Replication r's seed is the same under every truth model (common random numbers).
  EXPECT_EQ(jobs[0].seed, jobs[4].seed);
  EXPECT_NE(jobs[0].seed, jobs[2].seed);
}

// truth_sweep = union: one sweep at a time, the others at their [truth] values; a model met twice
// is kept once. A [truth] of the paper's model alone is the campaign without it (same hash).
TEST(CampaignTruth, UnionSweepAndThePaperModelAlone) {
  const Campaign u = ReadCampaignFile(WriteCampaign(
      "truth_union", TruthCampaignText("truth_sweep = union\n[sweep]\ntruth_su_k_db = paper 5\n"
                                       "truth_ue_k_db = 7 LoS\n")));
  const std::vector<TruthValues> expected = {{}, {{"truth_su_k_db", 5}}, {{"truth_ue_k_db", 7}}};
  EXPECT_EQ(u.truth_models, expected);
  const Campaign plain = ReadCampaignFile(WriteCampaign("truth_plain", TruthCampaignText("")));
  const Campaign paper = ReadCampaignFile(
      WriteCampaign("truth_paper",
                    TruthCampaignText("[truth]\ntruth_su_k_db = LoS\ntruth_se_k_db = rayleigh\n")));
  EXPECT_FALSE(paper.HasTruth());
  EXPECT_EQ(paper.Hash(), plain.Hash());
  EXPECT_NE(u.Hash(), plain.Hash());
  // The shipped robustness campaign: 5 + 4 + 3 models, one scenario point, 60 jobs.
  const Campaign r = ReadCampaignFile(testing::SourcePath("data/campaigns/robustness.ini"));
  EXPECT_EQ(r.NumTruthModels(), 12);
  EXPECT_EQ(r.NumScenarioPoints(), 1);
  EXPECT_EQ(r.NumJobs(), 60);
  EXPECT_TRUE(r.truth_models.front().empty());  // K = LoS: the paper's model
}

}  // namespace
}  // namespace uavsec
