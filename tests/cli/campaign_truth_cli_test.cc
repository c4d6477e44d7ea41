// Campaigns with truth models (issue 14, deliverable 5): a design is planned once per scenario
// point and algorithm and evaluated under every truth model; the paper's model gives the jobs of a
// campaign without truth models bit for bit; compare pairs within a scenario point and truth
// model; shards and resumed runs merge to the single run; bad [truth] keys are one-line errors.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <tuple>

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

// Two scenario points (T = 12 s, 20 s) of the smoke campaign's short hop, two algorithms, two
// replications; `extra` adds sections.
std::string CampaignText(const std::string& extra) {
  return "[campaign]\nname = truthsmoke\nscenario = " + SourcePath("data/scenarios/paper.ini") +
         "\nalgorithms = P&T NJ/T\nreplications = 2\nseed = 7\nsamples_per_slot = 8192\n"
         "flights = 100\n" +
         extra +
         "\n[scenario]\nq0_x_m = 50\nq0_y_m = -200\nqf_x_m = 50\nqf_y_m = 200\n"
         "[sweep]\nt_s = 12 20\n";
}

// S-U K in {LoS, 5} dB and kappa in {2, 3}, one sweep at a time: 4 truth models (the paper's,
// K = 5 dB, kappa = 2 = the scenario's, i.e. the paper's again, and kappa = 3).
const char* kTruthSweep =
    "truth_sweep = union\n[sweep]\ntruth_su_k_db = LoS 5\ntruth_kappa = 2 3\n";

// The two campaigns every test reads, run and merged into `dir`.
void RunTheCampaigns(const fs::path& dir) {
  std::ofstream(dir / "plain.ini") << CampaignText("");
  std::ofstream(dir / "truth.ini") << CampaignText(kTruthSweep);
  for (const std::string name : {"plain", "truth"}) {
    const auto r = RunCli("campaign run " + (dir / (name + ".ini")).string() + " --out " +
                          (dir / name).string() + " --threads 2 --quiet");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto m = RunCli("campaign merge " + (dir / name).string() + " --out " +
                          (dir / (name + ".h5")).string() + " --quiet");
    ASSERT_EQ(m.exit_code, 0) << m.err;
  }
}

// The CTest fixture of CampaignTruthCli (run once before its tests).
TEST(CampaignTruthCliSetup, RunsAndMergesTheCampaigns) {
  if (!testing::FixtureDir()) GTEST_SKIP() << "UAVSEC_FIXTURE_DIR is set by CTest";
  RunTheCampaigns(testing::FreshFixtureDir());
}

class CampaignTruthCli : public testing::PreparedFilesTest<RunTheCampaigns> {
 protected:
  static std::string Dir(const std::string& name) { return (*root_ / name).string(); }
  static void Write(const std::string& name, const std::string& text) {
    std::ofstream(Dir(name)) << text;
  }
  static h5::Object Job(const std::string& dir, int id) {
    char name[32];
    std::snprintf(name, sizeof name, "job-%06d.h5", id);
    return h5::OpenFile((fs::path(Dir(dir)) / "jobs" / name).string(), false);
  }
};

// Job order: scenario point, truth model, replication, algorithm. 2 x 4 x 2 x 2 = 32 jobs.
int TruthJob(int point, int model, int replication, int algorithm) {
  return ((point * 4 + model) * 2 + replication) * 2 + algorithm;
}

// (a) One plan per scenario point and algorithm: every truth model's job file holds the same
// design, bit for bit, and the same planning record down to the planner's wall time, which two
// separate plannings would not reproduce.
TEST_F(CampaignTruthCli, EachDesignIsPlannedOnceAndEvaluatedUnderEveryTruthModel) {
  std::set<double> solve_times;
  for (int point = 0; point < 2; ++point) {
    for (int a = 0; a < 2; ++a) {
      const h5::Object first = Job("truth", TruthJob(point, 0, 0, a));
      const double solve_time_s = h5::ReadDoubleAttribute(first, "solve_time_s");
      solve_times.insert(solve_time_s);
      for (int model = 0; model < 4; ++model) {
        for (int r = 0; r < 2; ++r) {
          const h5::Object f = Job("truth", TruthJob(point, model, r, a));
          EXPECT_EQ(h5::ReadDoubleAttribute(f, "solve_time_s"), solve_time_s);
          EXPECT_EQ(h5::ReadIntAttribute(f, "scenario_point"), point);
          EXPECT_EQ(h5::ReadIntAttribute(f, "truth_model_index"), model);
          for (const char* name : {"q_m", "p_s_w", "p_u_w"}) {
            const auto x = h5::ReadDoubleDataset(first, name).data;
            const auto y = h5::ReadDoubleDataset(f, name).data;
            EXPECT_TRUE(x == y) << name << " of job " << TruthJob(point, model, r, a);
          }
        }
      }
    }
  }
  EXPECT_EQ(solve_times.size(), 4u);  // 2 points x 2 algorithms: four plans in all
  // The truth model is recorded: resolved in evaluation/, as the campaign gave it at the root.
  const h5::Object k5 = Job("truth", TruthJob(0, 1, 0, 0));
  EXPECT_EQ(h5::ReadDoubleAttribute(k5, "truth_su_k_db"), 5.0);
  EXPECT_EQ(h5::ReadStringAttribute(h5::OpenGroup(k5, "evaluation"), "truth_model"),
            "S-U Rician K = 5 dB");
  EXPECT_FALSE(h5::HasAttribute(h5::OpenGroup(Job("truth", TruthJob(0, 0, 0, 0)), "evaluation"),
                                "truth_model"));
}

// (b) Under the paper's model (model 0, and model 2: kappa = 2 is the scenario's own) the jobs are
// those of the campaign without truth models, bit for bit: same seed and stream, same design.
TEST_F(CampaignTruthCli, PaperTruthModelJobsAreThoseOfTheCampaignWithoutTruth) {
  int compared = 0;
  for (int point = 0; point < 2; ++point) {
    for (int r = 0; r < 2; ++r) {
      for (int a = 0; a < 2; ++a) {
        const h5::Object plain = Job("plain", (point * 2 + r) * 2 + a);
        for (int model : {0, 2}) {
          const h5::Object truth = Job("truth", TruthJob(point, model, r, a));
          compared += testing::ExpectSameDatasets(plain, truth);
          const h5::Object gp = h5::OpenGroup(plain, "evaluation");
          const h5::Object gt = h5::OpenGroup(truth, "evaluation");
          EXPECT_EQ(h5::ReadDoubleAttribute(gp, "ee_ergodic_bits_per_j"),
                    h5::ReadDoubleAttribute(gt, "ee_ergodic_bits_per_j"));
          EXPECT_EQ(h5::ReadIntAttribute(gp, "stream"), h5::ReadIntAttribute(gt, "stream"));
          EXPECT_EQ(h5::ReadStringAttribute(plain, "status"), "ok");
        }
      }
    }
  }
  EXPECT_GT(compared, 16 * 10);
  // A truth model that is not the paper's draws other numbers.
  EXPECT_NE(h5::ReadDoubleAttribute(h5::OpenGroup(Job("truth", TruthJob(0, 1, 0, 0)), "evaluation"),
                                    "ee_ergodic_bits_per_j"),
            h5::ReadDoubleAttribute(h5::OpenGroup(Job("plain", 0), "evaluation"),
                                    "ee_ergodic_bits_per_j"));
}

// Under an uncertain E the table's EEs are over E's drawn positions, paired position by position:
// recomputed here from the job files' evaluation/eve_ee_bits_per_j (the EE conditional on each
// position), whose positions are the same for both algorithms (common random numbers). Radius 0
// (the paper's model) is paired as before and its radius is 0, not NaN. A campaign without an
// uncertain E says nothing of positions.
TEST_F(CampaignTruthCli, CompareUnderAnUncertainEvePairsOverEsPositions) {
  const std::string text =
      "[campaign]\nname = eve\nscenario = " + SourcePath("data/scenarios/paper.ini") +
      "\nalgorithms = P&T NJ/T\nreplications = 2\nseed = 7\nsamples_per_slot = 4096\n"
      "flights = 0\n[scenario]\nq0_x_m = 50\nq0_y_m = -200\nqf_x_m = 50\nqf_y_m = 200\n"
      "t_s = 12\n[sweep]\ntruth_eve_radius_m = 0 25\n";
  Write("eve.ini", text);
  ASSERT_EQ(
      RunCli("campaign run " + Dir("eve.ini") + " --out " + Dir("eve") + " --quiet").exit_code, 0);
  ASSERT_EQ(
      RunCli("campaign merge " + Dir("eve") + " --out " + Dir("eve.h5") + " --quiet").exit_code, 0);
  const auto r = RunCli("campaign compare " + Dir("eve.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("under E within 25 m: the EEs are the means over E's drawn positions of "
                       "the exact EE conditional on each position (evaluation/eve_ee_bits_per_j)"),
            std::string::npos)
      << r.out;
  const auto js = RunCli("campaign compare " + Dir("eve.h5") + " --json");
  ASSERT_EQ(js.exit_code, 0) << js.err;
  const nlohmann::json j = nlohmann::json::parse(js.out);
  ASSERT_EQ(j["rows"].size(), 2u);
  ASSERT_EQ(j["truth_findings"].size(), 1u);
  EXPECT_EQ(j["truth_findings"][0]["eve_uncertain"], true);
  // Job order: truth model (radius 0, 25), replication, algorithm (P&T, NJ/T).
  const auto job = [&](int model, int rep, int a) {
    char name[32];
    std::snprintf(name, sizeof name, "job-%06d.h5", (model * 2 + rep) * 2 + a);
    return h5::OpenGroup(h5::OpenFile((fs::path(Dir("eve")) / "jobs" / name).string(), false),
                         "evaluation");
  };
  std::vector<double> diffs, rep_diff, rep_bench;  // per replication: position means
  double ref = 0, bench = 0, nominal_ref = 0;
  int below_bound = 0;
  for (int rep = 0; rep < 2; ++rep) {
    const h5::Object x = job(1, rep, 0), y = job(1, rep, 1);
    for (const char* name : {"eve_x_m", "eve_y_m"}) {
      EXPECT_TRUE(h5::ReadDoubleDataset(x, name).data == h5::ReadDoubleDataset(y, name).data)
          << name << " of replication " << rep;
    }
    const auto ex = h5::ReadDoubleDataset(x, "eve_ee_bits_per_j").data;
    const auto ey = h5::ReadDoubleDataset(y, "eve_ee_bits_per_j").data;
    ASSERT_EQ(ex.size(), 100u);  // the default --eve-positions
    ASSERT_EQ(ey.size(), ex.size());
    double d_sum = 0, y_sum = 0;
    for (size_t w = 0; w < ex.size(); ++w) {
      diffs.push_back(ex[w] - ey[w]);
      ref += ex[w], bench += ey[w];
      d_sum += ex[w] - ey[w], y_sum += ey[w];
    }
    // The findings' positions below the bound EE, counted here from the job files.
    for (const h5::Object* e : {&x, &y}) {
      const double bound = h5::ReadDoubleAttribute(*e, "ee_bound_bits_per_j");
      const double se = h5::ReadDoubleAttribute(*e, "ee_ergodic_stderr");
      for (double ee : h5::ReadDoubleDataset(*e, "eve_ee_bits_per_j").data) {
        below_bound += bound - ee > 5.0 * se;
      }
    }
    rep_diff.push_back(d_sum / static_cast<double>(ex.size()));
    rep_bench.push_back(y_sum / static_cast<double>(ex.size()));
    nominal_ref += h5::ReadDoubleAttribute(x, "ee_ergodic_bits_per_j") / 2;
  }
  EXPECT_EQ(j["truth_findings"][0]["positions"], 400);  // 2 replications x 2 designs x 100
  EXPECT_EQ(j["truth_findings"][0]["positions_below_bound"], below_bound);
  const double n = static_cast<double>(diffs.size());
  ref /= n, bench /= n;
  double mean = 0;
  for (double d : diffs) mean += d / n;
  // The positions of one replication share its Monte Carlo error: Student t over the two
  // replications' position means, t_{0.975, 1} = 12.7062047362 (tables); sd of two values
  // = |a - b| / sqrt 2. The gain's CI by the delta method: z_r = d_r - gain y_r.
  const double ci = 12.7062047362 * std::abs(rep_diff[0] - rep_diff[1]) / 2.0;
  const double gain = mean / bench;
  const double z0 = rep_diff[0] - gain * rep_bench[0], z1 = rep_diff[1] - gain * rep_bench[1];
  const double gain_ci = 12.7062047362 * std::abs(z0 - z1) / 2.0 / bench;
  for (const auto& row : j["rows"]) {
    if (row["truth_eve_radius_m"].get<double>() == 0.0) {
      EXPECT_EQ(row["diff_method"], "replications");
      EXPECT_EQ(row["diff_dof"], 1);
      continue;
    }
    EXPECT_EQ(row["truth_eve_radius_m"].get<double>(), 25.0);
    EXPECT_EQ(row["diff_method"], "replications");
    EXPECT_EQ(row["diff_dof"], 1);
    EXPECT_EQ(row["replications"], 2);
    EXPECT_NEAR(row["gain_rel_ci95"].get<double>(), gain_ci, 1e-8 * gain_ci);
    EXPECT_NEAR(row["ee_reference_bits_per_j"].get<double>(), ref, 1e-9 * ref);
    EXPECT_NEAR(row["ee_benchmark_bits_per_j"].get<double>(), bench, 1e-9 * bench);
    EXPECT_NEAR(row["diff_bits_per_j"].get<double>(), mean, 1e-9 * ref);
    EXPECT_NEAR(row["diff_ci95"].get<double>(), ci, 1e-8 * ci);
    EXPECT_NEAR(row["gain_rel"].get<double>(), mean / bench, 1e-9);
    // Not the EE at E's nominal position.
    EXPECT_GT(std::abs(row["ee_reference_bits_per_j"].get<double>() - nominal_ref),
              1e-6 * nominal_ref);
  }
  const auto plain = RunCli("campaign compare " + Dir("truth.h5"));
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_EQ(plain.out.find("positions"), std::string::npos) << plain.out;

  // A position's EE edited to NaN or below 0 (the mean recorded beside it no longer follows) is
  // refused by merge, never averaged into the table.
  for (const double edited : {std::nan(""), -1e6}) {
    fs::remove_all(Dir("eve-edited"));
    fs::copy(Dir("eve"), Dir("eve-edited"), fs::copy_options::recursive);
    {
      const testing::ResealedEdit f(
          (fs::path(Dir("eve-edited")) / "jobs" / "job-000004.h5").string());
      const h5::Object g = h5::OpenGroup(f, "evaluation");
      std::vector<double> ee = h5::ReadDoubleDataset(g, "eve_ee_bits_per_j").data;
      ee[3] = edited;
      h5::DeleteLink(g, "eve_ee_bits_per_j");
      h5::WriteDataset(g, "eve_ee_bits_per_j", ee, {ee.size()}, "bit/J");
    }
    const auto m = RunCli("campaign merge " + Dir("eve-edited") + " --out " + Dir("eve-edited.h5") +
                          " --quiet");
    EXPECT_EQ(m.exit_code, 3) << m.err;
    EXPECT_NE(m.err.find("are not finite positions with non-negative EEs whose mean is "
                         "eve_ee_mean_bits_per_j"),
              std::string::npos)
        << m.err;
    EXPECT_FALSE(fs::exists(Dir("eve-edited.h5")));
  }
}

// (c) compare pairs P&T with NJ/T within one scenario point and truth model: each row's means are
// those of its own jobs (recomputed here from summary/), the truth keys are sweep columns with
// units, truth findings are reported per truth model and never in the bound audit.
TEST_F(CampaignTruthCli, ComparePairsWithinAScenarioPointAndTruthModel) {
  const auto r = RunCli("campaign compare " + Dir("truth.h5") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["sweep_keys"], nlohmann::json({"t_s", "truth_su_k_db", "truth_kappa"}));
  EXPECT_EQ(j["units"]["truth_su_k_db"], "dB");
  EXPECT_EQ(j["units"]["truth_kappa"], "1");
  // The means of the P&T and NJ/T jobs per (T, truth model), from the merged file's summary.
  const h5::Object root = h5::OpenFile(Dir("truth.h5"), false);
  const h5::Object s = h5::OpenGroup(root, "summary");
  const auto t = h5::ReadDoubleDataset(s, "t_s").data;
  const auto k = h5::ReadDoubleDataset(s, "truth_su_k_db").data;
  const auto kappa = h5::ReadDoubleDataset(s, "truth_kappa").data;
  const auto ee = h5::ReadDoubleDataset(s, "ee_ergodic_bits_per_j").data;
  const auto algorithm = h5::ReadStringDataset(s, "algorithm");
  ASSERT_EQ(t.size(), 32u);
  // NaN (absent: the paper's model) as -1 for the map key.
  const auto key = [](double x) { return std::isnan(x) ? -1.0 : x; };
  std::map<std::tuple<double, double, double, std::string>, std::pair<double, int>> mean;
  for (size_t i = 0; i < t.size(); ++i) {
    auto& m = mean[{t[i], key(k[i]), key(kappa[i]), algorithm[i]}];
    m.first += ee[i], ++m.second;
  }
  ASSERT_EQ(mean.size(), 16u);  // 2 points x 4 truth models x 2 algorithms
  ASSERT_EQ(j["rows"].size(), 8u);
  for (const auto& row : j["rows"]) {
    const auto x = [&](const char* name) {
      return row[name].is_null() ? -1.0 : row[name].get<double>();
    };
    const auto& ref = mean[{x("t_s"), x("truth_su_k_db"), x("truth_kappa"), "P&T"}];
    const auto& bench = mean[{x("t_s"), x("truth_su_k_db"), x("truth_kappa"), "NJ/T"}];
    ASSERT_EQ(ref.second, 2);
    ASSERT_EQ(bench.second, 2);
    EXPECT_NEAR(row["ee_reference_bits_per_j"].get<double>(), ref.first / 2, 1e-9 * ref.first);
    EXPECT_NEAR(row["ee_benchmark_bits_per_j"].get<double>(), bench.first / 2, 1e-9 * bench.first);
    EXPECT_EQ(row["replications"], 2);
  }
  // The paper's model's designs (models 0 and 2) are audited as bugs; the others are findings.
  EXPECT_EQ(j["audit"]["designs"], 16);
  EXPECT_EQ(j["audit"]["slots_violating"], 0);
  ASSERT_EQ(j["truth_findings"].size(), 2u);
  EXPECT_EQ(j["truth_findings"][0]["truth_model"], "S-U Rician K = 5 dB");
  EXPECT_EQ(j["truth_findings"][1]["truth_model"], "kappa = 3");
  for (const auto& f : j["truth_findings"]) EXPECT_EQ(f["designs"], 8);
  // Jensen: under S-U fading bound (5) exceeds the fading-averaged UAV rate somewhere.
  EXPECT_GT(j["truth_findings"][0]["finding_slots_u"].get<int>(), 0);
  const auto table = RunCli("campaign compare " + Dir("truth.h5"));
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("truth findings (S-U Rician K = 5 dB): 8 designs"), std::string::npos)
      << table.out;
  // The merged file's comparison/ has them too, counted from the job files themselves.
  const h5::Object tf = h5::OpenGroup(h5::OpenGroup(root, "comparison"), "truth_findings");
  EXPECT_EQ(h5::ReadStringDataset(tf, "truth_model"),
            (std::vector<std::string>{"S-U Rician K = 5 dB", "kappa = 3"}));
  std::int64_t slots_u = 0;
  for (int point = 0; point < 2; ++point) {
    for (int rep = 0; rep < 2; ++rep) {
      for (int a = 0; a < 2; ++a) {
        slots_u += static_cast<std::int64_t>(
            h5::ReadIntDataset(
                h5::OpenGroup(Job("truth", TruthJob(point, 1, rep, a)), "evaluation"),
                "finding_slots_u")
                .size());
      }
    }
  }
  EXPECT_EQ(h5::ReadIntDataset(tf, "finding_slots_u").front(), slots_u);
  EXPECT_EQ(j["truth_findings"][0]["finding_slots_u"], slots_u);
  // --where selects a truth model; "paper" the rows where the key is absent.
  const auto where = RunCli("campaign compare " + Dir("truth.h5") +
                            " --json --where truth_su_k_db=paper --where truth_kappa=paper");
  ASSERT_EQ(where.exit_code, 0) << where.err;
  EXPECT_EQ(nlohmann::json::parse(where.out)["rows"].size(), 2u);
  // The truth findings follow --where: those of the kept rows' truth models only.
  EXPECT_EQ(nlohmann::json::parse(where.out)["truth_findings"], nlohmann::json::array())
      << where.out;
  const auto k5 = RunCli("campaign compare " + Dir("truth.h5") + " --json --where truth_su_k_db=5");
  ASSERT_EQ(k5.exit_code, 0) << k5.err;
  const nlohmann::json f5 = nlohmann::json::parse(k5.out)["truth_findings"];
  ASSERT_EQ(f5.size(), 1u) << k5.out;
  EXPECT_EQ(f5[0]["truth_model"], "S-U Rician K = 5 dB");
  EXPECT_EQ(f5[0]["eve_uncertain"], false);
  EXPECT_EQ(f5[0]["finding_slots_u"], slots_u);
  const auto t5 = RunCli("campaign compare " + Dir("truth.h5") + " --where truth_su_k_db=5");
  ASSERT_EQ(t5.exit_code, 0) << t5.err;
  EXPECT_EQ(t5.out.find("truth findings (kappa = 3)"), std::string::npos) << t5.out;
  EXPECT_NE(t5.out.find("--where: the bound audit below counts every design"), std::string::npos)
      << t5.out;
}

// (d) Shards (of the scenario points) and a resumed run merge to the single run.
TEST_F(CampaignTruthCli, ShardsAndResumeMergeToTheSingleRun) {
  for (int k = 1; k <= 2; ++k) {
    const auto r =
        RunCli("campaign run " + Dir("truth.ini") + " --out " + Dir("shard" + std::to_string(k)) +
               " --shard " + std::to_string(k) + "/2");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("16 jobs: 16 run"), std::string::npos) << r.err;
  }
  // status counts a shard's jobs by scenario point, every truth model with it.
  const auto st = RunCli("campaign status " + Dir("shard1") + " --json");
  ASSERT_EQ(st.exit_code, 0) << st.err;
  const nlohmann::json status = nlohmann::json::parse(st.out);
  ASSERT_EQ(status["shards"].size(), 2u);
  EXPECT_EQ(status["shards"][0]["jobs"], 16);
  EXPECT_EQ(status["shards"][0]["done"], 16);
  EXPECT_EQ(status["shards"][1]["jobs"], 16);
  EXPECT_EQ(status["shards"][1]["missing"], 16);
  const auto m = RunCli("campaign merge " + Dir("shard2") + " " + Dir("shard1") + " --out " +
                        Dir("shards.h5") + " --quiet");
  ASSERT_EQ(m.exit_code, 0) << m.err;
  const h5::Object a = h5::OpenFile(Dir("truth.h5"), false);
  EXPECT_GT(testing::ExpectSameDatasets(a, h5::OpenFile(Dir("shards.h5"), false)), 32 * 20);
  // Resume: remove a job of each truth model of point 1 (its designs are planned again, once).
  fs::copy(Dir("truth"), Dir("resumed"), fs::copy_options::recursive);
  for (int model = 0; model < 4; ++model) {
    char name[32];
    std::snprintf(name, sizeof name, "job-%06d.h5", TruthJob(1, model, model % 2, 1));
    ASSERT_TRUE(fs::remove(fs::path(Dir("resumed")) / "jobs" / name));
  }
  const auto r = RunCli("campaign run " + Dir("truth.ini") + " --out " + Dir("resumed"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("4 run, 28 already done"), std::string::npos) << r.err;
  const auto m2 =
      RunCli("campaign merge " + Dir("resumed") + " --out " + Dir("resumed.h5") + " --quiet");
  ASSERT_EQ(m2.exit_code, 0) << m2.err;
  EXPECT_GT(testing::ExpectSameDatasets(a, h5::OpenFile(Dir("resumed.h5"), false)), 32 * 20);
}

// A job file evaluated again by hand under another truth model, with the campaign's seed, stream
// and sample count, is refused by the merge (it would pair unlike with unlike).
TEST_F(CampaignTruthCli, MergeRefusesAJobEvaluatedUnderAnotherTruthModel) {
  for (const auto& [model, flag] : std::vector<std::pair<int, std::string>>{
           {1, "--truth_su_k_db 10"}, {0, "--truth_kappa 3"}, {2, "--truth_rsi_k_db 0"}}) {
    const std::string dir = Dir("handmade" + std::to_string(model));
    fs::copy(Dir("truth"), dir, fs::copy_options::recursive);
    char name[32];
    std::snprintf(name, sizeof name, "job-%06d.h5", TruthJob(0, model, 0, 0));
    const std::string path = (fs::path(dir) / "jobs" / name).string();
    std::uint64_t seed = 0;
    {
      const h5::Object f = h5::OpenFile(path, false);
      seed = h5::ReadUint64Attribute(h5::OpenGroup(f, "evaluation"), "seed");
    }
    const auto e = RunCli("evaluate " + path + " --seed " + std::to_string(seed) +
                          " --stream 0 --samples-per-slot 8192 --flights 100 " + flag);
    ASSERT_EQ(e.exit_code, 0) << e.err;
    const auto m = RunCli("campaign merge " + dir + " --out " + dir + ".h5");
    EXPECT_NE(m.exit_code, 0) << flag;
    EXPECT_NE(m.err.find("was evaluated under another truth model"), std::string::npos) << m.err;
  }
}

// (e) A bad [truth] key or value is a one-line error naming the key, its section and its range,
// before any work; the dry run counts scenario points and truth models.
TEST_F(CampaignTruthCli, BadTruthKeysAreOneLineErrors) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> bad = {
      {"[truth]\ntruth_su_kdb = 5\n", {"[truth]", "'truth_su_kdb' is not a truth key"}},
      {"[truth]\ntruth_kappa = 7\n", {"[truth]", "'truth_kappa' = 7", "[2, 6]"}},
      {"[truth]\ntruth_se_m = 1.2\n", {"[truth]", "'truth_se_m'", "in steps of 0.5"}},
      {"[truth]\ntruth_su_k_db = high\n", {"[truth]", "'truth_su_k_db' = 'high'", "[-50, 50]"}},
      {"[sweep]\ntruth_su_k_db = 5 99\n", {"[sweep]", "'truth_su_k_db' = 99", "[-50, 50]"}},
      {"[sweep]\ntruth_su_k_db = 5 5\n", {"sweep.truth_su_k_db", "twice"}},
      {"[truth]\ntruth_se_m = 2\ntruth_se_k_db = 3\n",
       {"truth_se_k_db", "truth_se_m", "at most one"}},
      {"[truth]\ntruth_eve_radius_m = 500\n", {"truth model 0", "'truth_eve_radius_m' = 500"}},
      {"truth_sweep = both\n", {"truth_sweep", "product or union"}},
  };
  int n = 0;
  for (const auto& [extra, mentions] : bad) {
    const std::string path = Dir("bad" + std::to_string(n++) + ".ini");
    std::string text = CampaignText("");
    // [campaign] keys go into [campaign]; sections after the scenario sweep.
    if (extra.rfind("truth_sweep", 0) == 0) {
      text = CampaignText(extra);
    } else {
      text += extra;
    }
    std::ofstream(path) << text;
    const auto r = RunCli("campaign run " + path + " --dry-run --out " + Dir("never"));
    EXPECT_NE(r.exit_code, 0) << extra;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    for (const std::string& m : mentions) EXPECT_NE(r.err.find(m), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(Dir("never")));
  const auto dry = RunCli("campaign run " + Dir("truth.ini") + " --dry-run --out " + Dir("never"));
  ASSERT_EQ(dry.exit_code, 0) << dry.err;
  EXPECT_NE(dry.out.find("2 scenario points (each planned once) x 4 truth models x 2 "
                         "replications x 2 algorithms = 32 jobs"),
            std::string::npos)
      << dry.out;
  // A [truth] that gives only the paper's model is no truth model: the same campaign (hash).
  Write("paper_truth.ini", CampaignText("") + "[truth]\ntruth_su_k_db = LoS\n");
  const auto plain = RunCli("campaign run " + Dir("plain.ini") + " --dry-run --out " + Dir("x"));
  const auto same =
      RunCli("campaign run " + Dir("paper_truth.ini") + " --dry-run --out " + Dir("x"));
  ASSERT_EQ(same.exit_code, 0) << same.err;
  EXPECT_EQ(plain.out, same.out);
}

}  // namespace
}  // namespace uavsec
