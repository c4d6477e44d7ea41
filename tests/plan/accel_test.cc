// The optional acceleration limit a_max_mps2: every algorithm's design respects it, the limit
// costs nothing when it cannot bind, P/BET flies the closed-form ramps, and the trajectory
// block still agrees with Ipopt on the paper's slack formulation plus the limit.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "plan/ipopt_reference.h"
#include "uavsec/error.h"
#include "uavsec/model/design.h"
#include "uavsec/model/feasibility.h"
#include "uavsec/plan/algorithm.h"
#include "uavsec/plan/planner.h"
#include "uavsec/plan/power.h"
#include "uavsec/plan/trajectory.h"

namespace uavsec {
namespace {

// The largest |q[n+1] - 2 q[n] + q[n-1]| for n = 0..N with the UAV at rest beyond both ends,
// computed here from the positions alone (not with the library's SlotAccelerations).
double LargestSecondDifferenceM(const Trajectory& q) {
  const Eigen::Index n = q.rows() - 1;
  double largest = 0.0;
  for (Eigen::Index i = 0; i <= n; ++i) {
    const Eigen::RowVector2d prev = i == 0 ? q.row(0) : q.row(i - 1);
    const Eigen::RowVector2d next = i == n ? q.row(n) : q.row(i + 1);
    largest = std::max(largest, (next - 2.0 * q.row(i) + prev).norm());
  }
  return largest;
}

double LargestStepM(const Trajectory& q) {
  double largest = 0.0;
  for (Eigen::Index i = 0; i + 1 < q.rows(); ++i) {
    largest = std::max(largest, (q.row(i + 1) - q.row(i)).norm());
  }
  return largest;
}

// A 400 m flight past S in 20 s (N = 40): small enough to plan every algorithm in seconds
// (from rest to rest at 5 m/s^2 it needs at least 17.5 s).
ScenarioValues Small(double a_max_mps2) {
  return {{"q0_x_m", 50.0},  {"q0_y_m", -200.0}, {"qf_x_m", 50.0},
          {"qf_y_m", 200.0}, {"t_s", 20.0},      {"a_max_mps2", a_max_mps2}};
}

TEST(AccelerationLimit, MinimumFlightTimeIsTheDiscreteRampProfile) {
  // 1600 m, Vmax dt = 20 m, a dt^2 = 0.5 m: the steps ramp 0.5, 1, ..., 19.5 m (780 m) up and
  // down, so 1600 m need 78 ramp slots plus ceil(820 / 20) = 41 at Vmax: 119 slots, 59.5 s
  // (the continuous-time trapezoid needs D/V + V/a = 60 s).
  const Scenario s = MakeScenario({{"a_max_mps2", 2.0}, {"t_s", 60.0}});
  EXPECT_DOUBLE_EQ(s.MinDurationS(), 59.5);
  EXPECT_NO_THROW(MakeScenario({{"a_max_mps2", 2.0}, {"t_s", 59.5}}));
  try {
    MakeScenario({{"a_max_mps2", 2.0}, {"t_s", 59.0}});
    ADD_FAILURE() << "T = 59 s is too short with the ramps";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'t_s'"), std::string::npos) << m;
    EXPECT_NE(m.find("must be >= 59.5 s"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  // A limit so small that no allowed T suffices (1600 m at 1e-9 m/s^2 from rest to rest take
  // 2 sqrt(800 / 0.5e-9) = 2.5e6 s): the message says so instead of naming an impossible T.
  try {
    MakeScenario({{"a_max_mps2", 1e-9}, {"t_s", 100.0}});
    ADD_FAILURE() << "a_max 1e-9 accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("no t_s up to its maximum 86400 s is long enough"), std::string::npos) << m;
  }
  // Without the limit 40 s is enough, as in the paper.
  EXPECT_NO_THROW(MakeScenario({{"t_s", 40.0}}));
  EXPECT_THROW(MakeScenario({{"a_max_mps2", -1.0}}), InputError);
  EXPECT_THROW(MakeScenario({{"a_max_mps2", 1e4}}), InputError);
}

TEST(AccelerationLimit, StraightLineAndRestorationRespectTheLimit) {
  for (double t_s : {59.5, 60.0, 100.0}) {
    const Scenario s = MakeScenario({{"a_max_mps2", 2.0}, {"t_s", t_s}});
    const Trajectory line = StraightLine(s);
    EXPECT_LE(LargestSecondDifferenceM(line), s.MaxAccelStepM() * (1 + 1e-12)) << t_s;
    EXPECT_LE(LargestStepM(line), s.MaxStepM() * (1 + 1e-12)) << t_s;
    EXPECT_EQ(IsMinimumTime(s), t_s == 59.5);
    // A zig-zag far outside both limits is blended back inside them.
    Trajectory q = line;
    for (int i = 1; i < s.num_slots; ++i) q(i, 0) += (i % 2 ? 30.0 : -30.0);
    RestoreMobility(s, &q);
    EXPECT_LE(LargestSecondDifferenceM(q), s.MaxAccelStepM() * (1 + 1e-9)) << t_s;
    EXPECT_LE(LargestStepM(q), s.MaxStepM() * (1 + 1e-9)) << t_s;
    EXPECT_EQ(q.row(0).transpose(), s.q0_m);
    EXPECT_EQ(q.row(s.num_slots).transpose(), s.qf_m);
  }
}

TEST(AccelerationLimit, FeasibilityCheckReportsTheJumpFromRest) {
  // The paper's straight line flies at constant speed from the first slot: with a limit the UAV
  // cannot leave hover that fast.
  const Scenario free = MakeScenario({{"t_s", 60.0}});
  const Scenario limited = MakeScenario({{"t_s", 60.0}, {"a_max_mps2", 2.0}});
  const Design d{StraightLine(free), Eigen::VectorXd::Zero(free.num_slots),
                 Eigen::VectorXd::Zero(free.num_slots)};
  EXPECT_EQ(FeasibilityViolation(free, d), "");
  const std::string v = FeasibilityViolation(limited, d);
  EXPECT_NE(v.find("acceleration"), std::string::npos) << v;
  EXPECT_NE(v.find("(2 violations in all)"), std::string::npos) << v;  // leaving and arriving
}

TEST(AccelerationLimit, BestEffortFliesTheClosedFormRamps) {
  // T = 100 s, a = 2: the leg q0 -> S (806.2 m) accelerates for Vmax/a = 20 s (400 m), cruises
  // 6.2 m and decelerates for 20 s; the leg S -> qF is its mirror image.
  const Scenario s = MakeScenario({{"t_s", 100.0}, {"a_max_mps2", 2.0}});
  const Trajectory q = BestEffortTrajectory(s);
  const double a = 2.0, v = 40.0, leg_m = s.q0_m.norm();
  const double leg_s = leg_m / v + v / a;
  const Eigen::Vector2d out = -s.q0_m.normalized();
  for (int i = 0; i <= s.num_slots; ++i) {
    const double t = i * s.slot_s;
    Eigen::Vector2d expected;
    if (t <= v / a) {
      expected = s.q0_m + 0.5 * a * t * t * out;
    } else if (t <= leg_s - v / a) {
      expected = s.q0_m + (0.5 * v * v / a + v * (t - v / a)) * out;
    } else if (t <= leg_s) {
      expected = -0.5 * a * (leg_s - t) * (leg_s - t) * out;
    } else if (t <= s.duration_s - leg_s) {
      expected = Eigen::Vector2d::Zero();  // hover at S
    } else {
      const double left_s = s.duration_s - t;  // the mirror image: decelerating into qF
      const double to_go_m = left_s <= v / a ? 0.5 * a * left_s * left_s
                             : left_s <= leg_s - v / a
                                 ? 0.5 * v * v / a + v * (left_s - v / a)
                                 : leg_m - 0.5 * a * (leg_s - left_s) * (leg_s - left_s);
      expected = s.qf_m - to_go_m * s.qf_m.normalized();
    }
    EXPECT_NEAR((q.row(i).transpose() - expected).norm(), 0.0, 1e-9) << "t = " << t;
  }
  EXPECT_LE(LargestSecondDifferenceM(q), s.MaxAccelStepM() * (1 + 1e-12));
  // It reaches Vmax (cruise) only for a moment, and never exceeds it.
  EXPECT_LE(LargestStepM(q), s.MaxStepM() * (1 + 1e-12));
  EXPECT_GT(LargestStepM(q), 0.95 * s.MaxStepM());
  // When the ramps via S do not fit, the (ramped) straight line.
  const Scenario tight = MakeScenario({{"t_s", 60.0}, {"a_max_mps2", 2.0}});
  EXPECT_EQ(BestEffortTrajectory(tight), StraightLine(tight));
}

TEST(AccelerationLimit, EveryAlgorithmsDesignRespectsTheLimitAndTheObjectiveNeverFalls) {
  const Scenario s = MakeScenario(Small(5.0));
  std::vector<Algorithm> algorithms = DefaultCampaignAlgorithms();
  algorithms.push_back(Algorithm::kPowerAndTrajectoryExact);
  const PlannedDesigns all = PlanEach(s, algorithms, PlannerOptions{});
  for (const auto& [a, plan] : all) {
    const Trajectory& q = plan.design.q_m;
    EXPECT_LE(LargestSecondDifferenceM(q), s.MaxAccelStepM() * (1 + 1e-9)) << AlgorithmName(a);
    EXPECT_LE(LargestStepM(q), s.MaxStepM() * (1 + 1e-9)) << AlgorithmName(a);
    EXPECT_EQ(q.row(0).transpose(), s.q0_m);
    EXPECT_EQ(q.row(s.num_slots).transpose(), s.qf_m);
    const std::vector<double>& h = plan.summary.ee_history_bits_per_j;
    for (size_t k = 1; k < h.size(); ++k) EXPECT_GE(h[k], h[k - 1]) << AlgorithmName(a) << k;
    // The limit binds: a design flown without it would break it.
    if (a == Algorithm::kPowerAndTrajectory) {
      const Scenario free = MakeScenario(Small(0.0));
      const Trajectory q_free = Plan(free, a, PlannerOptions{}).design.q_m;
      EXPECT_GT(LargestSecondDifferenceM(q_free), 2.0 * s.MaxAccelStepM());
      EXPECT_GT(ComputeMetrics(s, plan.design).max_accel_mps2, 0.99 * s.max_accel_mps2);
    }
  }
}

TEST(AccelerationLimit, ALimitThatCannotBindGivesTheUnlimitedDesign) {
  // a dt^2 = 250 m > 2 Vmax dt (40 m): no second difference can reach it, even from rest.
  const Scenario free = MakeScenario(Small(0.0));
  const Scenario loose = MakeScenario(Small(1000.0));
  for (Algorithm a : {Algorithm::kPowerAndTrajectory, Algorithm::kNoJamming}) {
    const PlanResult p_free = Plan(free, a, PlannerOptions{});
    const PlanResult p_loose = Plan(loose, a, PlannerOptions{});
    const double ee_free = ComputeMetrics(free, p_free.design).ee_exact_bits_per_j;
    const double ee_loose = ComputeMetrics(loose, p_loose.design).ee_exact_bits_per_j;
    EXPECT_NEAR(ee_loose, ee_free, 1e-6 * ee_free) << AlgorithmName(a);
    EXPECT_LT((p_loose.design.q_m - p_free.design.q_m).cwiseAbs().maxCoeff(), 1e-2)
        << AlgorithmName(a);
  }
  // P/BET's legs keep their ramps, 0.04 s long: its path moves by at most Vmax^2 / (2 a) = 0.8 m.
  const Trajectory free_bet = BestEffortTrajectory(free), loose_bet = BestEffortTrajectory(loose);
  EXPECT_LT((free_bet - loose_bet).rowwise().norm().maxCoeff(), 0.8 + 1e-9);
}

TEST(AccelerationLimit, CeresMatchesIpoptWithTheLimitActive) {
  const Scenario s = MakeScenario(Small(5.0));
  const Trajectory q_k = MakeInitialTrajectory(s, InitialTrajectory::kLoiterAtSource);
  ASSERT_LE(LargestSecondDifferenceM(q_k), s.MaxAccelStepM() * (1 + 1e-12));
  const Eigen::VectorXd p_u = Eigen::VectorXd::Constant(s.num_slots, s.jam_power_avg_w);
  const Eigen::VectorXd p_s = OptimizeSourcePower(s, ComputeSlotGains(s, q_k), p_u);
  const TrajectorySurrogate sur = MakeTrajectorySurrogate(s, q_k, p_s, p_u);
  const double lambda = sur.Numerator(q_k) / sur.Denominator(q_k);
  const Trajectory q_ceres = SolveDinkelbachSubproblem(sur, lambda, q_k, TrajectoryOptions{});
  Trajectory q_ipopt;
  const double ipopt_objective = testing::SolveDinkelbachWithIpopt(sur, lambda, q_k, &q_ipopt);
  const double ceres_objective = lambda * sur.Denominator(q_ceres) - sur.Numerator(q_ceres);
  const double scale = lambda * sur.Denominator(q_ceres);
  EXPECT_NEAR(ceres_objective, ipopt_objective, 1e-6 * scale);
  EXPECT_LE(ceres_objective, 1e-9 * scale);
  EXPECT_LE(LargestSecondDifferenceM(q_ceres), s.MaxAccelStepM() * (1 + 1e-9));
  EXPECT_LE(LargestSecondDifferenceM(q_ipopt), s.MaxAccelStepM() * (1 + 1e-6));
  // The limit is active at the optimum: without it the subproblem reaches a lower value.
  const Scenario free = MakeScenario(Small(0.0));
  const TrajectorySurrogate sur_free = MakeTrajectorySurrogate(free, q_k, p_s, p_u);
  const Trajectory q_free = SolveDinkelbachSubproblem(sur_free, lambda, q_k, TrajectoryOptions{});
  EXPECT_LT(lambda * sur_free.Denominator(q_free) - sur_free.Numerator(q_free),
            ceres_objective - 1e-6 * scale);
}

}  // namespace
}  // namespace uavsec
