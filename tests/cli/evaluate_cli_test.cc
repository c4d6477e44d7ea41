// Drives `uavsec evaluate`: atomic update of the design file, thread invariance of the whole
// file, and rejection of bad inputs with the file untouched.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <thread>
#include <tuple>

#include "support/resealed_edit.h"
#include "support/run_cli.h"
#include "uavsec/h5/hdf5_interface.h"
#include "uavsec/sample/isa.h"

namespace uavsec {
namespace {

namespace fs = std::filesystem;
using testing::ReadWhole;
using testing::RunCli;

class EvaluateCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("uavsec_eval_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    design_ = (dir_ / "design.h5").string();
    const auto r = RunCli("plan --algorithm NP/T --t_s 60 --quiet --out " + design_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Copy(const std::string& name) {
    const std::string path = (dir_ / name).string();
    fs::copy_file(design_, path);
    return path;
  }
  fs::path dir_;
  std::string design_;
};

TEST_F(EvaluateCli, AddsTheEvaluationGroup) {
  const auto r = RunCli("evaluate " + design_ + " --samples-per-slot 20000 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const h5::Object root = h5::OpenFile(design_, false);
  const h5::Object g = h5::OpenGroup(root, "evaluation");
  for (const char* name :
       {"rate_u_mc", "rate_u_stderr", "rate_u_bound", "rate_u_exact", "rate_e_mc", "rate_e_stderr",
        "rate_e_bound", "rate_e_exact", "secrecy_ergodic_mc", "secrecy_instant_mc",
        "secrecy_instant_stderr", "z_u", "z_e"}) {
    EXPECT_EQ(h5::ReadDoubleDataset(g, name).dims, std::vector<std::uint64_t>{120}) << name;
  }
  EXPECT_EQ(h5::ReadIntAttribute(g, "bound_holds"), 1);
  EXPECT_EQ(h5::ReadIntAttribute(g, "design_feasible"), 1);
  EXPECT_EQ(h5::ReadIntAttribute(g, "n_violations"), 0);
  EXPECT_EQ(h5::ReadIntAttribute(g, "samples_per_slot"), 20000);
  EXPECT_EQ(h5::ReadIntAttribute(g, "seed"), 1);
  for (const char* a : {"ee_ergodic_bits_per_j", "ee_ergodic_stderr", "ee_exact_bits_per_j",
                        "ee_bound_bits_per_j", "min_z_u", "min_z_e", "wall_time_s"}) {
    EXPECT_TRUE(h5::HasAttribute(g, a)) << a;
  }
  EXPECT_NE(h5::ReadStringAttribute(g, "rng").find("Philox4x32-10"), std::string::npos);
  // The design itself is still there, unchanged in shape.
  EXPECT_EQ(h5::ReadDoubleDataset(root, "q_m").dims, (std::vector<std::uint64_t>{121, 2}));
  // Re-evaluating replaces the group.
  ASSERT_EQ(RunCli("evaluate " + design_ + " --samples-per-slot 4096 --seed 9 --quiet").exit_code,
            0);
  const h5::Object again = h5::OpenFile(design_, false);
  EXPECT_EQ(h5::ReadIntAttribute(h5::OpenGroup(again, "evaluation"), "seed"), 9);
}

// Every dataset of the evaluation group, bit for bit, for 1 and 2 threads.
TEST_F(EvaluateCli, OneAndTwoThreadsGiveBitIdenticalFiles) {
  // The paper's model, and a truth model with every link fading and an uncertain E.
  for (const std::string& truth :
       {std::string(), std::string(" --truth_su_k_db 6 --truth_ue_k_db 3 --truth_se_m 1.5 "
                                   "--truth_rsi_k_db 0 --truth_kappa 2.3 --truth_eve_radius_m 40 "
                                   "--eve-positions 3 --flights 500")}) {
    const std::string tag = truth.empty() ? "paper" : "truth";
    const std::string a = Copy(tag + "_a.h5"), b = Copy(tag + "_b.h5");
    if (!truth.empty()) {
      // The truth path's cost is E's exact rates by quadrature over the search of the disc,
      // per slot: a 20 s flight of 600 m (40 slots) instead of the fixture's 60 s.
      fs::remove(a);
      ASSERT_EQ(
          RunCli("plan --algorithm NP/T --t_s 20 --q0_y_m -300 --qf_y_m 300 --quiet --out " + a)
              .exit_code,
          0);
      fs::copy_file(a, b, fs::copy_options::overwrite_existing);
    }
    // The scalar truth kernel is slower: fewer samples (still two chunks and batches).
    const std::string common = std::string(" --samples-per-slot ") +
                               (truth.empty() ? "50000" : "40000") + " --quiet" + truth;
    ASSERT_EQ(RunCli("evaluate " + a + common + " --threads 1").exit_code, 0) << tag;
    ASSERT_EQ(RunCli("evaluate " + b + common + " --threads 2").exit_code, 0) << tag;
    const h5::Object fa = h5::OpenFile(a, false), fb = h5::OpenFile(b, false);
    const h5::Object ga = h5::OpenGroup(fa, "evaluation"), gb = h5::OpenGroup(fb, "evaluation");
    const auto names = h5::ListChildren(ga);
    EXPECT_EQ(names, h5::ListChildren(gb));
    EXPECT_GE(names.size(), truth.empty() ? 18u : 23u) << tag;
    for (const std::string& name : names) {
      EXPECT_EQ(h5::ReadDoubleDataset(ga, name).data, h5::ReadDoubleDataset(gb, name).data)
          << tag << " " << name;
    }
    for (const std::string& attr : h5::ListAttributes(ga)) {
      // The seal covers wall_time_s (the datasets and the other attributes are compared).
      if (attr == "wall_time_s" || attr == "threads" || attr == seal::kSealAttribute) continue;
      try {
        EXPECT_EQ(h5::ReadDoubleAttribute(ga, attr), h5::ReadDoubleAttribute(gb, attr))
            << tag << " " << attr;
      } catch (const std::exception&) {
        EXPECT_EQ(h5::ReadStringAttribute(ga, attr), h5::ReadStringAttribute(gb, attr))
            << tag << " " << attr;
      }
    }
  }
}

// Each kernel build (--isa) draws the same fading: per-slot estimates agree to rounding, and the
// file records which one ran ("auto" runs the best this CPU has).
TEST_F(EvaluateCli, EveryInstructionSetGivesTheSameEstimatesAndIsRecorded) {
  const std::string reference = Copy("auto.h5");
  ASSERT_EQ(RunCli("evaluate " + reference + " --samples-per-slot 20000 --quiet").exit_code, 0);
  const h5::Object fr = h5::OpenFile(reference, false);
  const h5::Object gr = h5::OpenGroup(fr, "evaluation");
  EXPECT_EQ(h5::ReadStringAttribute(gr, "kernel_isa"), IsaName(BestIsa()));
  for (Isa isa : SupportedIsas()) {
    const std::string path = Copy(std::string(IsaName(isa)) + ".h5");
    const auto r = RunCli("evaluate " + path + " --samples-per-slot 20000 --quiet --isa " +
                          std::string(IsaName(isa)));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const h5::Object f = h5::OpenFile(path, false);
    const h5::Object g = h5::OpenGroup(f, "evaluation");
    EXPECT_EQ(h5::ReadStringAttribute(g, "kernel_isa"), IsaName(isa));
    for (const char* name : {"rate_u_mc", "rate_e_mc", "secrecy_instant_mc", "rate_u_stderr"}) {
      const auto a = h5::ReadDoubleDataset(g, name).data, b = h5::ReadDoubleDataset(gr, name).data;
      ASSERT_EQ(a.size(), b.size());
      for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_NEAR(a[i], b[i], 1e-12 * std::max(1.0, std::abs(b[i]))) << name << " " << i;
      }
    }
    EXPECT_NEAR(h5::ReadDoubleAttribute(g, "ee_ergodic_bits_per_j"),
                h5::ReadDoubleAttribute(gr, "ee_ergodic_bits_per_j"),
                1e-10 * h5::ReadDoubleAttribute(gr, "ee_ergodic_bits_per_j"));
  }
}

TEST_F(EvaluateCli, AKilledEvaluationLeavesTheDesignFileUnchanged) {
  const std::string before = ReadWhole(design_);
  const pid_t child = ::fork();
  if (child == 0) {
    ::execl(UAVSEC_CLI, UAVSEC_CLI, "evaluate", design_.c_str(), "--samples-per-slot", "100000000",
            "--quiet", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(ReadWhole(design_), before) << "the design file changed";
  const h5::Object root = h5::OpenFile(design_, false);
  EXPECT_FALSE(h5::Exists(root, "evaluation"));
}

// Writes a modified copy of the design with `edit` applied through the raw HDF5 API.
std::string Corrupt(const std::string& from, const std::string& to,
                    const std::function<void(const h5::Object&)>& edit) {
  fs::copy_file(from, to);
  const testing::ResealedEdit f(to);
  edit(f);
  return to;
}

TEST_F(EvaluateCli, BadInputIsRejectedAndTheFileLeftUntouched) {
  // Path, expected message fragment, exit code: 3 for a file that is not a readable uavsec design
  // (FileError), 2 for a design whose contents are out of range (InputError).
  std::vector<std::tuple<std::string, std::string, int>> cases;
  const std::string text = (dir_ / "text.h5").string();
  std::ofstream(text) << "plain text";
  cases.emplace_back(text, "not an HDF5 file", 3);
  cases.emplace_back(Corrupt(design_, (dir_ / "no_pu.h5").string(),
                             [](const h5::Object& f) { h5::DeleteLink(f, "p_u_w"); }),
                     "p_u_w", 3);
  cases.emplace_back(Corrupt(design_, (dir_ / "shape.h5").string(),
                             [](const h5::Object& f) {
                               h5::WriteDataset(f, "p_s_w", std::vector<double>(7, 0.1), {7}, "W");
                             }),
                     "p_s_w", 2);
  cases.emplace_back(Corrupt(design_, (dir_ / "nan.h5").string(),
                             [](const h5::Object& f) {
                               std::vector<double> p(120, 0.1);
                               p[3] = std::nan("");
                               h5::WriteDataset(f, "p_u_w", p, {120}, "W");
                             }),
                     "NaN", 2);
  cases.emplace_back(Corrupt(design_, (dir_ / "negative.h5").string(),
                             [](const h5::Object& f) {
                               std::vector<double> p(120, 0.1);
                               p[0] = -1.0;
                               h5::WriteDataset(f, "p_s_w", p, {120}, "W");
                             }),
                     "negative", 2);
  cases.emplace_back(Corrupt(design_, (dir_ / "other.h5").string(),
                             [](const h5::Object& f) {
                               h5::WriteAttribute(f, "format", std::string("uavsec-campaign"));
                             }),
                     "not a uavsec design", 3);
  cases.emplace_back(Corrupt(design_, (dir_ / "badt.h5").string(),
                             [](const h5::Object& f) { h5::WriteAttribute(f, "t_s", 61.3); }),
                     "'t_s'", 2);
  for (const auto& [path, fragment, code] : cases) {
    const std::string before = ReadWhole(path);
    const auto r = RunCli("evaluate " + path + " --samples-per-slot 1000 --quiet");
    EXPECT_EQ(r.exit_code, code) << path << ": " << r.err;
    EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(ReadWhole(path), before) << path;
  }
  const std::string before = ReadWhole(design_);
  for (const std::string& bad :
       {std::string("--samples-per-slot 0"), std::string("--samples-per-slot -5"),
        std::string("--rel-stderr 0"), std::string("--rel-stderr 2"), std::string("--threads 0"),
        std::string("--precision half"), std::string("--isa sse9")}) {
    const auto r = RunCli("evaluate " + design_ + " " + bad + " --quiet");
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
    EXPECT_EQ(ReadWhole(design_), before) << bad;
  }
}

// --precision float where float cannot resolve the UAV's rate (noise -20 dBm: p_U sigma_RSI^2 /
// noise = 1e-8, where float's spread of R_U is its rounding and the z test would call bound (5)
// violated in most slots) is refused with exit 2 in one line naming --precision, before any work:
// the design and its directory are as they were. Double evaluates that design with the bounds
// holding, and float the paper's NP/T design.
TEST_F(EvaluateCli, FloatIsRefusedWhereItCannotResolveTheRates) {
  const std::string weak = (dir_ / "weak.h5").string();
  ASSERT_EQ(
      RunCli("plan --algorithm NP/T --t_s 60 --noise_dbm -20 --quiet --out " + weak).exit_code, 0);
  const auto listing = [&] {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_))
      names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  };
  const std::string before = ReadWhole(weak);
  const std::vector<std::string> files = listing();
  const auto r = RunCli("evaluate " + weak + " --precision float --samples-per-slot 100000");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("--precision float cannot resolve the UAV's rate in slot 1 at 100000 "
                       "samples per slot: its RSI-to-noise ratio"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(ReadWhole(weak), before);
  EXPECT_EQ(listing(), files);
  const auto bound_holds = [](const std::string& path) {
    return h5::ReadIntAttribute(h5::OpenGroup(h5::OpenFile(path, false), "evaluation"),
                                "bound_holds");
  };
  const auto d = RunCli("evaluate " + weak + " --samples-per-slot 100000 --quiet");
  ASSERT_EQ(d.exit_code, 0) << d.err;
  EXPECT_EQ(bound_holds(weak), 1);
  const auto f = RunCli("evaluate " + design_ + " --precision float --samples-per-slot 100000");
  ASSERT_EQ(f.exit_code, 0) << f.err;
  EXPECT_EQ(f.err.find("indicates a bug"), std::string::npos) << f.err;
  EXPECT_EQ(bound_holds(design_), 1);
}

// With 2 or 3 samples per slot the z test means nothing: evaluate says so, records it, and does
// not claim that a bound is violated (a bug).
TEST_F(EvaluateCli, TooFewSamplesMakeTheAuditNotApplicableInsteadOfAViolation) {
  for (const char* samples : {"2", "3"}) {
    const auto r = RunCli("evaluate " + design_ + " --samples-per-slot " + samples);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err.find("indicates a bug"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("bound audit not applicable: the z test needs at least 4096 samples per "
                         "slot, this evaluation drew " +
                         std::string(samples)),
              std::string::npos)
        << r.err;
    const h5::Object g = h5::OpenGroup(h5::OpenFile(design_, false), "evaluation");
    EXPECT_EQ(h5::ReadIntAttribute(g, "audit_applicable"), 0);
    EXPECT_NE(h5::ReadStringAttribute(g, "audit_note").find("4096"), std::string::npos);
    EXPECT_EQ(h5::ReadIntAttribute(g, "slots_violating"), 0);
  }
  ASSERT_EQ(RunCli("evaluate " + design_ + " --samples-per-slot 4096 --quiet").exit_code, 0);
  const h5::Object g = h5::OpenGroup(h5::OpenFile(design_, false), "evaluation");
  EXPECT_EQ(h5::ReadIntAttribute(g, "audit_applicable"), 1);
  EXPECT_EQ(h5::ReadStringAttribute(g, "audit_note"), "");
}

// Under a precision target the file records 0 as the fixed count and how many slots hit the cap
// first, counted here from the file's own per-slot estimates; evaluate warns of them.
TEST_F(EvaluateCli, APrecisionTargetRecordsTheSlotsThatMissedIt) {
  const auto r = RunCli("evaluate " + design_ + " --rel-stderr 1e-3 --max-samples-per-slot 8192");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const h5::Object g = h5::OpenGroup(h5::OpenFile(design_, false), "evaluation");
  const auto column = [&](const char* name) { return h5::ReadDoubleDataset(g, name).data; };
  const std::vector<double> u = column("rate_u_mc"), u_se = column("rate_u_stderr"),
                            e = column("rate_e_mc"), e_se = column("rate_e_stderr"),
                            samples = column("samples");
  int missed = 0;
  for (size_t i = 0; i < u.size(); ++i) {
    if (u_se[i] > 1e-3 * std::abs(u[i]) || e_se[i] > 1e-3 * std::abs(e[i])) {
      ++missed;
      EXPECT_EQ(samples[i], 8192.0) << "slot " << i + 1 << " stopped short of the cap";
    }
  }
  ASSERT_GT(missed, 0) << "the cap is too high for this test";
  EXPECT_EQ(h5::ReadIntAttribute(g, "slots_short_of_target"), missed);
  EXPECT_EQ(h5::ReadIntAttribute(g, "samples_per_slot"), 0);
  EXPECT_EQ(h5::ReadDoubleAttribute(g, "rel_stderr_target"), 1e-3);
  EXPECT_NE(r.err.find("WARNING: " + std::to_string(missed) + " of " + std::to_string(u.size()) +
                       " slots drew --max-samples-per-slot"),
            std::string::npos)
      << r.err;

  const auto loose = RunCli("evaluate " + design_ + " --rel-stderr 0.5 --quiet");
  ASSERT_EQ(loose.exit_code, 0) << loose.err;
  EXPECT_EQ(h5::ReadIntAttribute(h5::OpenGroup(h5::OpenFile(design_, false), "evaluation"),
                                 "slots_short_of_target"),
            0);
  EXPECT_EQ(loose.err, "");
}

// A campaign under a precision target merges and compares: its slots stop at counts of their
// own, so its jobs have no batches to pair and its comparisons are of independent estimates.
// Slots short of the target (counted here from each job's per-slot estimates) are a summary
// column and a warning of merge.
TEST_F(EvaluateCli, ACampaignUnderAPrecisionTargetMergesAndCompares) {
  const std::string campaign = (dir_ / "target.ini").string();
  std::ofstream(campaign) << "[campaign]\nalgorithms = P&T NJ/T\nrel_stderr = 1e-3\n"
                             "max_samples_per_slot = 8192\nflights = 0\n"
                             "[scenario]\nq0_y_m = -20\nqf_y_m = 20\nt_s = 5\n";
  const std::string out = (dir_ / "target").string(), merged = out + ".h5";
  const auto run = RunCli("campaign run " + campaign + " --out " + out + " --quiet");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto merge = RunCli("campaign merge " + out + " --out " + merged + " --quiet");
  ASSERT_EQ(merge.exit_code, 0) << merge.err;
  const h5::Object file = h5::OpenFile(merged, false);
  const std::vector<std::int64_t> column =
      h5::ReadIntDataset(h5::OpenGroup(file, "summary"), "slots_short_of_target");
  ASSERT_EQ(column.size(), 2u);
  std::int64_t total = 0;
  for (int job = 0; job < 2; ++job) {
    const h5::Object g =
        h5::OpenGroup(file, "jobs/job-00000" + std::to_string(job) + "/evaluation");
    EXPECT_EQ(h5::ReadIntAttribute(g, "samples_per_slot"), 0);
    EXPECT_EQ(h5::ReadDoubleAttribute(g, "rel_stderr_target"), 1e-3);
    const auto values = [&](const char* name) { return h5::ReadDoubleDataset(g, name).data; };
    const std::vector<double> u = values("rate_u_mc"), u_se = values("rate_u_stderr"),
                              e = values("rate_e_mc"), e_se = values("rate_e_stderr");
    std::int64_t missed = 0;
    for (size_t i = 0; i < u.size(); ++i) {
      missed += u_se[i] > 1e-3 * std::abs(u[i]) || e_se[i] > 1e-3 * std::abs(e[i]);
    }
    EXPECT_EQ(column[job], missed) << "job " << job;
    total += missed;
  }
  ASSERT_GT(total, 0) << "the cap is too high for this test";
  EXPECT_NE(merge.err.find(std::to_string(total) + " slots of "), std::string::npos) << merge.err;
  EXPECT_NE(merge.err.find("reached max_samples_per_slot before the precision target"),
            std::string::npos)
      << merge.err;
  const auto compare = RunCli("campaign compare " + merged + " --json");
  ASSERT_EQ(compare.exit_code, 0) << compare.err;
  EXPECT_NE(compare.out.find("\"diff_method\": \"independent\""), std::string::npos) << compare.out;
}

// A fixed count and a precision target are alternatives, and the cap belongs to the target: on
// the command line and in a campaign file alike (exit 2, nothing written).
TEST_F(EvaluateCli, AFixedCountAndAPrecisionTargetAreAlternatives) {
  const std::string before = ReadWhole(design_);
  const auto both = RunCli("evaluate " + design_ + " --samples-per-slot 4096 --rel-stderr 0.01");
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_EQ(both.err,
            "uavsec: error: --samples-per-slot and --rel-stderr are alternatives (a fixed count "
            "or a precision target): give one\n");
  const auto cap = RunCli("evaluate " + design_ + " --max-samples-per-slot 4096");
  EXPECT_EQ(cap.exit_code, 2);
  EXPECT_EQ(cap.err,
            "uavsec: error: --max-samples-per-slot caps a precision target: give it with "
            "--rel-stderr\n");
  EXPECT_EQ(ReadWhole(design_), before);
  const std::string campaign = (dir_ / "both.ini").string();
  std::ofstream(campaign) << "[campaign]\nsamples_per_slot = 4096\nrel_stderr = 0.01\n";
  const auto run = RunCli("campaign run " + campaign + " --out " + (dir_ / "out").string());
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(run.err, "uavsec: error: campaign '" + campaign +
                         "' [campaign]: samples_per_slot and rel_stderr are alternatives (a fixed "
                         "count or a precision target): give one\n");
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

// A feasible design whose stored EEs or energy were edited (h5py: checksums intact) is refused
// (exit 3, file unchanged): its evaluation would stand beside a root that contradicts it.
TEST_F(EvaluateCli, RefusesADesignWhoseStoredEesDoNotFollowFromIt) {
  for (const char* name : {"ee_bound_bits_per_j", "ee_exact_bits_per_j", "energy_j_total"}) {
    const std::string edited = Copy(std::string(name) + ".h5");
    const auto python =
        testing::RunH5py({"f = h5py.File('" + edited + "', 'r+')",
                          "f.attrs['" + std::string(name) + "'] *= 1.5", "seal.seal(f)"});
    ASSERT_EQ(python.exit_code, 0) << python.err;
    const std::string before = testing::ReadWhole(edited);
    const auto r = RunCli("evaluate " + edited + " --samples-per-slot 4096 --quiet");
    EXPECT_EQ(r.exit_code, 3) << name;
    EXPECT_NE(r.err.find(std::string(name) + " does not follow from its design"), std::string::npos)
        << r.err;
    EXPECT_EQ(testing::ReadWhole(edited), before);
  }
  ASSERT_EQ(RunCli("evaluate " + Copy("intact.h5") + " --samples-per-slot 4096 --quiet").exit_code,
            0);
}

// Hand-edited designs outside constraints (1)-(4) of the paper (NP/T at T = 60 s: 120 slots of
// 0.5 s, Vmax dt = 20 m, source peak 10^-0.4 W, jamming mean 0.01 W and peak 10^-1.4 W = 0.0398 W)
// are refused with exit 2 naming the constraint and slot; --allow-infeasible evaluates them and
// records design_feasible = 0 with the violations.
TEST_F(EvaluateCli, RefusesInfeasibleDesignsUnlessAllowed) {
  auto edit_vector = [](const char* name, const std::function<void(std::vector<double>*)>& f) {
    return [name, f](const h5::Object& file) {
      h5::DoubleArray a = h5::ReadDoubleDataset(file, name);
      f(&a.data);
      h5::DeleteLink(file, name);
      h5::WriteDataset(file, name, a.data, a.dims, name[0] == 'q' ? "m" : "W");
    };
  };
  struct Case {
    std::string name;
    std::function<void(const h5::Object&)> edit;
    std::string constraint;
    int slot;
  };
  const std::vector<Case> cases = {
      {"watts", edit_vector("p_s_w", [](auto* p) { (*p)[6] = 100.0; }), "source power (3) peak", 7},
      // 10,000 km east at q[50] (row-major N+1 x 2: x of row 50 is element 100).
      {"jump", edit_vector("q_m", [](auto* q) { (*q)[100] += 1e7; }),
       "mobility (1), |q[n] - q[n-1]|", 50},
      // q[N] = q[N-1]: the last step is 0 m and the end point is off qF by the old last step.
      {"end", edit_vector("q_m", [](auto* q) { (*q)[240] = (*q)[238], (*q)[241] = (*q)[239]; }),
       "final point q[N] = qF (2), distance from qF", 120},
      {"mean", edit_vector("p_u_w", [](auto* p) { std::fill(p->begin(), p->end(), 0.02); }),
       "jamming power (4) mean", 0},
      {"negative", edit_vector("p_s_w", [](auto* p) { (*p)[3] = -0.01; }),
       "source power (3) non-negative", 4},
  };
  for (const Case& c : cases) {
    const std::string path = Corrupt(design_, (dir_ / (c.name + ".h5")).string(), c.edit);
    const std::string before = ReadWhole(path);
    auto r = RunCli("evaluate " + path + " --samples-per-slot 1000 --quiet");
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.err;
    const std::string where =
        c.constraint + (c.slot > 0 ? " in slot " + std::to_string(c.slot) : ":");
    EXPECT_NE(r.err.find("is infeasible: " + where), std::string::npos) << c.name << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(ReadWhole(path), before) << c.name;

    r = RunCli("evaluate " + path + " --samples-per-slot 1000 --allow-infeasible --quiet");
    if (c.name == "negative") {
      // The rates of a negative power are undefined: refused even so.
      EXPECT_EQ(r.exit_code, 2) << r.err;
      EXPECT_NE(r.err.find("source power (3) non-negative in slot 4: -0.01 W < 0 W"),
                std::string::npos)
          << r.err;
      EXPECT_EQ(ReadWhole(path), before);
      continue;
    }
    ASSERT_EQ(r.exit_code, 0) << c.name << ": " << r.err;
    const h5::Object root = h5::OpenFile(path, false);
    const h5::Object g = h5::OpenGroup(root, "evaluation");
    EXPECT_EQ(h5::ReadIntAttribute(g, "design_feasible"), 0) << c.name;
    EXPECT_GE(h5::ReadIntAttribute(g, "n_violations"), 1) << c.name;
    EXPECT_EQ(h5::ReadStringDataset(g, "violation_constraint").front(), c.constraint);
    EXPECT_EQ(h5::ReadIntDataset(g, "violation_slot").front(), c.slot);
    if (c.name == "watts") {
      EXPECT_EQ(h5::ReadDoubleDataset(g, "violation_value").data.front(), 100.0);
      EXPECT_NEAR(h5::ReadDoubleDataset(g, "violation_limit").data.front(), std::pow(10.0, -0.4),
                  1e-15);
    }
    if (c.name == "jump") {
      EXPECT_GT(h5::ReadDoubleDataset(g, "violation_value").data.front(), 1e7 - 20.0);
      EXPECT_EQ(h5::ReadDoubleDataset(g, "violation_limit").data.front(), 20.0);
    }
    if (c.name == "mean") {
      EXPECT_NEAR(h5::ReadDoubleDataset(g, "violation_value").data.front(), 0.02, 1e-15);
      EXPECT_NEAR(h5::ReadDoubleDataset(g, "violation_limit").data.front(), 0.01, 1e-15);
    }
  }
}

// A point 1e100 m east (q[50] of NP/T at T = 60 s): --allow-infeasible records the steps to and
// from it as they are, |q[50] - q[49]| and |q[51] - q[50]| (std::hypot of the file's
// coordinates), not inf. Points +-1.7e308 m apart are a step beyond the largest double: refused.
// So is a point 1e150 m east: its steps and speeds are finite, but the propulsion power (8) grows
// with the cube of the speed, and (1e150)^3 overflows a double: the energy would be inf.
TEST_F(EvaluateCli, AFarOffPointIsRecordedWithItsFiniteViolation) {
  std::vector<double> q;
  const std::string far = Corrupt(design_, (dir_ / "far.h5").string(), [&](const h5::Object& f) {
    h5::DoubleArray a = h5::ReadDoubleDataset(f, "q_m");
    a.data[100] += 1e100;  // row-major N+1 x 2: x of row 50
    q = a.data;
    h5::WriteDataset(f, "q_m", a.data, a.dims, "m");
  });
  auto r = RunCli("evaluate " + far + " --samples-per-slot 1000 --allow-infeasible --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const h5::Object root = h5::OpenFile(far, false);
  const h5::Object g = h5::OpenGroup(root, "evaluation");
  EXPECT_EQ(h5::ReadIntAttribute(g, "design_feasible"), 0);
  EXPECT_EQ(h5::ReadIntDataset(g, "violation_slot"), (std::vector<std::int64_t>{50, 51}));
  const std::vector<double> value = h5::ReadDoubleDataset(g, "violation_value").data;
  ASSERT_EQ(value.size(), 2u);
  EXPECT_DOUBLE_EQ(value[0], std::hypot(q[100] - q[98], q[101] - q[99]));
  EXPECT_DOUBLE_EQ(value[1], std::hypot(q[102] - q[100], q[103] - q[101]));
  EXPECT_GT(value[0], 0.99e100);

  const std::string beyond =
      Corrupt(design_, (dir_ / "beyond.h5").string(), [](const h5::Object& f) {
        h5::DoubleArray a = h5::ReadDoubleDataset(f, "q_m");
        a.data[100] = 1.7e308, a.data[102] = -1.7e308;  // |q[51] - q[50]| > 3.4e308
        h5::WriteDataset(f, "q_m", a.data, a.dims, "m");
      });
  const std::string before = ReadWhole(beyond);
  r = RunCli("evaluate " + beyond + " --samples-per-slot 1000 --allow-infeasible --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("mobility (1), |q[n] - q[n-1]| in slot 51: inf m > 20 m: beyond the "
                       "largest double"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(ReadWhole(beyond), before);

  const std::string cubed = Corrupt(design_, (dir_ / "cubed.h5").string(), [](const h5::Object& f) {
    h5::DoubleArray a = h5::ReadDoubleDataset(f, "q_m");
    a.data[100] += 1e150;
    h5::WriteDataset(f, "q_m", a.data, a.dims, "m");
  });
  const std::string cubed_before = ReadWhole(cubed);
  r = RunCli("evaluate " + cubed + " --samples-per-slot 1000 --allow-infeasible --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("the propulsion energy (8) is inf J: beyond the largest double, it cannot "
                       "be recorded, even with --allow-infeasible"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(ReadWhole(cubed), cubed_before);
}

// A truth model: the fading drawn differs from the paper's, the bound failing is a finding
// printed on stderr (exit 0), and the evaluation group records the truth keys and the findings;
// the file conforms to the declared format.
TEST_F(EvaluateCli, UnderATruthModelTheFailingBoundIsARecordedFinding) {
  const auto r =
      RunCli("evaluate " + design_ +
             " --samples-per-slot 5000 --flights 100 --truth_su_k_db -10 --truth_se_m 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("finding under the truth model (S-U Rician K = -10 dB; S-E Nakagami m = 2)"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("indicates a bug"), std::string::npos) << r.err;
  {
    const h5::Object root = h5::OpenFile(design_, false);
    const h5::Object g = h5::OpenGroup(root, "evaluation");
    EXPECT_EQ(h5::ReadDoubleAttribute(g, "truth_su_k_db"), -10.0);
    EXPECT_EQ(h5::ReadDoubleAttribute(g, "truth_se_m"), 2.0);
    EXPECT_FALSE(h5::HasAttribute(g, "truth_kappa"));
    EXPECT_EQ(h5::ReadStringAttribute(g, "truth_model"),
              "S-U Rician K = -10 dB; S-E Nakagami m = 2");
    // K = -10 dB: the S-U link fades nearly like Rayleigh, so (5) fails where the loop
    // interference is weak; its part of the bound EE overstates the truth. (The whole bound EE
    // need not: (6) is loose under Nakagami m = 2.)
    const std::vector<std::int64_t> slots = h5::ReadIntDataset(g, "finding_slots_u");
    EXPECT_GT(slots.size(), 10u);
    for (std::int64_t n : slots) EXPECT_TRUE(n >= 1 && n <= 120) << n;
    EXPECT_TRUE(h5::ReadIntDataset(g, "finding_slots_e").empty());
    EXPECT_GT(h5::ReadDoubleAttribute(g, "ee_bound_excess_u_bits_per_j"),
              h5::ReadDoubleAttribute(g, "ee_bound_excess_u_ci95"));
    EXPECT_DOUBLE_EQ(h5::ReadDoubleAttribute(g, "ee_bound_excess_bits_per_j"),
                     h5::ReadDoubleAttribute(g, "ee_bound_bits_per_j") -
                         h5::ReadDoubleAttribute(g, "ee_ergodic_bits_per_j"));
  }
  const auto check = RunCli("info --check " + design_);
  EXPECT_EQ(check.exit_code, 0) << check.out << check.err;
  // An uncertain E: the EE per position and its distribution, recorded and conforming.
  const auto e = RunCli("evaluate " + design_ +
                        " --samples-per-slot 4096 --flights 0 --truth_eve_radius_m 80 "
                        "--eve-positions 5");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  EXPECT_NE(e.err.find("over 5 positions of E: EE mean"), std::string::npos) << e.err;
  {
    const h5::Object root = h5::OpenFile(design_, false);
    const h5::Object g = h5::OpenGroup(root, "evaluation");
    EXPECT_EQ(h5::ReadDoubleDataset(g, "eve_ee_bits_per_j").dims, std::vector<std::uint64_t>{5});
    EXPECT_EQ(h5::ReadIntAttribute(g, "eve_positions"), 5);
    EXPECT_LE(h5::ReadDoubleAttribute(g, "eve_ee_q05_ci95_low"),
              h5::ReadDoubleAttribute(g, "eve_ee_q05_bits_per_j"));
  }
  const auto check_e = RunCli("info --check " + design_);
  EXPECT_EQ(check_e.exit_code, 0) << check_e.out << check_e.err;
  // Re-evaluating under the paper's model drops every truth object.
  ASSERT_EQ(RunCli("evaluate " + design_ + " --samples-per-slot 5000 --quiet").exit_code, 0);
  double paper_ee = 0;
  {
    const h5::Object root = h5::OpenFile(design_, false);
    const h5::Object g = h5::OpenGroup(root, "evaluation");
    EXPECT_FALSE(h5::HasAttribute(g, "truth_model"));
    EXPECT_FALSE(h5::HasAttribute(g, "truth_su_k_db"));
    EXPECT_FALSE(h5::Exists(g, "finding_slots_u"));
    paper_ee = h5::ReadDoubleAttribute(g, "ee_ergodic_bits_per_j");
  }
  // The paper words of campaign files name the paper's model on the command line too.
  ASSERT_EQ(RunCli("evaluate " + design_ +
                   " --samples-per-slot 5000 --quiet --truth_su_k_db LoS --truth_se_m paper")
                .exit_code,
            0);
  const h5::Object root = h5::OpenFile(design_, false);
  const h5::Object g = h5::OpenGroup(root, "evaluation");
  EXPECT_FALSE(h5::HasAttribute(g, "truth_model"));
  EXPECT_EQ(h5::ReadDoubleAttribute(g, "ee_ergodic_bits_per_j"), paper_ee);
}

TEST_F(EvaluateCli, BadTruthKeysAreRejectedInOneLineWithTheFileUntouched) {
  const std::string before = ReadWhole(design_);
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {"--truth_su_k_db 60",
            "truth key 'truth_su_k_db' = 60 is out of range: must be in "
            "[-50, 50]"},
           {"--truth_se_m 0.7",
            "truth key 'truth_se_m' = 0.7 is out of range: must be in [0.5, "
            "20] in steps of 0.5"},
           {"--truth_se_m 2 --truth_se_k_db 3", "give at most one"},
           {"--truth_kappa abc",
            "--truth_kappa: truth key 'truth_kappa' = 'abc' is not a number in [2, 6] or paper "
            "(the paper's model)"},
           {"--truth_su_k_db nan",
            "truth key 'truth_su_k_db' = nan is out of range: must be in "
            "[-50, 50]"},
           {"--truth_su_k_db Rayleigh", "is not a number in [-50, 50] or paper, LoS"},
           {"--truth_eve_radius_m 500", "truth_eve_radius_m"},
           {"--truth_se_m 2 --precision float", "precision = float is not available"},
           {"--truth_eve_radius_m 50 --eve-positions 1", "--eve-positions = 1 must be"},
           {"--eve-positions 5",
            "--eve-positions draws E's positions only under "
            "--truth_eve_radius_m > 0"},
       }) {
    const auto r = RunCli("evaluate " + design_ + " --samples-per-slot 1000 " + args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  EXPECT_EQ(ReadWhole(design_), before);
}

}  // namespace
}  // namespace uavsec
