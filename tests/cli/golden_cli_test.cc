#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "support/run_cli.h"
#include "uavsec/h5/hdf5_interface.h"

namespace uavsec {
namespace {

namespace fs = std::filesystem;
using testing::RunCli;
using testing::SourcePath;

// One job of the golden campaign: its point and algorithm, and the numbers it is pinned by.
struct GoldenRow {
  double t_s;
  std::string algorithm;
  double ee_bound_bits_per_j;    // the design's objective (9), bounds (16)-(17)
  double ee_exact_bits_per_j;    // the closed-form ergodic EE (via E1)
  double ee_ergodic_bits_per_j;  // its Monte Carlo estimate with the campaign's seed
  double ee_ergodic_stderr;
};

constexpr const char* kResultsTrue = "tests/golden/results_true.txt";
constexpr const char* kHeader =
    "# t_s algorithm ee_bound_bits_per_j ee_exact_bits_per_j ee_ergodic_bits_per_j "
    "ee_ergodic_stderr";

std::vector<GoldenRow> ReadResultsTrue(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << "cannot read " << path;
  std::vector<GoldenRow> rows;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    GoldenRow r;
    fields >> r.t_s >> r.algorithm >> r.ee_bound_bits_per_j >> r.ee_exact_bits_per_j >>
        r.ee_ergodic_bits_per_j >> r.ee_ergodic_stderr;
    EXPECT_TRUE(fields) << "bad line in " << path << ": " << line;
    rows.push_back(r);
  }
  return rows;
}

// Golden regression (OpenMC's results_true pattern): the small campaign tests/golden/golden.ini
// (8 jobs, seconds) is run and merged, and every job's bound EE, exact EE and seeded Monte Carlo
// EE must equal tests/golden/results_true.txt within 1e-6 relative. That tolerance leaves room
// for rounding that differs between machines (libm, the kernel's instruction set, FMA
// contraction), which the planner's iterations amplify beyond the last digits, but catches a
// change of the planner, the rates, the energy model or the sampler: BCD stops at a 1e-4
// fractional EE increase, so a different path moves the EE by about that much.
//
// The values were produced once by this code, then checked against independent truth, and the
// same checks run here on every run: the Monte Carlo EE agrees with the closed-form EE within 5
// standard errors (it did within 1.3 when the file was made), the bound EE never exceeds the
// exact EE (the bounds (16)-(17) are a lower bound), and P&T's bound EE is at least every
// benchmark's at each point (P&T starts from the benchmarks' designs).
//
// To regenerate after a deliberate change of results, and then review the diff:
//   UAVSEC_REGENERATE_GOLDEN=1 build/tests/cli_test --gtest_filter=Golden.*
TEST(Golden, SmallCampaignReproducesResultsTrue) {
  const fs::path dir = fs::temp_directory_path() / ("uavsec_golden_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string campaign = (dir / "campaign").string(), merged = (dir / "merged.h5").string();
  auto r = RunCli("campaign run " + SourcePath("tests/golden/golden.ini") + " --out " + campaign +
                  " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunCli("campaign merge " + campaign + " --out " + merged + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;

  std::vector<GoldenRow> rows;
  {
    const h5::Object jobs = h5::OpenGroup(h5::OpenFile(merged, false), "jobs");
    for (const std::string& name : h5::ListChildren(jobs)) {
      const h5::Object job = h5::OpenGroup(jobs, name);
      const h5::Object evaluation = h5::OpenGroup(job, "evaluation");
      rows.push_back({h5::ReadDoubleAttribute(job, "t_s"),
                      h5::ReadStringAttribute(job, "algorithm"),
                      h5::ReadDoubleAttribute(job, "ee_bound_bits_per_j"),
                      h5::ReadDoubleAttribute(job, "ee_exact_bits_per_j"),
                      h5::ReadDoubleAttribute(evaluation, "ee_ergodic_bits_per_j"),
                      h5::ReadDoubleAttribute(evaluation, "ee_ergodic_stderr")});
    }
  }
  fs::remove_all(dir);
  ASSERT_EQ(rows.size(), 8u);

  // The independent checks.
  std::map<double, double> pt_bound;
  for (const GoldenRow& g : rows) {
    if (g.algorithm == "P&T") pt_bound[g.t_s] = g.ee_bound_bits_per_j;
  }
  for (const GoldenRow& g : rows) {
    const std::string where = g.algorithm + " T=" + std::to_string(g.t_s);
    EXPECT_GT(g.ee_ergodic_stderr, 0.0) << where;
    EXPECT_NEAR(g.ee_ergodic_bits_per_j, g.ee_exact_bits_per_j, 5.0 * g.ee_ergodic_stderr) << where;
    EXPECT_LE(g.ee_bound_bits_per_j, g.ee_exact_bits_per_j) << where;
    EXPECT_GE(pt_bound.at(g.t_s), g.ee_bound_bits_per_j) << where;
  }

  const std::string path = SourcePath(kResultsTrue);
  if (const char* regenerate = std::getenv("UAVSEC_REGENERATE_GOLDEN"); regenerate) {
    std::ofstream out(path);
    out << "# Golden results of tests/golden/golden.ini; see tests/cli/golden_cli_test.cc.\n"
        << kHeader << "\n";
    out.precision(17);
    for (const GoldenRow& g : rows) {
      out << g.t_s << " " << g.algorithm << " " << g.ee_bound_bits_per_j << " "
          << g.ee_exact_bits_per_j << " " << g.ee_ergodic_bits_per_j << " " << g.ee_ergodic_stderr
          << "\n";
    }
    GTEST_SKIP() << "regenerated " << path;
  }
  const std::vector<GoldenRow> truth = ReadResultsTrue(path);
  ASSERT_EQ(truth.size(), rows.size()) << path;
  const auto near = [](double value, double expected) {
    return std::abs(value - expected) <= 1e-6 * std::abs(expected);
  };
  for (size_t i = 0; i < rows.size(); ++i) {
    const GoldenRow &g = rows[i], &t = truth[i];
    const std::string where =
        "row " + std::to_string(i) + ": " + t.algorithm + " T=" + std::to_string(t.t_s);
    EXPECT_EQ(std::tie(g.t_s, g.algorithm), std::tie(t.t_s, t.algorithm)) << where;
    EXPECT_PRED2(near, g.ee_bound_bits_per_j, t.ee_bound_bits_per_j) << where;
    EXPECT_PRED2(near, g.ee_exact_bits_per_j, t.ee_exact_bits_per_j) << where;
    EXPECT_PRED2(near, g.ee_ergodic_bits_per_j, t.ee_ergodic_bits_per_j) << where;
    EXPECT_PRED2(near, g.ee_ergodic_stderr, t.ee_ergodic_stderr) << where;
  }
}

}  // namespace
}  // namespace uavsec
