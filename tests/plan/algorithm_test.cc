// The algorithm registry: its rows are consistent, the planner does what each row says, and
// planning a point's algorithms once (PlanEach, campaigns) gives the designs of planning each
// alone.
#include <gtest/gtest.h>

#include <cstring>
#include <map>
#include <set>

#include "support/run_cli.h"
#include "uavsec/error.h"
#include "uavsec/io/formats.h"
#include "uavsec/plan/planner.h"

namespace uavsec {
namespace {

bool SameBits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0;
}

void ExpectSameDesign(const Design& a, const Design& b, const std::string& what) {
  EXPECT_TRUE(SameBits(a.q_m, b.q_m)) << what << ": q_m";
  EXPECT_TRUE(SameBits(a.p_s_w, b.p_s_w)) << what << ": p_s_w";
  EXPECT_TRUE(SameBits(a.p_u_w, b.p_u_w)) << what << ": p_u_w";
}

void ExpectSameSummary(const PlanSummary& a, const PlanSummary& b, const std::string& what) {
  EXPECT_EQ(a.iterations, b.iterations) << what;
  EXPECT_EQ(a.termination, b.termination) << what;
  EXPECT_EQ(a.termination_message, b.termination_message) << what;
  EXPECT_EQ(a.converged, b.converged) << what;
  EXPECT_EQ(a.start, b.start) << what;
  EXPECT_EQ(a.ee_history_bits_per_j, b.ee_history_bits_per_j) << what;
  EXPECT_EQ(a.jamming_sca_iterations, b.jamming_sca_iterations) << what;
  EXPECT_EQ(a.dinkelbach_iterations, b.dinkelbach_iterations) << what;
  EXPECT_EQ(a.penalty_stages, b.penalty_stages) << what;
  EXPECT_EQ(a.ceres_iterations, b.ceres_iterations) << what;
  EXPECT_EQ(a.diagnostics.Abnormal(), b.diagnostics.Abnormal()) << what;
  EXPECT_EQ(a.diagnostics.trajectory_steps_rejected, b.diagnostics.trajectory_steps_rejected);
  EXPECT_EQ(a.diagnostics.max_restoration_blend, b.diagnostics.max_restoration_blend) << what;
  ASSERT_EQ(a.starts.size(), b.starts.size()) << what;
  for (size_t i = 0; i < a.starts.size(); ++i) {
    const StartRecord &x = a.starts[i], &y = b.starts[i];
    EXPECT_EQ(x.name, y.name) << what;
    EXPECT_EQ(x.kind, y.kind) << what << " " << x.name;
    EXPECT_EQ(x.ee_bound_bits_per_j, y.ee_bound_bits_per_j) << what << " " << x.name;
    EXPECT_EQ(x.ee_exact_bits_per_j, y.ee_exact_bits_per_j) << what << " " << x.name;
    EXPECT_EQ(x.iterations, y.iterations) << what << " " << x.name;
    EXPECT_EQ(x.termination, y.termination) << what << " " << x.name;
    EXPECT_EQ(x.termination_message, y.termination_message) << what << " " << x.name;
  }
}

TEST(AlgorithmRegistry, RowsAreConsistent) {
  const std::vector<AlgorithmInfo>& all = Algorithms();
  std::set<std::string> names;
  std::set<Algorithm> ids;
  for (const AlgorithmInfo& a : all) {
    EXPECT_TRUE(names.insert(a.name).second) << a.name << " twice";
    EXPECT_TRUE(ids.insert(a.id).second) << a.name << ": id twice";
    EXPECT_EQ(ParseAlgorithm(a.name), a.id);
    EXPECT_EQ(&Info(a.id), &a);
    EXPECT_NE(AlgorithmNameList().find(a.name), std::string::npos) << a.name;
    EXPECT_FALSE(a.description.empty()) << a.name;
    EXPECT_GT(a.planning_ms_per_slot, 0.0) << a.name;
    // An algorithm plans, optimizes something, jams only if p_U may be positive, and a
    // refinement refines exactly one design.
    EXPECT_NE(a.plan, nullptr) << a.name;
    EXPECT_TRUE(a.source_power_block || a.jamming_block || a.trajectory_block) << a.name;
    if (a.jamming_block) {
      EXPECT_TRUE(a.jams) << a.name;
    }
    if (a.plan == RefineExactly) {
      EXPECT_EQ(a.starts_from.size(), 1u);
    }
    EXPECT_EQ(a.role == ComparisonRole::kReference, !a.compared_with.empty()) << a.name;
    for (Algorithm b : a.compared_with) EXPECT_NE(b, a.id) << a.name << " against itself";
    // Prerequisites come first in the planning order: no cycles.
    std::vector<Algorithm> with = a.starts_from;
    with.push_back(a.id);
    const std::vector<Algorithm> order = PlanningOrder(with);
    ASSERT_EQ(order.size(), with.size()) << a.name;
    EXPECT_EQ(order.back(), a.id) << a.name;
  }
  // Every enumerator has its row (the enum's last one is kPowerAndTrajectoryExact).
  EXPECT_EQ(all.size(), static_cast<size_t>(Algorithm::kPowerAndTrajectoryExact) + 1);
  // The paper's four by default.
  EXPECT_EQ(DefaultCampaignAlgorithms(),
            (std::vector<Algorithm>{Algorithm::kPowerAndTrajectory, Algorithm::kNoJamming,
                                    Algorithm::kNoPowerControl, Algorithm::kPowerBestEffort}));
}

// The text between `open` and the next `close` after it in `text` ("" if there is none).
std::string Between(const std::string& text, const std::string& open, const std::string& close) {
  const size_t start = text.find(open);
  if (start == std::string::npos) return "";
  const size_t end = text.find(close, start + open.size());
  return end == std::string::npos ? ""
                                  : text.substr(start + open.size(), end - start - open.size());
}

// The lists of algorithm names written outside the registry follow it: the design format's
// `algorithm` attribute (then the imported designs' labels), the comparison's `reference`
// column, docs/cli.md's usage of `plan` and docs/campaigns.md's default list.
TEST(AlgorithmRegistry, EveryWrittenListOfNamesIsTheRegistrys) {
  std::string braced, quoted, defaults;
  const std::vector<AlgorithmInfo>& all = Algorithms();
  for (size_t i = 0; i < all.size(); ++i) {
    braced += (i == 0 ? "" : ",") + all[i].name;
    quoted += (i == 0 ? "" : i + 1 == all.size() ? " or " : ", ") + ("`" + all[i].name + "`");
  }
  for (Algorithm a : DefaultCampaignAlgorithms()) {
    defaults += (defaults.empty() ? "" : " ") + AlgorithmName(a);
  }
  const format::FormatEntry* attribute = format::Find("uavsec-design", "algorithm", {});
  ASSERT_NE(attribute, nullptr);
  // The names, then the imported designs' labels, which are no algorithm's.
  EXPECT_EQ(attribute->description.substr(0, quoted.size() + 1), quoted + ";")
      << "src/uavsec/io/formats.cc";
  EXPECT_NE(attribute->description.find("imported design's label"), std::string::npos);
  std::string references;
  for (const AlgorithmInfo& a : all) {
    if (a.role == ComparisonRole::kReference) {
      references += (references.empty() ? "`" : ", `") + a.name + "`";
    }
  }
  const format::FormatEntry* reference =
      format::Find("uavsec-campaign", "comparison/reference", {});
  ASSERT_NE(reference, nullptr);
  EXPECT_EQ(reference->description, "the reference algorithm (" + references + ")")
      << "src/uavsec/io/formats.cc";
  const std::string cli = testing::ReadWhole(testing::SourcePath("docs/cli.md"));
  EXPECT_EQ(Between(Between(cli, "uavsec plan [", "\n"), "--algorithm {", "}"), braced)
      << "docs/cli.md";
  const std::string campaigns = testing::ReadWhole(testing::SourcePath("docs/campaigns.md"));
  std::string listed = Between(campaigns, "\nalgorithms = ", "# default");
  listed.erase(listed.find_last_not_of(' ') + 1);
  EXPECT_EQ(listed, defaults) << "docs/campaigns.md";
}

TEST(AlgorithmRegistry, UnknownNamesListEveryAlgorithm) {
  try {
    ParseAlgorithm("PT");
    FAIL() << "parsed";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "algorithm 'PT' is not one of P&T, NJ/T, NP/T, P/BET or P&T-exact");
  }
}

TEST(AlgorithmRegistry, PlanningOrderPutsPrerequisitesFirstAndKeepsTheRest) {
  using A = Algorithm;
  EXPECT_EQ(PlanningOrder({A::kPowerAndTrajectoryExact, A::kPowerAndTrajectory, A::kNoJamming,
                           A::kPowerBestEffort}),
            (std::vector<A>{A::kNoJamming, A::kPowerBestEffort, A::kPowerAndTrajectory,
                            A::kPowerAndTrajectoryExact}));
  EXPECT_EQ(PlanningOrder({A::kNoPowerControl, A::kNoJamming}),
            (std::vector<A>{A::kNoPowerControl, A::kNoJamming}));
  // Through a prerequisite not in the list: P&T-exact needs P&T, which starts from NJ/T.
  EXPECT_EQ(PlanningOrder({A::kPowerAndTrajectoryExact, A::kNoJamming}),
            (std::vector<A>{A::kNoJamming, A::kPowerAndTrajectoryExact}));
}

// The planner runs the blocks each row names: checked on the designs, not on the flags.
TEST(AlgorithmRegistry, DesignsFollowTheBlocksOfTheirRow) {
  const Scenario s = MakeScenario({{"t_s", 60.0}});
  for (const AlgorithmInfo& a : Algorithms()) {
    if (a.plan == RefineExactly) continue;  // refines P&T (ExactPlanner)
    PlannerOptions o;
    o.start_from_benchmarks = false;
    const Design d = Plan(s, a.id, o).design;
    const double ps = s.source_power_avg_w, pu = s.jam_power_avg_w;
    if (!a.jams) {
      EXPECT_TRUE((d.p_u_w.array() == 0.0).all()) << a.name;
    }
    if (!a.source_power_block) {
      EXPECT_TRUE((d.p_s_w.array() == ps).all()) << a.name;
    }
    if (!a.jamming_block && a.jams) {
      EXPECT_TRUE((d.p_u_w.array() == pu).all()) << a.name;
    }
    if (a.source_power_block) {
      EXPECT_FALSE((d.p_s_w.array() == ps).all()) << a.name;
    }
    if (a.jamming_block) {
      EXPECT_FALSE((d.p_u_w.array() == pu).all()) << a.name;
    }
    if (!a.trajectory_block) {
      EXPECT_EQ(d.q_m, BestEffortTrajectory(s)) << a.name;
    }
    if (a.trajectory_block) {
      EXPECT_NE(d.q_m, BestEffortTrajectory(s)) << a.name;
    }
  }
}

// Each row plans with its own starts (named as planner.h documents them, not as the code makes
// them) and, with start_from_benchmarks, also from the designs of its starts_from.
TEST(AlgorithmRegistry, EachRowPlansFromItsOwnStarts) {
  const Scenario s = MakeScenario({{"t_s", 60.0}});
  const std::map<Algorithm, std::vector<std::string>> own = {
      {Algorithm::kPowerAndTrajectory,
       {"straight-line", "straight-line-no-jamming-start", "loiter-at-source-no-jamming-start",
        "best-effort-no-jamming-start", "best-effort"}},
      {Algorithm::kNoJamming, {"straight-line", "loiter-at-source"}},
      {Algorithm::kNoPowerControl, {"straight-line", "loiter-at-source"}},
      {Algorithm::kPowerBestEffort, {"best-effort", "best-effort-no-jamming-start"}},
      {Algorithm::kPowerAndTrajectoryExact, {"from-P&T"}},
  };
  for (const AlgorithmInfo& a : Algorithms()) {
    for (bool from_benchmarks : {false, true}) {
      PlannerOptions o;
      o.start_from_benchmarks = from_benchmarks;
      o.max_iterations = 1;
      const PlanResult plan = Plan(s, a.id, o);
      std::vector<std::string> names;
      for (const StartRecord& r : plan.summary.starts) names.push_back(r.name);
      std::vector<std::string> expected = own.at(a.id);
      if (a.plan == RefineExactly) {
        // The refinement lists the starts of the P&T plan it refines first.
        std::vector<std::string> pt;
        for (const StartRecord& r : Plan(s, Algorithm::kPowerAndTrajectory, o).summary.starts) {
          pt.push_back(r.name);
        }
        expected.insert(expected.begin(), pt.begin(), pt.end());
      } else if (from_benchmarks) {
        for (Algorithm b : a.starts_from) expected.push_back("from-" + AlgorithmName(b));
      }
      EXPECT_EQ(names, expected) << a.name << (from_benchmarks ? " from benchmarks" : "");
    }
  }
}

// One fixture for the tests below: every algorithm planned alone, and all planned once.
class PlannedOnce : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scenario_ = new Scenario(MakeScenario({{"t_s", 60.0}}));
    alone_ = new PlannedDesigns;
    for (const AlgorithmInfo& a : Algorithms()) alone_->emplace(a.id, Plan(*scenario_, a.id));
    std::vector<Algorithm> all;
    for (const AlgorithmInfo& a : Algorithms()) all.push_back(a.id);
    // Reversed: PlanEach orders them itself.
    once_ = new PlannedDesigns(PlanEach(*scenario_, {all.rbegin(), all.rend()}));
  }
  static void TearDownTestSuite() {
    delete scenario_;
    delete alone_;
    delete once_;
  }
  static Scenario* scenario_;
  static PlannedDesigns* alone_;
  static PlannedDesigns* once_;
};
Scenario* PlannedOnce::scenario_ = nullptr;
PlannedDesigns* PlannedOnce::alone_ = nullptr;
PlannedDesigns* PlannedOnce::once_ = nullptr;

TEST_F(PlannedOnce, GivesTheDesignsOfPlanningEachAlone) {
  ASSERT_EQ(once_->size(), Algorithms().size());
  for (const AlgorithmInfo& a : Algorithms()) {
    ExpectSameDesign(alone_->at(a.id).design, once_->at(a.id).design, a.name);
    ExpectSameSummary(alone_->at(a.id).summary, once_->at(a.id).summary, a.name);
  }
  // P&T started from each benchmark's design: its benchmark starts' EEs are theirs.
  for (const StartRecord& r : once_->at(Algorithm::kPowerAndTrajectory).summary.starts) {
    if (r.kind != StartKind::kBenchmark) continue;
    const Algorithm b = ParseAlgorithm(r.name.substr(std::strlen("from-")));
    EXPECT_GE(r.ee_bound_bits_per_j, BoundEnergyEfficiency(*scenario_, once_->at(b).design));
  }
}

}  // namespace
}  // namespace uavsec
