#include "uavsec/plan/planner.h"

#include <gtest/gtest.h>

#include <map>

#include "uavsec/model/energy.h"

namespace uavsec {
namespace {

struct Key {
  double lil_dbm;
  double t_s;
  Algorithm algorithm;
  bool operator<(const Key& o) const {
    return std::tie(lil_dbm, t_s, algorithm) < std::tie(o.lil_dbm, o.t_s, o.algorithm);
  }
};

// Plans the paper's grid once for all tests: LIL -80 dBm at T = 40, 60, ..., 160 s for every
// algorithm, and LIL -70 dBm at T = 60, 100, 160 s for every algorithm.
class PaperGrid : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    plans_ = new std::map<Key, PlanResult>;
    scenarios_ = new std::map<Key, Scenario>;
    for (double t = 40; t <= 160; t += 20) {
      for (Algorithm a : AllAlgorithms()) Add({-80.0, t, a});
    }
    for (double t : {60.0, 100.0, 160.0}) {
      for (Algorithm a : AllAlgorithms()) Add({-70.0, t, a});
    }
  }
  static void TearDownTestSuite() {
    delete plans_;
    delete scenarios_;
  }
  static void Add(const Key& k) {
    const Scenario s = MakeScenario({{"t_s", k.t_s}, {"sigma_rsi2_dbm", k.lil_dbm}});
    scenarios_->emplace(k, s);
    PlannerOptions options;
    options.threads = 2;
    plans_->emplace(k, Plan(s, k.algorithm, options));
  }
  static double Ee(const Key& k) { return plans_->at(k).summary.ee_history_bits_per_j.back(); }
  static std::map<Key, PlanResult>* plans_;
  static std::map<Key, Scenario>* scenarios_;
};
std::map<Key, PlanResult>* PaperGrid::plans_ = nullptr;
std::map<Key, Scenario>* PaperGrid::scenarios_ = nullptr;

TEST_F(PaperGrid, EveryDesignIsFeasibleAndConverged) {
  for (const auto& [k, plan] : *plans_) {
    const Scenario& s = scenarios_->at(k);
    EXPECT_EQ(FeasibilityViolation(s, plan.design, 1e-9), "")
        << AlgorithmName(k.algorithm) << " T=" << k.t_s << " LIL=" << k.lil_dbm;
    EXPECT_EQ(plan.design.q_m.row(0).transpose(), s.q0_m);
    EXPECT_EQ(plan.design.q_m.row(s.num_slots).transpose(), s.qf_m);
    EXPECT_TRUE(plan.summary.converged) << AlgorithmName(k.algorithm) << " T=" << k.t_s;
  }
}

TEST_F(PaperGrid, ObjectiveNeverDecreasesOverBcdIterations) {
  for (const auto& [k, plan] : *plans_) {
    const auto& h = plan.summary.ee_history_bits_per_j;
    for (size_t i = 1; i < h.size(); ++i) {
      EXPECT_GE(h[i], h[i - 1] * (1 - 1e-9))
          << AlgorithmName(k.algorithm) << " T=" << k.t_s << " iteration " << i;
    }
    // The history ends at the design's own objective.
    EXPECT_NEAR(h.back(), BoundEnergyEfficiency(scenarios_->at(k), plan.design), 1e-9 * h.back());
  }
}

// Fig. 3(c), LIL -80 dBm: P&T outperforms every benchmark.
TEST_F(PaperGrid, PowerAndTrajectoryBeatsEveryBenchmarkAtLil80) {
  for (double t : {60.0, 100.0, 160.0}) {
    const double pt = Ee({-80, t, Algorithm::kPowerAndTrajectory});
    for (Algorithm b :
         {Algorithm::kNoJamming, Algorithm::kNoPowerControl, Algorithm::kPowerBestEffort}) {
      EXPECT_GE(pt, Ee({-80, t, b})) << AlgorithmName(b) << " T=" << t;
    }
  }
}

// Fig. 3(c): the EE of every algorithm increases with T.
TEST_F(PaperGrid, EnergyEfficiencyIsNonDecreasingInT) {
  for (Algorithm a : AllAlgorithms()) {
    for (double t = 60; t <= 160; t += 20) {
      EXPECT_GE(Ee({-80, t, a}), Ee({-80, t - 20, a}) * (1 - 1e-9))
          << AlgorithmName(a) << " T=" << t;
    }
  }
}

// Fig. 3(a): P/BET's best-effort trajectory uses the most propulsion energy.
TEST_F(PaperGrid, BestEffortUsesTheMostEnergy) {
  for (double t = 60; t <= 160; t += 20) {
    const auto energy = [&](Algorithm a) {
      return ComputeMetrics(scenarios_->at({-80, t, a}), plans_->at({-80, t, a}).design)
          .energy_j_total;
    };
    for (Algorithm a :
         {Algorithm::kPowerAndTrajectory, Algorithm::kNoJamming, Algorithm::kNoPowerControl}) {
      EXPECT_GT(energy(Algorithm::kPowerBestEffort), energy(a)) << AlgorithmName(a) << " T=" << t;
    }
  }
}

// Zeng et al.'s energy model: loitering at the minimum-power speed (10.2 m/s, 126 W) beats
// hovering (168 W), so P&T never hovers for T >= 100 s and loiters near that speed.
TEST_F(PaperGrid, PowerAndTrajectoryNeverHoversAndLoitersNearTheMinimumPowerSpeed) {
  for (double t : {100.0, 120.0, 140.0, 160.0}) {
    const Scenario& s = scenarios_->at({-80, t, Algorithm::kPowerAndTrajectory});
    const Design& d = plans_->at({-80, t, Algorithm::kPowerAndTrajectory}).design;
    const Eigen::VectorXd v = SlotSpeeds(s, d.q_m);
    EXPECT_GT(v.minCoeff(), 5.0) << "T=" << t;
    // Slots within 300 m of S are the loiter: their median speed is near 10.2 m/s.
    std::vector<double> loiter;
    for (int i = 0; i < s.num_slots; ++i) {
      if (d.q_m.row(i + 1).norm() < 300.0) loiter.push_back(v[i]);
    }
    ASSERT_GT(loiter.size(), 10u);
    std::nth_element(loiter.begin(), loiter.begin() + loiter.size() / 2, loiter.end());
    EXPECT_NEAR(loiter[loiter.size() / 2], MinPowerSpeedMps(s.uav), 1.5) << "T=" << t;
  }
}

// Fig. 3(c), LIL -70 dBm: jamming is ineffective, P&T reduces to NJ/T (within 1%, never below).
TEST_F(PaperGrid, PowerAndTrajectoryReducesToNoJammingAtLil70) {
  for (double t : {60.0, 100.0, 160.0}) {
    const double pt = Ee({-70, t, Algorithm::kPowerAndTrajectory});
    const double nj = Ee({-70, t, Algorithm::kNoJamming});
    EXPECT_GE(pt, nj) << "T=" << t;
    EXPECT_LE(pt, nj * 1.01) << "T=" << t;
    // P&T still beats the other benchmarks, and P/BET does not collapse to zero (a BCD started
    // from mean jamming alone would: the source step silences every slot).
    EXPECT_GE(pt, Ee({-70, t, Algorithm::kNoPowerControl})) << "T=" << t;
    EXPECT_GE(pt, Ee({-70, t, Algorithm::kPowerBestEffort})) << "T=" << t;
    EXPECT_GT(Ee({-70, t, Algorithm::kPowerBestEffort}), 0.5 * nj) << "T=" << t;
  }
}

// T = |qF - q0| / Vmax = 40 s: the straight line at Vmax is the only feasible trajectory.
TEST_F(PaperGrid, MinimumTimeGivesTheStraightLineAtVmaxForEveryAlgorithm) {
  for (Algorithm a : AllAlgorithms()) {
    const Scenario& s = scenarios_->at({-80, 40, a});
    const Design& d = plans_->at({-80, 40, a}).design;
    EXPECT_EQ(d.q_m, StraightLine(s)) << AlgorithmName(a);
    const Eigen::VectorXd v = SlotSpeeds(s, d.q_m);
    EXPECT_NEAR(v.minCoeff(), 40.0, 1e-9);
    EXPECT_NEAR(v.maxCoeff(), 40.0, 1e-9);
  }
}

TEST(Planner, ThreadCountDoesNotChangeTheDesign) {
  const Scenario s = MakeScenario({{"t_s", 100.0}});
  for (Algorithm a : {Algorithm::kPowerAndTrajectory, Algorithm::kNoPowerControl}) {
    PlannerOptions one, two;
    one.threads = 1;
    two.threads = 2;
    const PlanResult r1 = Plan(s, a, one), r2 = Plan(s, a, two);
    EXPECT_EQ(r1.design.q_m, r2.design.q_m) << AlgorithmName(a);  // bit for bit
    EXPECT_EQ(r1.design.p_s_w, r2.design.p_s_w);
    EXPECT_EQ(r1.design.p_u_w, r2.design.p_u_w);
    EXPECT_EQ(r1.summary.ee_history_bits_per_j, r2.summary.ee_history_bits_per_j);
  }
}

TEST(Planner, BestEffortTrajectoryFliesToSHoversAndLeavesAtVmax) {
  const Scenario s = MakeScenario({{"t_s", 100.0}});
  const Trajectory q = BestEffortTrajectory(s);
  const Eigen::VectorXd v = SlotSpeeds(s, q);
  EXPECT_LE(v.maxCoeff(), s.max_speed_mps * (1 + 1e-12));
  int hovering = 0;
  for (int i = 0; i < s.num_slots; ++i) hovering += (v[i] == 0.0 && q.row(i + 1).norm() == 0.0);
  // 1603.1 m at 40 m/s leaves 59.92 s of hover: at S from t = 20.04 s to 79.96 s, which holds
  // the positions n = 41..159 (t = n dt), so 118 whole slots hover.
  EXPECT_EQ(hovering, 118);
  // At T = 40 s the path via S (1603 m) exceeds Vmax T = 1600 m: the straight line.
  const Scenario tight = MakeScenario({{"t_s", 40.0}});
  EXPECT_EQ(BestEffortTrajectory(tight), StraightLine(tight));
}

TEST(Planner, RejectsInvalidOptionsAndNames) {
  PlannerOptions o;
  o.max_iterations = 0;
  EXPECT_THROW(Plan(MakeScenario({}), Algorithm::kNoJamming, o), std::exception);
  EXPECT_THROW(ParseAlgorithm("PT"), std::exception);
  for (Algorithm a : AllAlgorithms()) EXPECT_EQ(ParseAlgorithm(AlgorithmName(a)), a);
}

}  // namespace
}  // namespace uavsec
