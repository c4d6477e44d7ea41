// Drives `uavsec plan` and `uavsec info`: the design file contract and its atomic publication.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "support/run_cli.h"
#include "uavsec/h5/hdf5_interface.h"
#include "uavsec/io/design_file.h"
#include "uavsec/model/scenario.h"
#include "uavsec/plan/planner.h"

namespace uavsec {
namespace {

namespace fs = std::filesystem;
using testing::RunCli;

fs::path TempDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("uavsec_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(PlanCli, WritesTheDesignFileContract) {
  const fs::path dir = TempDir("plan");
  const std::string out = (dir / "design.h5").string();
  const auto r = RunCli("plan --algorithm NJ/T --t_s 60 --quiet --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << "--quiet prints nothing: " << r.err;
  const h5::Object root = h5::OpenFile(out, false);
  EXPECT_EQ(h5::ReadStringAttribute(root, "format"), "uavsec-design");
  EXPECT_EQ(h5::ReadIntAttribute(root, "format_version"), kDesignFormatVersion);
  EXPECT_EQ(h5::ReadStringAttribute(root, "algorithm"), "NJ/T");
  EXPECT_EQ(h5::ReadDoubleAttribute(root, "t_s"), 60.0);
  EXPECT_EQ(h5::ReadIntAttribute(root, "n_slots"), 120);
  for (const auto& [name, rows] : std::vector<std::pair<std::string, std::uint64_t>>{
           {"q_m", 121}, {"p_s_w", 120}, {"p_u_w", 120}, {"speed_mps", 120}, {"energy_j", 120}}) {
    EXPECT_EQ(h5::ReadDoubleDataset(root, name).dims.front(), rows) << name;
  }
  EXPECT_EQ(h5::ReadDoubleDataset(root, "q_m").dims.back(), 2u);
  for (const char* a :
       {"ee_bound_bits_per_j", "energy_j_total", "secrecy_bits_bound", "solve_time_s"}) {
    EXPECT_GT(h5::ReadDoubleAttribute(root, a), 0.0) << a;
  }
  EXPECT_EQ(h5::ReadIntAttribute(root, "converged"), 1);
  // Consistency of the contract: EE = secrecy bits / energy, and the energy is the dataset's sum.
  EXPECT_NEAR(h5::ReadDoubleAttribute(root, "ee_bound_bits_per_j"),
              h5::ReadDoubleAttribute(root, "secrecy_bits_bound") /
                  h5::ReadDoubleAttribute(root, "energy_j_total"),
              1e-9);
  double energy = 0.0;
  for (double e : h5::ReadDoubleDataset(root, "energy_j").data) energy += e;
  EXPECT_NEAR(energy, h5::ReadDoubleAttribute(root, "energy_j_total"), 1e-6);
  // Reading it back gives a feasible design of the same scenario.
  const DesignFile read = ReadDesignFile(out);
  EXPECT_EQ(read.algorithm, "NJ/T");
  EXPECT_TRUE(read.defaulted.empty());
  EXPECT_EQ(FeasibilityViolation(read.scenario, read.design), "");

  const auto info = RunCli("info " + out);
  EXPECT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NE(info.out.find("uavsec-design"), std::string::npos);
  EXPECT_NE(info.out.find("q_m"), std::string::npos);
  fs::remove_all(dir);
}

// eve_radius_m: a robust design records the radius, its guarantee and the dense search's worst
// position (inside the disc, never below the guarantee; the nominal E no better than the worst);
// without a radius, or at 0, none of these is stored (the files of uavsec before the key). The
// radius is range-checked and refused by P&T-exact, each in one line with exit 2; `scenario show`
// prints the key.
TEST(PlanCli, RecordsTheGuaranteeOverTheEavesdroppersDisc) {
  const fs::path dir = TempDir("plan_robust");
  const std::string hop = " --t_s 30 --dt_s 1 --q0_y_m -300 --qf_y_m 300 --quiet --out ";
  const std::string robust = (dir / "robust.h5").string(), zero = (dir / "zero.h5").string();
  auto r = RunCli("plan --algorithm NP/T --eve_radius_m 40" + hop + robust);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  {
    const h5::Object root = h5::OpenFile(robust, false);
    EXPECT_EQ(h5::ReadDoubleAttribute(root, "eve_radius_m"), 40.0);
    const double worst = h5::ReadDoubleAttribute(root, "ee_bound_worst_bits_per_j");
    const double at_worst = h5::ReadDoubleAttribute(root, "ee_bound_at_worst_bits_per_j");
    EXPECT_GT(worst, 0.0);
    EXPECT_GE(at_worst, worst);
    EXPECT_GE(h5::ReadDoubleAttribute(root, "ee_bound_bits_per_j"), at_worst);
    EXPECT_LE(std::hypot(h5::ReadDoubleAttribute(root, "eve_worst_x_m") - 200.0,
                         h5::ReadDoubleAttribute(root, "eve_worst_y_m")),
              40.0 * (1 + 1e-12));
    EXPECT_EQ(ReadDesignFile(robust).scenario.eve_radius_m, 40.0);
  }
  ASSERT_EQ(RunCli("plan --algorithm NP/T --eve_radius_m 0" + hop + zero).exit_code, 0);
  {
    const h5::Object root = h5::OpenFile(zero, false);
    for (const char* name : {"eve_radius_m", "ee_bound_worst_bits_per_j", "eve_worst_x_m",
                             "eve_worst_y_m", "ee_bound_at_worst_bits_per_j"}) {
      EXPECT_FALSE(h5::HasAttribute(root, name)) << name;
    }
  }
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {"NP/T --eve_radius_m 199.5",
            "'eve_radius_m' = 199.5 is out of range: must be <= "
            "|wE| - 1 = 199 m"},
           {"NP/T --eve_radius_m -1", "'eve_radius_m' = -1 is out of range: must be in [0, "},
           {"'P&T-exact' --eve_radius_m 10", "P&T-exact plans for a known eavesdropper"}}) {
    r = RunCli("plan --algorithm " + args + hop + (dir / "x.h5").string());
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
    EXPECT_FALSE(fs::exists(dir / "x.h5"));
  }
  const auto show = RunCli("scenario show --eve_radius_m 25");
  ASSERT_EQ(show.exit_code, 0) << show.err;
  EXPECT_NE(show.out.find("eve_radius_m     = 25 "), std::string::npos) << show.out;
  fs::remove_all(dir);
}

// P&T records every start (five own, three benchmark designs), which won, the termination and
// the block diagnostics; --max-iterations 1 ends as max_iterations with converged = 0.
TEST(PlanCli, RecordsEveryStartTheTerminationAndTheBlockDiagnostics) {
  const fs::path dir = TempDir("plan_starts");
  const std::string out = (dir / "design.h5").string();
  auto r = RunCli("plan --algorithm P\\&T --t_s 60 --threads 2 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("(converged)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("plan: termination: fractional EE increase"), std::string::npos) << r.err;
  {
    const h5::Object root = h5::OpenFile(out, false);
    EXPECT_EQ(h5::ReadStringAttribute(root, "termination"), "converged");
    EXPECT_EQ(h5::ReadIntAttribute(root, "converged"), 1);
    EXPECT_EQ(h5::ReadIntAttribute(root, "ceres_failure"), 0);
    EXPECT_GT(h5::ReadIntAttribute(root, "ceres_convergence"), 0);
    // Every counter is the one of the same plan made in this process (designs do not depend on
    // the thread count): each is written under its own name.
    PlannerOptions options;
    options.threads = 2;
    const PlanSummary summary =
        Plan(MakeScenario({{"t_s", 60.0}}), Algorithm::kPowerAndTrajectory, options).summary;
    const BlockDiagnostics& d = summary.diagnostics;
    for (const auto& [a, value] : std::vector<std::pair<const char*, int>>{
             {"ceres_convergence", d.ceres_convergence},
             {"ceres_no_convergence", d.ceres_no_convergence},
             {"jamming_sca_cap_hits", d.jamming_sca_cap_hits},
             {"multiplier_cap_hits", d.multiplier_cap_hits},
             {"penalty_stage_cap_hits", d.penalty_stage_cap_hits},
             {"dinkelbach_cap_hits", d.dinkelbach_cap_hits},
             {"trajectory_steps_rejected", d.trajectory_steps_rejected},
             {"penalty_stages", summary.penalty_stages},
             {"iterations", summary.iterations},
             {"jamming_sca_iterations", summary.jamming_sca_iterations},
             {"dinkelbach_iterations", summary.dinkelbach_iterations},
             {"ceres_iterations", summary.ceres_iterations}}) {
      EXPECT_EQ(h5::ReadIntAttribute(root, a), value) << a;
    }
    EXPECT_EQ(h5::ReadDoubleAttribute(root, "max_restoration_blend"), d.max_restoration_blend);
    const h5::Object starts = h5::OpenGroup(root, "starts");
    const auto names = h5::ReadStringDataset(starts, "name");
    const auto kinds = h5::ReadStringDataset(starts, "kind");
    const auto ee = h5::ReadDoubleDataset(starts, "ee_bound_bits_per_j").data;
    ASSERT_EQ(names.size(), 8u);
    ASSERT_EQ(kinds.size(), 8u);
    EXPECT_EQ(h5::ReadDoubleDataset(starts, "ee_exact_bits_per_j").data.size(), 8u);
    EXPECT_EQ(h5::ReadIntDataset(starts, "iterations").size(), 8u);
    for (const std::string& t : h5::ReadStringDataset(starts, "termination")) {
      EXPECT_EQ(t, "converged");
    }
    EXPECT_EQ(std::count(kinds.begin(), kinds.end(), "own"), 5);
    EXPECT_EQ(std::count(kinds.begin(), kinds.end(), "benchmark"), 3);
    // The winner is the start with the largest bound EE, which is the design's.
    const size_t best = std::max_element(ee.begin(), ee.end()) - ee.begin();
    EXPECT_EQ(h5::ReadStringAttribute(root, "winning_start"), names[best]);
    EXPECT_EQ(h5::ReadStringAttribute(root, "winning_start_kind"), kinds[best]);
    EXPECT_EQ(h5::ReadStringAttribute(root, "initial_trajectory"), names[best]);
    EXPECT_NEAR(ee[best], h5::ReadDoubleAttribute(root, "ee_bound_bits_per_j"), 1e-9 * ee[best]);
    double own = 0.0, benchmark = 0.0;
    for (size_t i = 0; i < ee.size(); ++i)
      (kinds[i] == "own" ? own : benchmark) = std::max(kinds[i] == "own" ? own : benchmark, ee[i]);
    EXPECT_EQ(h5::ReadDoubleAttribute(root, "own_best_ee_bound_bits_per_j"), own);
    EXPECT_EQ(h5::ReadDoubleAttribute(root, "benchmark_start_best_ee_bound_bits_per_j"), benchmark);
  }
  fs::remove(out);
  r = RunCli("plan --algorithm NJ/T --t_s 60 --max-iterations 1 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("(max_iterations)"), std::string::npos) << r.err;
  const h5::Object root = h5::OpenFile(out, false);
  EXPECT_EQ(h5::ReadStringAttribute(root, "termination"), "max_iterations");
  EXPECT_EQ(h5::ReadIntAttribute(root, "converged"), 0);
  EXPECT_EQ(h5::ReadStringAttribute(root, "termination_message").rfind("iteration cap reached", 0),
            0u);
  fs::remove_all(dir);
}

TEST(PlanCli, ProgressGoesToStderr) {
  const fs::path dir = TempDir("plan_progress");
  const auto r = RunCli("plan --algorithm NP/T --t_s 60 --out " + (dir / "d.h5").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("iteration"), std::string::npos);
  EXPECT_TRUE(r.out.empty());
  fs::remove_all(dir);
}

TEST(PlanCli, BadInputLeavesNoFile) {
  const fs::path dir = TempDir("plan_bad");
  const std::string out = (dir / "design.h5").string();
  // Bad options and scenarios exit 2 (InputError); an output directory that does not exist, 3
  // (FileError).
  for (const auto& [args, code] : std::vector<std::pair<std::string, int>>{
           {"--algorithm PT --out " + out, 2},
           {"--algorithm P\\&T --t_s 30 --out " + out, 2},
           {"--algorithm NJ/T --out " + out + " --threads 0", 2},
           {"--algorithm NJ/T", 2},
           {"--algorithm NJ/T --out /nonexistent_dir/d.h5", 3}}) {
    const auto r = RunCli("plan " + args);
    EXPECT_EQ(r.exit_code, code) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
  EXPECT_TRUE(fs::is_empty(dir));
  fs::remove_all(dir);
}

TEST(PlanCli, AKilledRunLeavesNoDesignFile) {
  const fs::path dir = TempDir("plan_kill");
  const std::string out = (dir / "design.h5").string();
  const pid_t child = ::fork();
  if (child == 0) {
    ::execl(UAVSEC_CLI, UAVSEC_CLI, "plan", "--algorithm", "P&T", "--t_s", "160", "--quiet",
            "--out", out.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the plan finished before it was killed";
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

TEST(InfoCli, RejectsFilesThatAreNotUavsecFiles) {
  const fs::path dir = TempDir("info");
  const std::string text = (dir / "x.h5").string();
  std::ofstream(text) << "not hdf5";
  auto r = RunCli("info " + text);
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("not an HDF5 file"), std::string::npos) << r.err;
  r = RunCli("info " + (dir / "missing.h5").string());
  EXPECT_EQ(r.exit_code, 3);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace uavsec
